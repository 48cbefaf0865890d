"""Rendering options, free of mujoco so that the CLI can check them before it picks
a GL backend (which must happen before mujoco is imported)."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import RenderError  # noqa: F401 (re-exported)

#: Render quality presets. On software GL (llvmpipe, 640x480) shadows and 4x
#: anti-aliasing cost most of a frame's time (benchmarks/bench_render.py).
QUALITY = {
    "fast": {"shadow": False, "reflection": False, "offsamples": 0},
    "standard": {"shadow": False, "reflection": True, "offsamples": 0},
    "high": {"shadow": True, "reflection": True, "offsamples": 4},
}



@dataclass(frozen=True)
class VideoOptions:
    width: int = 640
    height: int = 480
    fps: float = 30.0
    slowdown: float = 1.0  # 1 real time, 4 plays four times slower
    quality: str = "standard"
    overlay: bool = True
    distance: float = 2.6  # m, camera to trunk
    # On an incline, the slope as a ramp against a level horizon (False: the ground as
    # an endless tilted plane, whose horizon then tilts instead).
    level: bool = True

    def check(self) -> None:
        if not (16 <= self.width <= 4096 and 16 <= self.height <= 4096):
            raise RenderError(f"video size {self.width}x{self.height} is out of range: "
                              "16 to 4096 pixels each way")
        if not (1 <= self.fps <= 240):
            raise RenderError(f"fps {self.fps!r} is out of range: valid is [1, 240]")
        if not (0.01 <= self.slowdown <= 100):
            raise RenderError(f"slowdown {self.slowdown!r} is out of range: valid is "
                              "[0.01, 100] (1 is real time)")
        if self.quality not in QUALITY:
            raise RenderError(f"quality {self.quality!r} is not valid: choose one of "
                              f"{', '.join(QUALITY)}")
