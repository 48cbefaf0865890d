"""`mjbound run`, `render`, `plot` and `view`: one run, and pictures of saved runs.

Library modules are imported inside the handlers, after `gl.ensure()` where a command
renders: mujoco picks its GL backend once, when it is first imported.
"""

from __future__ import annotations

import argparse
import json
import sys
import zipfile
from pathlib import Path

from .. import config as cfg
from ..config import paths
from ..config.io import read_json
from ..errors import UsageError
from .options import (
    add_output_render_flags,
    add_run_options,
    build_config,
    video_options,
)
from .progress import Progress


def _check_image_path(path: str | None, suffixes: tuple[str, ...], flag: str) -> None:
    if path is not None and Path(path).suffix.lower() not in suffixes:
        raise UsageError(f"{flag} {path!r} must end in {' or '.join(suffixes)}")
    if path is not None:
        paths.check_picture_file(path, flag)  # a user's file of that name is refused


def _prepare_render(args) -> None:
    """Check render options and output paths and pick the GL backend before anything
    is simulated."""
    _check_image_path(args.video, (".mp4", ".gif"), "--video")
    _check_image_path(args.filmstrip, (".png",), "--filmstrip")
    if args.cycle < 0:
        raise UsageError(f"--cycle {args.cycle} must be >= 0")
    if args.figures:
        paths.check_figure_folder(args.figures, "--figures")
    if args.video:
        video_options(args)
    if args.video or args.filmstrip:
        from ..viz import gl  # gl must run before anything imports mujoco

        gl.ensure()


def _check_cycle(args, rows) -> None:
    """The filmstrip's cycle must be one the run has."""
    if args.filmstrip and not args.cycle < len(rows):
        have = (f"cycles 0 to {len(rows) - 1}" if rows else "no complete cycle")
        raise UsageError(f"--cycle {args.cycle}: the run has {have}")


def _render(args, config, log, rows, *, quiet: bool) -> list[str]:
    if not (args.video or args.filmstrip or args.figures):
        return []
    from ..viz.outputs import render_outputs  # imports mujoco: after _prepare_render

    with Progress("rendering", enabled=not quiet and bool(args.video)) as bar:
        written = render_outputs(config, log, rows, video=args.video,
                                 options=video_options(args) if args.video else None,
                                 strip=args.filmstrip, cycle=args.cycle,
                                 figures_dir=args.figures, level=not args.tilted_horizon,
                                 progress=bar.update)
    for item in (args.video, args.filmstrip):
        if item:
            paths.note_written(item)
    if args.figures:
        _mark_figures(args.figures)
    return written


def _mark_figures(folder: str) -> None:
    """A figures folder mjbound made (or found empty) gets the marker."""
    if paths.read_marker(Path(folder)) is None and not (Path(folder) / "log.npz").exists():
        paths.write_marker(Path(folder), "figures",
                           [p.name for p in Path(folder).iterdir() if p.suffix == ".png"])


def _note_beyond_schedule(config: cfg.RunConfig) -> None:
    """One line on stderr when the bound is commanded beyond its schedule's sets (a
    valid run, but of a gait nobody has shown there)."""
    from ..config.commands import parse  # here, as the handlers import: --help stays light

    command = parse(config.scenario.speed_command, name="scenario.speed_command")
    if config.scenario.controller != "bound" or config.bound.schedule == "none" or \
            command is None:
        return
    from ..control import bound_schedule  # only for a bound run, after its config is good

    outside, lo, hi = bound_schedule.beyond(config.bound.schedule, command.speeds)
    if outside:
        listed = ", ".join(f"{v:g}" for v in outside)
        print(f"mjbound: note: speed command {listed} m/s lies beyond the bound's sets "
              f"({lo:g}-{hi:g} m/s, bound.schedule): there it holds the nearest set, "
              "where no regular bound was shown", file=sys.stderr)


def cmd_run(args: argparse.Namespace) -> int:
    config = build_config(args)
    if not args.quiet:
        _note_beyond_schedule(config)
    replacing = (paths.check_output_folder(args.out, paths.RUN_OUTPUTS)
                 if args.out is not None else False)
    _prepare_render(args)
    from ..sim.output import write_outputs  # after _prepare_render (mujoco)
    from ..sim.run import run

    with Progress("simulating", enabled=not args.json and not args.quiet) as bar:
        result = run(config, progress=bar.update, energetics=not args.no_energetics)
    if args.out:
        write_outputs(result, args.out)
    _check_cycle(args, result.strides)
    written = _render(args, result.config, result.log, result.strides,
                      quiet=args.json or args.quiet)
    if args.json:
        print(json.dumps(result.summary))
    elif not args.quiet:
        s = result.summary
        print(f"{s['status']}: {s['distance_m']:.2f} m in {s['duration_s']:.2f} s "
              f"({s['mean_speed_mps']:.2f} m/s), {s['cycles']} cycles "
              f"({s['stride_frequency_hz']:.2f} Hz), double stance "
              f"{100 * s['double_stance_fraction']:.1f}%"
              + (f" - {s['reason']}" if s["reason"] else ""))
        if s["joint_torque_peak_nm"] is not None:
            peak, rms = s["joint_torque_peak_nm"], s["joint_torque_rms_nm"]
            print("torque peak / RMS (N m): " + ", ".join(
                f"{j.replace('_', ' ')} {peak[j]:.0f} / {rms[j]:.0f}" for j in peak)
                + (f"; cost of transport {s['cost_of_transport']:.3f}"
                   if s["cost_of_transport"] is not None else ""))
            landed = s["toe_touchdown_speed_mps"]
            if any(v is not None for v in landed.values()):
                into = s["toe_touchdown_normal_speed_mps"]
                print("toe touchdown speed, median (into the ground) (m/s): " + ", ".join(
                    f"{leg} {landed[leg]:.2f} ({into[leg]:.2f})" for leg in landed
                    if landed[leg] is not None))
        if args.out:
            print(f"wrote {args.out}/summary.json, log.npz, strides.csv"
                  + (" (replacing the earlier run there)" if replacing else ""))
        for item in written:
            print(f"wrote {item}")
    return 0


def _load_run(folder: str):
    """(config, log, strides) of a run folder written by `mjbound run --out`."""
    from ..metrics.strides import strides  # numpy only, but keeps `--help` instant
    from ..sim.output import read_log

    path = Path(folder)
    if not (path / "summary.json").is_file() or not (path / "log.npz").is_file():
        raise UsageError(f"{folder!r} is not a run folder: it needs summary.json and log.npz "
                         "(write one with `mjbound run --out DIR`)")
    data = read_json(path / "summary.json", f"{folder!r}: summary.json")
    if not isinstance(data, dict) or not isinstance(data.get("config"), dict):
        raise UsageError(f"{folder!r}: summary.json has no config (not written by mjbound run)")
    config = cfg.from_dict(data["config"])
    try:
        log = read_log(path)
        rows = strides(log)
    except (OSError, ValueError, KeyError, IndexError, EOFError, zipfile.BadZipFile) as exc:
        raise UsageError(f"{folder!r}: log.npz cannot be read ({exc})") from None
    return config, log, rows


def cmd_render(args: argparse.Namespace) -> int:
    if not (args.video or args.filmstrip or args.figures):
        raise UsageError("nothing to render: give --video PATH, --filmstrip PNG or "
                         "--figures DIR")
    _prepare_render(args)
    config, log, rows = _load_run(args.run)
    _check_cycle(args, rows)
    written = _render(args, config, log, rows, quiet=args.quiet or args.json)
    if args.json:
        print(json.dumps({"written": written}))
    elif not args.quiet:
        for item in written:
            print(f"wrote {item}")
    return 0


def _cycles(text: str | None) -> tuple[int, int] | None:
    if text is None:
        return None
    parts = text.split(",")
    try:
        a, b = (int(p) for p in parts)
    except ValueError:
        raise UsageError(f"--cycles {text!r} is not two cycle numbers A,B") from None
    return a, b


def cmd_plot(args: argparse.Namespace) -> int:
    _, log, rows = _load_run(args.run)
    cycles = _cycles(args.cycles)
    if cycles is not None and not all(0 <= c < len(rows) for c in cycles):
        have = f"cycles 0 to {len(rows) - 1}" if rows else "no complete cycle"
        raise UsageError(f"--cycles {args.cycles!r}: the run has {have}")
    if args.out is not None:
        paths.check_figure_folder(args.out, "--out")
    else:  # the figures go beside the log, replacing only pictures mjbound drew there
        paths.check_own_pictures(args.run, "RUN_DIR")
    from ..viz import figures  # matplotlib: only once the input is known to be good

    written = figures.plot_all(log, args.out or args.run, cycles=cycles)
    if args.out is not None:
        _mark_figures(args.out)
    if args.json:
        print(json.dumps({name: str(p) for name, p in written.items()}))
    else:
        for path in written.values():
            print(f"wrote {path}")
    return 0


def cmd_view(args: argparse.Namespace) -> int:
    if args.seconds is not None and not args.seconds > 0:
        raise UsageError(f"--seconds {args.seconds!r} must be positive")
    config = build_config(args)
    _note_beyond_schedule(config)
    from ..viz.viewer import view  # mujoco with its default (windowed) GL backend

    summary = view(config, seconds=args.seconds)
    print(json.dumps(summary) if args.json else
          f"viewer closed after {summary['wall_time_s']:.1f} s: simulated "
          f"{summary['sim_time_s']:.2f} s ({summary['real_time_factor']:.2f}x real time), "
          f"status {summary['status']}")
    return 0


def add_commands(sub) -> None:
    p = sub.add_parser("run", help="simulate one scenario")
    add_run_options(p)
    p.add_argument("--out", metavar="DIR", help="write summary.json, log.npz, strides.csv")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.add_argument("--quiet", action="store_true", help="print nothing unless --json")
    p.add_argument("--no-energetics", action="store_true",
                   help="skip the energy bookkeeping (a replay of the log at every "
                        "physics step: cost of transport, torques, toe touchdown speeds)")
    add_output_render_flags(p)
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("render", help="re-render a saved run (video, filmstrip, figures)")
    p.add_argument("run", metavar="RUN_DIR", help="a folder written by `mjbound run --out`")
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--json", action="store_true", help="print what was written as JSON")
    add_output_render_flags(p)
    p.set_defaults(func=cmd_render)

    p = sub.add_parser("plot", help="the Figs. 4-6 style plots of a saved run")
    p.add_argument("run", metavar="RUN_DIR", help="a folder written by `mjbound run --out`")
    p.add_argument("--out", metavar="DIR", help="where to write (default: the run folder)")
    p.add_argument("--cycles", metavar="A,B",
                   help="the two cycles of the phase portraits (default 10,11, as the paper)")
    p.add_argument("--json", action="store_true", help="print the figures written as JSON")
    p.set_defaults(func=cmd_plot)

    p = sub.add_parser("view", help="watch a scenario live in mujoco.viewer")
    add_run_options(p)
    p.add_argument("--seconds", type=float, metavar="N", help="close by itself N s after its first frame")
    p.add_argument("--json", action="store_true", help="print the session summary as JSON")
    p.set_defaults(func=cmd_view)
