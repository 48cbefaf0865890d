"""Video frames per second: mjbound's render-and-encode path (replay, overlay, h264)
against bare mujoco.Renderer on the same model and poses, side by side in one run.

    python benchmarks/bench_render.py [--frames 300] [--size 640x480]

Ours includes everything `write_video` does per video (renderer context, replay,
overlay, h264 encoding in the ffmpeg subprocess, the final move); bare is the render
loop alone on an already-made renderer.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from mjbound.viz import gl

gl.ensure()  # before mujoco is imported

import mediapy  # noqa: E402,F401  (imported once per process, outside the timings)
import mujoco  # noqa: E402

from mjbound.config import RunConfig, replace  # noqa: E402
from mjbound.robot.model import build_model  # noqa: E402
from mjbound.viz.render import QUALITY, VideoOptions, write_video  # noqa: E402
from mjbound.sim.run import run  # noqa: E402


def bare_fps(config, log, n, width, height, quality: str | None) -> float:
    """mujoco.Renderer alone: set qpos, update_scene, render; quality None = defaults."""
    model = build_model(config)
    if quality is not None:
        model.vis.quality.offsamples = QUALITY[quality]["offsamples"]
    data = mujoco.MjData(model)
    with mujoco.Renderer(model, height, width) as renderer:
        if quality is not None:
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = QUALITY[quality]["shadow"]
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = \
                QUALITY[quality]["reflection"]
        step = max(1, len(log["time"]) // n)
        t0 = time.perf_counter()
        for k in range(n):
            data.qpos[:] = log["qpos"][(k * step) % len(log["time"])]
            mujoco.mj_kinematics(model, data)
            renderer.update_scene(data, camera="track")
            renderer.render()
        return n / (time.perf_counter() - t0)


def ours_fps(config, log, n, width, height, quality: str) -> float:
    opt = VideoOptions(width=width, height=height, fps=30.0, quality=quality)
    t_end = log["time"][0] + (n - 1) / opt.fps
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        info = write_video(build_model(config), log, Path(tmp) / "b.mp4", options=opt,
                           t_end=t_end)
        return info["frames"] / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--size", default="640x480")
    args = ap.parse_args()
    width, height = (int(v) for v in args.size.split("x"))
    config = replace(RunConfig(), {"scenario.duration": args.frames / 30.0 + 0.1})
    log = run(config).log
    print(f"GL backend {gl.ensure()}, {width}x{height}, {args.frames} frames each")
    print(f"{'bare Renderer, model defaults':40s} {bare_fps(config, log, args.frames, width, height, None):8.1f} frames/s")  # noqa: E501
    for quality in QUALITY:
        bare = bare_fps(config, log, args.frames, width, height, quality)
        ours = ours_fps(config, log, args.frames, width, height, quality)
        print(f"{'bare Renderer, ' + quality:40s} {bare:8.1f} frames/s")
        print(f"{'mjbound render+overlay+encode, ' + quality:40s} {ours:8.1f} frames/s"
              f"   ratio {ours / bare:.2f}")


if __name__ == "__main__":
    main()
