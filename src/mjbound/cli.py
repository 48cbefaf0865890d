"""The `mjbound` command: thin parsing around one library call per subcommand.

Exit status: 0 when the work ran (whatever a simulation's status), 2 for bad input
(one line on stderr, no traceback, no output folder written), 3 when this machine
cannot do it (no headless OpenGL for rendering, no display for the viewer).
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

from . import config as cfg
from .progress import Progress

EXIT_BAD_INPUT = 2
EXIT_ENVIRONMENT = 3
PAPER_SCHEDULE = "2.5@0,1.6@6.2"  # m/s: 2.5 until 6.2 s, then 1.6 (the paper's Fig. 6)

#: Scenario presets: the config fields each sets before --incline, --duration, --set.
SCENARIOS = {
    "open-loop": {"scenario.name": "open-loop", "scenario.controller": "open-loop"},
    "speed-control": {"scenario.name": "speed-control", "scenario.controller": "tracking",
                      "scenario.speed_command": PAPER_SCHEDULE, "scenario.duration": 12.0},
}


class UsageError(Exception):
    """Bad command-line input; the message is printed as one line."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, as for every bad input
        raise UsageError(message)


def build_config(args: argparse.Namespace) -> cfg.RunConfig:
    """The RunConfig a run-like command's options describe: file, preset, flags, --set."""
    base = cfg.load(args.config) if getattr(args, "config", None) else cfg.RunConfig()
    values = dict(SCENARIOS[args.scenario])
    if args.duration is not None:
        values["scenario.duration"] = args.duration
    if args.incline is not None:
        values["scenario.incline"] = args.incline
    if args.controller is not None:
        values["scenario.controller"] = args.controller
    if args.speed is not None:
        values["scenario.speed_command"] = args.speed
    config = cfg.replace(base, values)
    return cfg.apply_overrides(config, args.set or [])


def config_from_args(args: str) -> cfg.RunConfig:
    """The config a run-like command's options ARGS (one shell-quoted string, e.g.
    "--scenario speed-control --speed 1.6") describe, for scripts that take them."""
    import shlex

    parser = _Parser()
    _add_run_options(parser)
    return build_config(parser.parse_args(shlex.split(args)))


def _add_run_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scenario", choices=sorted(SCENARIOS), default="open-loop",
                   help="experiment preset (default: open-loop)")
    p.add_argument("--config", metavar="FILE", help="JSON config file (e.g. a summary.json)")
    p.add_argument("--duration", type=float, metavar="S", help="simulated seconds")
    p.add_argument("--incline", type=float, metavar="RAD",
                   help="ground slope in rad, uphill positive")
    p.add_argument("--controller", choices=("tracking", "paper-pd", "open-loop", "passive"),
                   help="controller (default: the scenario's)")
    p.add_argument("--speed", metavar="CMD",
                   help="speed command: 2.0 (m/s) or a schedule 2.5@0,1.6@6.2 (SPEED@TIME)")
    p.add_argument("--set", action="append", metavar="SECTION.FIELD=VALUE",
                   help="override any config field, e.g. robot.spring_k=4000 (repeatable)")


def _add_render_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--slowdown", type=float, default=1.0, metavar="X",
                   help="video plays X times slower than real time (default 1: real time)")
    p.add_argument("--fps", type=float, default=30.0, help="video frames per second")
    p.add_argument("--size", default="640x480", metavar="WxH", help="video size in pixels")
    p.add_argument("--quality", choices=("fast", "standard", "high"), default="standard",
                   help="render preset: fast (no shadows, reflections, anti-aliasing), "
                        "standard (reflections), high (everything; slow on software GL)")
    p.add_argument("--no-overlay", action="store_true",
                   help="no time/phase/speed overlay on the video")


def _video_options(args: argparse.Namespace):
    from .render_options import RenderError, VideoOptions

    width, x, height = args.size.lower().partition("x")
    try:
        w, h = int(width), int(height)
    except ValueError:
        raise RenderError(f"--size {args.size!r} is not WIDTHxHEIGHT in pixels") from None
    if not x:
        raise RenderError(f"--size {args.size!r} is not WIDTHxHEIGHT in pixels")
    opt = VideoOptions(width=w, height=h, fps=args.fps, slowdown=args.slowdown,
                       quality=args.quality, overlay=not args.no_overlay)
    opt.check()
    return opt


def _check_image_path(path: str | None, suffixes: tuple[str, ...], flag: str) -> None:
    if path is not None and Path(path).suffix.lower() not in suffixes:
        raise UsageError(f"{flag} {path!r} must end in {' or '.join(suffixes)}")


def _render_outputs(args, model_config, log, rows, *, quiet: bool) -> list[str]:
    """Video, filmstrip and figures that a run or render command asked for."""
    from .model import build_model
    from .render import filmstrip, write_video

    written = []
    if args.video:
        with Progress("rendering", enabled=not quiet) as bar:
            info = write_video(build_model(model_config), log, args.video,
                               options=_video_options(args), progress=bar.update)
        written.append(f"{info['path']} ({info['frames']} frames)")
    if args.filmstrip:
        if not rows:
            raise UsageError("--filmstrip needs at least one complete bounding cycle")
        k = min(args.cycle, len(rows) - 1)
        info = filmstrip(build_model(model_config), log, args.filmstrip,
                         t_start=rows[k]["t_start"], t_end=rows[k]["t_end"])
        written.append(info["path"])
    if args.figures:
        from . import figures

        written += [str(p) for p in figures.plot_all(log, args.figures).values()]
        written.append(str(figures.energy(build_model(model_config), log,
                                          Path(args.figures) / "energy.png",
                                          model_config.substeps)))
    return written


def _add_output_render_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("--video", metavar="PATH", help="render the run to an MP4 (or .gif)")
    p.add_argument("--filmstrip", metavar="PNG", help="snapshots across one cycle, one PNG")
    p.add_argument("--cycle", type=int, default=10,
                   help="cycle of the filmstrip (default 10, as the paper's Fig. 4)")
    p.add_argument("--figures", metavar="DIR", help="write the Figs. 4-6 style plots here")
    _add_render_options(p)


def _prepare_render(args) -> None:
    """Check render options and pick the GL backend before anything is simulated."""
    _check_image_path(args.video, (".mp4", ".gif"), "--video")
    _check_image_path(args.filmstrip, (".png",), "--filmstrip")
    if args.video:
        _video_options(args)
    if args.video or args.filmstrip:
        from . import gl

        gl.ensure()


def _cmd_run(args: argparse.Namespace) -> int:
    config = build_config(args)
    _prepare_render(args)
    from .run import run, write_outputs

    with Progress("simulating", enabled=not args.json and not args.quiet) as bar:
        result = run(config, progress=bar.update, energetics=not args.no_energetics)
    if args.out:
        write_outputs(result, args.out)
    written = _render_outputs(args, config, result.log, result.strides,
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
        if args.out:
            print(f"wrote {args.out}/summary.json, log.npz, strides.csv")
        for item in written:
            print(f"wrote {item}")
    return 0


def _load_run(folder: str):
    """(config, log, strides) of a run folder written by `mjbound run --out`."""
    from .metrics import strides
    from .run import read_log

    path = Path(folder)
    if not (path / "summary.json").is_file() or not (path / "log.npz").is_file():
        raise UsageError(f"{folder!r} is not a run folder: it needs summary.json and log.npz "
                         "(write one with `mjbound run --out DIR`)")
    config = cfg.load(path / "summary.json")
    log = read_log(path)
    return config, log, strides(log)


def _cmd_render(args: argparse.Namespace) -> int:
    if not (args.video or args.filmstrip or args.figures):
        raise UsageError("nothing to render: give --video PATH, --filmstrip PNG or "
                         "--figures DIR")
    _prepare_render(args)
    config, log, rows = _load_run(args.run)
    written = _render_outputs(args, config, log, rows, quiet=args.quiet or args.json)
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


def _cmd_plot(args: argparse.Namespace) -> int:
    from . import figures

    _, log, rows = _load_run(args.run)
    cycles = _cycles(args.cycles)
    if cycles is not None and not all(0 <= c < len(rows) for c in cycles):
        raise UsageError(f"--cycles {args.cycles!r}: the run has cycles 0 to {len(rows) - 1}")
    paths = figures.plot_all(log, args.out or args.run, cycles=cycles)
    if args.json:
        print(json.dumps({name: str(p) for name, p in paths.items()}))
    else:
        for path in paths.values():
            print(f"wrote {path}")
    return 0


def _cmd_view(args: argparse.Namespace) -> int:
    if args.seconds is not None and not args.seconds > 0:
        raise UsageError(f"--seconds {args.seconds!r} must be positive")
    config = build_config(args)
    from .viewer import view

    summary = view(config, seconds=args.seconds)
    print(json.dumps(summary) if args.json else
          f"viewer closed after {summary['wall_time_s']:.1f} s: simulated "
          f"{summary['sim_time_s']:.2f} s ({summary['real_time_factor']:.2f}x real time), "
          f"status {summary['status']}")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from .sweep import define, plot, run_sweep

    config = build_config(args)
    if args.threads < 0:
        raise UsageError(f"--threads {args.threads} must be >= 0 (0: one per core)")
    sweep = define(config, args.grid or [], samples=args.samples, seed=args.seed)
    with Progress(f"sweep of {len(sweep.points)}", enabled=not args.json) as bar:
        summary = run_sweep(sweep, args.out, chunk=args.chunk, nthread=args.threads,
                            scheduler=args.scheduler, energetics=args.energetics,
                            progress=bar.update)
    summary["plot"] = str(plot(args.out, args.plot))
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"{summary['points']} runs ({summary['computed']} computed, {summary['reused']} "
              f"reused): {summary['ok']} ok, {summary['fell']} fell, {summary['diverged']} "
              f"diverged; wrote {args.out}/results.csv, sweep.json, {summary['plot']}")
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {args.out!r} exists and is not a folder")
    from . import gl

    gl.ensure()
    from .reproduce import reproduce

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
              f"in {summary['wall_time_s']:.0f} s")
    return 0


def _cmd_search(args: argparse.Namespace) -> int:
    from .gait_search import cma_search, search

    config = build_config(args)
    with Progress("searching", enabled=not args.json) as bar:
        if args.method == "cma":
            report = cma_search(config, samples=args.samples, seed=args.seed,
                                rounds=args.rounds, workers=args.workers,
                                target_speed=args.target_speed, space=args.space,
                                sigma=args.sigma,
                                progress=bar.update)
        else:
            report = search(config, samples=args.samples, seed=args.seed, rounds=args.rounds,
                            workers=args.workers, refine=args.refine, progress=bar.update)
    if args.write:
        Path(args.write).write_text(json.dumps(report["best_config"], indent=2) + "\n")
    print(json.dumps(report, indent=None if args.json else 2))
    return 0


def _cmd_calibrate(args: argparse.Namespace) -> int:
    from .gait_search import calibrate

    config = build_config(args)
    out = Path(args.write)
    if out.suffix.lower() != ".json":
        raise UsageError(f"--write {args.write!r} must end in .json")
    with Progress("calibrating", enabled=not args.json) as bar:
        report = calibrate(config, target_speed=args.target_speed,
                           target_cycles=args.target_cycles, space=args.space,
                           samples=args.samples, rounds=args.rounds, seed=args.seed,
                           sigma=args.sigma, nthread=args.threads,
                           double_stance_weight=args.double_stance_weight,
                           bound_weight=args.bound_weight, progress=bar.update)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_suffix(".json.partial")
    tmp.write_text(json.dumps({"config": report["best_config"],
                               "calibration": {k: v for k, v in report.items()
                                               if k != "best_config"}}, indent=2) + "\n")
    tmp.replace(out)
    s = report["best_summary"]
    print(json.dumps(report) if args.json else
          f"best score {report['best_score']:.3f} after {report['evaluated']} candidates: "
          f"{s['mean_speed_mps']:.2f} m/s, {s['cycles']} cycles; wrote {out} "
          f"(mjbound run --config {out})")
    return 0


def _cmd_stride_map(args: argparse.Namespace) -> int:
    from .model import Layout, build_model
    from .run import run
    from .stride_map import describe, identify, push_ends

    if not 0 < args.dither <= 0.3:
        raise UsageError(f"--dither {args.dither!r} must be in (0, 0.3] rad")
    if args.runs < 2:
        raise UsageError(f"--runs {args.runs} must be at least 2 (even runs fit, odd score)")
    config = build_config(args)
    with Progress(f"stride map, {args.runs} runs", enabled=not args.json) as bar:
        try:
            report, _, _ = identify(config, runs=args.runs, dither=args.dither,
                                    nthread=args.threads, progress=bar.update)
        except cfg.ConfigError as exc:
            raise UsageError(str(exc)) from None
        plain = run(config)
    # counted over the strides the summary's push_end_consistency covers
    ends = push_ends(plain.log, plain.config, Layout.of(build_model(plain.config)),
                     after=plain.summary["t_end_s"] / 4)
    report["undithered"] = {k: plain.summary[k] for k in (
        "status", "mean_speed_mps", "stride_period_cv", "stride_speed_cv",
        "push_end_consistency")} | {"push_ends": ends}
    if args.json:
        print(json.dumps(report))
        return 0
    for m in report["models"]:
        print(describe(m))
    u = report["undithered"]
    consistency = u["push_end_consistency"]
    print(f"without dither: {u['status']}, {u['mean_speed_mps']:.2f} m/s, push-end "
          f"consistency {'-' if consistency is None else f'{consistency:.2f}'} ("
          + "; ".join(f"{leg}: " + ", ".join(f"{k} {v}" for k, v in c.items() if v and k != "stances")
                      + f" of {c['stances']}" for leg, c in ends.items()) + ")")
    return 0


def _cmd_analyze(args: argparse.Namespace) -> int:
    from .periodic import find_periodic

    if args.what == "stride-map":
        return _cmd_stride_map(args)
    if args.iterations < 1:
        raise UsageError(f"--iterations {args.iterations} must be at least 1")
    config = build_config(args)
    report = find_periodic(config, iterations=args.iterations, nthread=args.threads)
    if args.json:
        print(json.dumps(report))
    else:
        mags = sorted((abs(complex(*m)) for m in report["floquet_multipliers"]), reverse=True)
        print(f"fixed point {'found' if report['converged'] else 'NOT found'} after "
              f"{report['iterations']} Newton iterations, residual {report['residual']:.3g}; "
              f"stride period {report['stride_period_s']:.3f} s")
        print("Floquet multipliers |lambda|: " + ", ".join(f"{m:.3g}" for m in mags[:6])
              + (" ..." if len(mags) > 6 else ""))
        verdict = "stable" if report["stable"] else "unstable (a multiplier outside the unit circle)"
        print(verdict + ("" if report["converged"] else
                         " at the last iterate, which is not a fixed point"))
        check = report["jacobian_check"]
        print(f"Jacobian at 100x the step: {check['columns_agreeing']} of {check['columns']} "
              "columns agree" + ("" if check["columns_agreeing"] == check["columns"] else
                                 " (the map jumps within 1e-4 of a scale of this point)"))
    return 0


def _cmd_validate(args: argparse.Namespace) -> int:
    from .validate import as_dicts, table, validate

    with Progress("validating", enabled=not args.json) as bar:
        rows = validate(progress=bar.update)
    failed = [r for r in rows if not r.passed]
    if args.json:
        print(json.dumps({"passed": not failed, "rows": as_dicts(rows)}))
    else:
        print(table(rows))
        print(f"{len(rows) - len(failed)} of {len(rows)} rows pass")
    return 1 if failed else 0


def _cmd_fields(args: argparse.Namespace) -> int:
    rows = cfg.describe_fields()
    if args.json:
        print(json.dumps(rows))
    else:
        for r in rows:
            print(f"{r['name']:32s} {r['default']!s:>14s} {r['unit']:8s} {r['range']:18s} "
                  f"{r['source']}")
    return 0


def make_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="mjbound", description=__doc__.splitlines()[0])
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress details")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("run", help="simulate one scenario")
    _add_run_options(p)
    p.add_argument("--out", metavar="DIR", help="write summary.json, log.npz, strides.csv")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.add_argument("--quiet", action="store_true", help="print nothing unless --json")
    p.add_argument("--no-energetics", action="store_true",
                   help="skip the energy bookkeeping (a replay of the log, ~7 %% of a run)")
    _add_output_render_flags(p)
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("render", help="re-render a saved run (video, filmstrip, figures)")
    p.add_argument("run", metavar="RUN_DIR", help="a folder written by `mjbound run --out`")
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--json", action="store_true", help="print what was written as JSON")
    _add_output_render_flags(p)
    p.set_defaults(func=_cmd_render)

    p = sub.add_parser("plot", help="the Figs. 4-6 style plots of a saved run")
    p.add_argument("run", metavar="RUN_DIR", help="a folder written by `mjbound run --out`")
    p.add_argument("--out", metavar="DIR", help="where to write (default: the run folder)")
    p.add_argument("--cycles", metavar="A,B",
                   help="the two cycles of the phase portraits (default 10,11, as the paper)")
    p.add_argument("--json", action="store_true", help="print the figures written as JSON")
    p.set_defaults(func=_cmd_plot)

    p = sub.add_parser("view", help="watch a scenario live in mujoco.viewer")
    _add_run_options(p)
    p.add_argument("--seconds", type=float, metavar="N", help="close by itself after N s")
    p.add_argument("--json", action="store_true", help="print the session summary as JSON")
    p.set_defaults(func=_cmd_view)

    p = sub.add_parser("sweep", help="a grid or random sample over config fields, batched")
    _add_run_options(p)
    p.add_argument("--grid", action="append", metavar="FIELD=START:STOP:N",
                   help="N evenly spaced values (repeatable: the grid is the product); "
                        "with --samples, FIELD=LO:HI ranges")
    p.add_argument("--samples", type=int, metavar="N", help="N random points instead of a grid")
    p.add_argument("--seed", type=int, default=0, help="seed of --samples")
    p.add_argument("--threads", type=int, default=0, help="batch threads (0: one per core)")
    p.add_argument("--chunk", type=int, default=32, help="simulations per batch")
    p.add_argument("--out", required=True, metavar="DIR",
                   help="sweep folder: sweep.json, results.csv, plot (rerun to resume)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="run the chunks on this Dask scheduler (mjbound[distributed])")
    p.add_argument("--plot", default="mean_speed_mps", metavar="FIGURE",
                   help="summary figure to plot (default mean_speed_mps)")
    p.add_argument("--energetics", action="store_true",
                   help="also the energy bookkeeping per run (cost_of_transport; slower)")
    p.add_argument("--json", action="store_true", help="print the sweep summary as JSON")
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("reproduce", help="the paper's experiments, videos, figures, report.md")
    p.add_argument("--out", default="renders", metavar="DIR", help="default: renders/")
    p.add_argument("--fast", action="store_true", help="2 s runs, small videos (smoke test)")
    p.add_argument("--quality", choices=("fast", "standard", "high"), default="standard")
    p.add_argument("--json", action="store_true", help="print reproduce.json's content")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("search-gait", help="search the paper's unspecified gait parameters")
    _add_run_options(p)
    p.add_argument("--samples", type=int, default=96, help="candidates per round")
    p.add_argument("--rounds", type=int, default=3, help="coarse-to-fine rounds")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--workers", type=int, default=0, help="processes (0: one per core)")
    p.add_argument("--method", choices=("grid", "cma"), default="grid",
                   help="coarse-to-fine random boxes (default) or CMA-ES from the config")
    p.add_argument("--refine", action="store_true",
                   help="search around the --config/--set values instead of the whole box")
    p.add_argument("--sigma", type=float, default=0.15,
                   help="CMA-ES initial step, as a share of each field's box (cma only)")
    p.add_argument("--target-speed", type=float, default=1.5, metavar="MPS",
                   help="mean speed the score aims at (default 1.5, the paper's; cma only)")
    p.add_argument("--space", choices=("full", "library", "effort", "effort-wide"),
                   default="full",
                   help="searched fields: full (default) or library (controller posture "
                        "only, for the tracking controller's gait library), effort (library "
                        "plus the stance torques), effort-wide (with wider touchdown "
                        "posture boxes); cma only")
    p.add_argument("--write", metavar="FILE", help="write the best config as JSON")
    p.add_argument("--json", action="store_true", help="one-line JSON report")
    p.set_defaults(func=_cmd_search)

    p = sub.add_parser("calibrate", help="fit the paper's free parameters to a target, "
                       "batched CMA-ES; writes a config file")
    _add_run_options(p)
    p.add_argument("--target-speed", type=float, default=1.5, metavar="MPS",
                   help="mean speed to fit (default 1.5, the paper's)")
    p.add_argument("--target-cycles", type=float, default=16.0, metavar="N",
                   help="bounding cycles in the run's duration (default 16, the paper's)")
    p.add_argument("--space", choices=("full", "library", "effort", "effort-wide"),
                   default="full", help="fitted fields (see search-gait)")
    p.add_argument("--samples", type=int, default=16, help="CMA-ES population")
    p.add_argument("--rounds", type=int, default=20, help="CMA-ES generations")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--sigma", type=float, default=0.15)
    p.add_argument("--threads", type=int, default=0, help="batch threads (0: one per core)")
    p.add_argument("--double-stance-weight", type=float, default=6.0,
                   help="score weight of double stance above 8 %% (default 6)")
    p.add_argument("--bound-weight", type=float, default=2.0,
                   help="score weight of cycles that are not a true bound (default 2)")
    p.add_argument("--write", default="calibrated.json", metavar="FILE",
                   help="config file for `mjbound run --config` (default calibrated.json)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_calibrate)

    p = sub.add_parser("analyze", help="gait analysis: `analyze periodic` (return map, "
                       "fixed point, Floquet multipliers), `analyze stride-map` (how far "
                       "a per-stride speed controller can reach; open loop)")
    p.add_argument("what", choices=("periodic", "stride-map"))
    _add_run_options(p)
    p.add_argument("--iterations", type=int, default=8, help="Newton iterations (periodic)")
    p.add_argument("--runs", type=int, default=16,
                   help="stride-map: dithered runs, even ones fit, odd ones score")
    p.add_argument("--dither", type=float, default=0.08,
                   help="stride-map: touchdown-angle dither, rad (scenario.touchdown_dither)")
    p.add_argument("--threads", type=int, default=0)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_analyze)

    p = sub.add_parser("validate", help="the simulation against analytic results (exit 1 "
                       "if a row fails)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_validate)

    p = sub.add_parser("fields", help="list every config field with unit, range and source")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_cmd_fields)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = make_parser()
    try:
        args = parser.parse_args(argv)
        logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                            format="%(levelname)s %(name)s: %(message)s")
        return args.func(args)
    except (UsageError, cfg.ConfigError) as exc:
        print(f"mjbound: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:  # environment and render-option errors, by class name
        # (their modules import mujoco, which this module must not do at import time)
        kind = type(exc).__name__
        if kind in ("GLError", "ViewerError"):
            print(f"mjbound: error: {exc}", file=sys.stderr)
            return EXIT_ENVIRONMENT
        if kind == "RenderError":
            print(f"mjbound: error: {exc}", file=sys.stderr)
            return EXIT_BAD_INPUT
        raise
    except KeyboardInterrupt:
        print("mjbound: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
