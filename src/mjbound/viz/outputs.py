"""What a `run` or `render` command draws from a log: a video, a filmstrip of one
cycle, and the figures. Call `gl.ensure()` before importing this module."""

from __future__ import annotations

from pathlib import Path
from typing import Callable

from ..config import RunConfig
from ..errors import UsageError
from ..robot.model import build_model
from . import figures
from .render import VideoOptions, filmstrip, write_video


def render_outputs(config: RunConfig, log: dict, rows: list[dict], *, video: str | None = None,
                   options: VideoOptions | None = None, strip: str | None = None,
                   cycle: int = 10, figures_dir: str | None = None, level: bool = True,
                   progress: Callable[[float], None] | None = None) -> list[str]:
    """Draw what is asked; returns one line per file written. config: the config the
    log was run with (as recorded: its model is rebuilt from it). level: an incline's
    filmstrip shows the slope against a level horizon (the video: `options.level`)."""
    written = []
    model = build_model(config)
    if video:
        info = write_video(model, log, video, options=options or VideoOptions(),
                           progress=progress)
        written.append(f"{info['path']} ({info['frames']} frames)")
    if strip:
        if not rows:
            raise UsageError("--filmstrip needs at least one complete bounding cycle")
        k = min(cycle, len(rows) - 1)
        info = filmstrip(model, log, strip, t_start=rows[k]["t_start"], t_end=rows[k]["t_end"],
                         level=level)
        written.append(info["path"])
    if figures_dir:
        written += [str(p) for p in figures.plot_all(log, figures_dir).values()]
        written.append(str(figures.energy(model, log, Path(figures_dir) / "energy.png",
                                          config.substeps)))
    return written
