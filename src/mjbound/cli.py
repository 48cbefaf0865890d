"""The `mjbound` command: thin parsing around one library call per subcommand.

Exit status: 0 when the work ran (whatever a simulation's status), 2 for bad input
(one line on stderr, no traceback, no output folder written).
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

#: Scenario presets: the config fields each sets before --incline, --duration, --set.
SCENARIOS = {
    "open-loop": {"scenario.name": "open-loop", "scenario.controller": "open-loop"},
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


def _add_run_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scenario", choices=sorted(SCENARIOS), default="open-loop",
                   help="experiment preset (default: open-loop)")
    p.add_argument("--config", metavar="FILE", help="JSON config file (e.g. a summary.json)")
    p.add_argument("--duration", type=float, metavar="S", help="simulated seconds")
    p.add_argument("--incline", type=float, metavar="RAD",
                   help="ground slope in rad, uphill positive")
    p.add_argument("--controller", choices=("open-loop", "paper-pd", "tracking", "passive"),
                   help="controller (default: the scenario's)")
    p.add_argument("--speed", metavar="CMD",
                   help="speed command: 2.0 (m/s) or a schedule 2.5@0,1.6@6.2 (SPEED@TIME)")
    p.add_argument("--set", action="append", metavar="SECTION.FIELD=VALUE",
                   help="override any config field, e.g. robot.spring_k=4000 (repeatable)")


def _cmd_run(args: argparse.Namespace) -> int:
    from .run import run, write_outputs

    config = build_config(args)
    with Progress("simulating", enabled=not args.json and not args.quiet) as bar:
        result = run(config, progress=bar.update)
    if args.out:
        write_outputs(result, args.out)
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
    return 0


def _cmd_search(args: argparse.Namespace) -> int:
    from .gait_search import cma_search, search

    config = build_config(args)
    with Progress("searching", enabled=not args.json) as bar:
        if args.method == "cma":
            report = cma_search(config, samples=args.samples, seed=args.seed,
                                rounds=args.rounds, workers=args.workers, progress=bar.update)
        else:
            report = search(config, samples=args.samples, seed=args.seed, rounds=args.rounds,
                            workers=args.workers, refine=args.refine, progress=bar.update)
    if args.write:
        Path(args.write).write_text(json.dumps(report["best_config"], indent=2) + "\n")
    print(json.dumps(report, indent=None if args.json else 2))
    return 0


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
    p.set_defaults(func=_cmd_run)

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
    p.add_argument("--write", metavar="FILE", help="write the best config as JSON")
    p.add_argument("--json", action="store_true", help="one-line JSON report")
    p.set_defaults(func=_cmd_search)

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
    except KeyboardInterrupt:
        print("mjbound: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
