"""`mjbound reproduce`: the paper's experiments, videos, figures and report.md."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..config import paths
from .options import add_quality_option
from .progress import Progress


def cmd_reproduce(args: argparse.Namespace) -> int:
    out = Path(args.out)
    # a new or empty folder, or an earlier reproduction; never a user's folder
    replacing = paths.check_output_folder(out, paths.REPRODUCE_OUTPUTS)
    from ..viz import gl  # before anything imports mujoco

    gl.ensure()
    from ..experiments.reproduce import reproduce  # renders: after gl.ensure()

    bars: dict[str, Progress] = {}

    def progress(name: str, fraction: float) -> None:
        bar = bars.get(name)
        if bar is None:
            bar = bars[name] = Progress(f"  {name}", enabled=not args.json).__enter__()
        bar.update(fraction)
        if fraction >= 1.0:
            bar.__exit__(None, None, None)

    summary = reproduce(out, fast=args.fast, quality=args.quality, progress=progress)
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"wrote {out}/report.md, reproduce.json, videos, filmstrips and figures "
              f"in {summary['wall_time_s']:.0f} s"
              + (" (replacing the earlier reproduction's files there)" if replacing else ""))
    return 0


def add_commands(sub) -> None:
    p = sub.add_parser("reproduce", help="the paper's experiments, videos, figures, report.md")
    p.add_argument("--out", default="renders", metavar="DIR", help="default: renders/")
    p.add_argument("--fast", action="store_true", help="2 s runs, small videos (smoke test)")
    add_quality_option(p)
    p.add_argument("--json", action="store_true", help="print reproduce.json's content")
    p.set_defaults(func=cmd_reproduce)
