"""`mjbound sweep`, `calibrate` and `search-gait`: many runs of one base config.

Library modules are imported inside the handlers so that `--help` and bad input
return at once, before mujoco loads.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from .. import config as cfg
from ..config import paths
from ..errors import UsageError
from .options import add_run_options, add_space_option, build_config
from .progress import Progress


def _check_config_file(path: str, flag: str) -> Path:
    """A config file to write: ends in .json, in a writable folder, and if it exists
    already, one mjbound wrote (a config or a calibration), never a user's file."""
    out = Path(path)
    if out.suffix.lower() != ".json":
        raise UsageError(f"{flag} {path!r} must end in .json")
    paths.check_output_file(out, flag)
    if out.exists():
        try:
            data = json.loads(out.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError):
            data = None
        ours = isinstance(data, dict) and (
            set(data) == {"config", "calibration"} or (data and set(data) <= set(cfg.SECTIONS)))
        if not ours:
            raise UsageError(f"{flag} {path!r} exists and is not an mjbound config or "
                             "calibration file: mjbound overwrites only its own; choose "
                             "another name")
    return out


def cmd_sweep(args: argparse.Namespace) -> int:
    config = build_config(args)
    if args.threads < 0:
        raise UsageError(f"--threads {args.threads} must be >= 0 (0: one per core)")
    if args.chunk < 1:
        raise UsageError(f"--chunk {args.chunk} must be at least 1")
    paths.check_output_folder(args.out, paths.SWEEP_OUTPUTS)  # a sweep folder resumes
    from ..scale.sweep import FIGURES, define, plot, run_sweep  # after the input checks

    if args.plot not in FIGURES or args.plot in ("status", "reason"):
        raise UsageError(f"--plot {args.plot!r} is not a numeric summary figure: choose one "
                         f"of {', '.join(f for f in FIGURES if f not in ('status', 'reason'))}")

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


def cmd_search(args: argparse.Namespace) -> int:
    config = build_config(args)
    if args.write:
        _check_config_file(args.write, "--write")
    from ..analysis.gait_search import cma_search, search, write_best_config  # mujoco

    with Progress("searching", enabled=not args.json) as bar:
        if args.method == "cma":
            report = cma_search(config, samples=args.samples, seed=args.seed,
                                rounds=args.rounds, workers=args.workers,
                                target_speed=args.target_speed, space=args.space,
                                sigma=args.sigma, progress=bar.update)
        else:
            report = search(config, samples=args.samples, seed=args.seed, rounds=args.rounds,
                            workers=args.workers, refine=args.refine, progress=bar.update)
    if args.write:
        write_best_config(report, args.write)
    print(json.dumps(report, indent=None if args.json else 2))
    return 0


def cmd_calibrate(args: argparse.Namespace) -> int:
    config = build_config(args)
    out = _check_config_file(args.write, "--write")
    from ..analysis.gait_search import calibrate, write_calibration  # loads mujoco

    with Progress("calibrating", enabled=not args.json) as bar:
        report = calibrate(config, target_speed=args.target_speed,
                           target_cycles=args.target_cycles, space=args.space,
                           samples=args.samples, rounds=args.rounds, seed=args.seed,
                           sigma=args.sigma, nthread=args.threads,
                           double_stance_weight=args.double_stance_weight,
                           bound_weight=args.bound_weight, strike_weight=args.strike_weight,
                           clearance_weight=args.clearance_weight, progress=bar.update)
    write_calibration(report, out)
    s = report["best_summary"]
    print(json.dumps(report) if args.json else
          f"best score {report['best_score']:.3f} after {report['evaluated']} candidates: "
          f"{s['mean_speed_mps']:.2f} m/s, {s['cycles']} cycles; wrote {out} "
          f"(mjbound run --config {out})")
    return 0


def add_commands(sub) -> None:
    p = sub.add_parser("sweep", help="a grid or random sample over config fields, batched")
    add_run_options(p)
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
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("search-gait", help="search the paper's unspecified gait parameters")
    add_run_options(p)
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
    add_space_option(p, "searched fields: full (default) or library (controller posture "
                        "only, for the tracking controller's gait library), effort (library "
                        "plus the stance torques), effort-wide (with wider touchdown "
                        "posture boxes); cma only")
    p.add_argument("--write", metavar="FILE", help="write the best config as JSON")
    p.add_argument("--json", action="store_true", help="one-line JSON report")
    p.set_defaults(func=cmd_search)

    p = sub.add_parser("calibrate", help="fit the paper's free parameters to a target, "
                       "batched CMA-ES; writes a config file")
    add_run_options(p)
    p.add_argument("--target-speed", type=float, default=1.5, metavar="MPS",
                   help="mean speed to fit (default 1.5, the paper's)")
    p.add_argument("--target-cycles", type=float, default=16.0, metavar="N",
                   help="bounding cycles in the run's duration (default 16, the paper's)")
    add_space_option(p, "fitted fields (see search-gait)")
    p.add_argument("--samples", type=int, default=16, help="CMA-ES population")
    p.add_argument("--rounds", type=int, default=20, help="CMA-ES generations")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--sigma", type=float, default=0.15)
    p.add_argument("--threads", type=int, default=0, help="batch threads (0: one per core)")
    p.add_argument("--double-stance-weight", type=float, default=6.0,
                   help="score weight of double stance above 8 %% (default 6)")
    p.add_argument("--bound-weight", type=float, default=2.0,
                   help="score weight of cycles that are not a true bound (default 2)")
    p.add_argument("--strike-weight", type=float, default=1.0,
                   help="score weight of swing strikes per cycle (default 1)")
    p.add_argument("--clearance-weight", type=float, default=1.0,
                   help="score weight of a swing clearance below 20 mm, per 20 mm (default 1)")
    p.add_argument("--write", default="calibrated.json", metavar="FILE",
                   help="config file for `mjbound run --config` (default calibrated.json)")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_calibrate)
