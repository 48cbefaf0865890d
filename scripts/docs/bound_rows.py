"""The bound controller against the period-one rows: 60 s at each constant command on
flat ground from the `bound` scenario's start, in one batch; writes a JSON table and
prints one line per command.

    python scripts/docs/bound_rows.py [--speeds 0.5 1.0 1.5 2.0 2.5] [--duration 60]
        [--set FIELD=VALUE ...] [--out docs/bound/rows.json]

Per command: status, the mean speed, how many strides from the 8th lie within ±5 % of
the command, the CVs of stride period and speed from the 8th stride, the true-bound
share, swing strikes (and when the last one was), the median swing clearance, the
shortest lower link against its travel limit, peak toe penetration and the cost of
transport.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np


def row(result, command: float, min_length: float) -> dict:
    from mjbound.metrics.contact import strikes

    s, log = result.summary, result.log
    late = result.strides[7:]
    speed = np.array([x["mean_speed_mps"] for x in late])
    period = np.array([x["duration_s"] for x in late])
    hits = strikes(log)
    lower = float(min(log["back_spring_length"].min(), log["front_spring_length"].min()))
    cv = lambda x: float(x.std() / x.mean()) if len(x) > 1 else None
    return {"command_mps": command, "status": s["status"], "t_end_s": s["t_end_s"],
            "mean_speed_mps": s["mean_speed_mps"],
            "strides_from_8th": len(late),
            "within_5pct_from_8th": int(np.sum(np.abs(speed / command - 1) <= 0.05)),
            "mean_from_8th_mps": float(speed.mean()) if len(late) else None,
            "period_cv_from_8th": cv(period), "speed_cv_from_8th": cv(speed),
            "bound_cycle_fraction": s["bound_cycle_fraction"],
            "swing_strikes": len(hits),
            "last_strike_s": max((h["t_start"] for h in hits), default=None),
            "median_swing_clearance_m": s["median_swing_clearance_m"],
            "min_lower_link_m": lower, "lower_link_limit_m": min_length,
            "max_toe_penetration_m": s["max_toe_penetration_m"],
            "cost_of_transport": s["cost_of_transport"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", type=float, nargs="+", default=[0.5, 1.0, 1.5, 2.0, 2.5])
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    ap.add_argument("--out", default="docs/bound/rows.json")
    args = ap.parse_args(argv)
    out_dir = os.path.dirname(os.path.abspath(args.out))
    if not os.path.isdir(out_dir):
        print(f"--out {args.out!r}: no directory {out_dir!r}", file=sys.stderr)
        return 2
    from mjbound.config import RunConfig, apply_overrides, replace
    from mjbound.config.scenarios import SCENARIOS
    from mjbound.sim.batch import run_batch

    configs = [apply_overrides(replace(RunConfig(), {
        **SCENARIOS["bound"], "scenario.speed_command": repr(v), "scenario.initial_speed": v,
        "scenario.duration": args.duration}), args.set) for v in args.speeds]
    results = run_batch(configs, nthread=2, energetics=True)
    rows = [row(r, v, c.robot.lower_link_min_length)
            for r, v, c in zip(results, args.speeds, configs)]
    for r in rows:
        print(json.dumps(r))
    with open(args.out, "w") as fh:
        json.dump({"command": " ".join(["python scripts/docs/bound_rows.py"] + (argv or sys.argv[1:])),
                   "rows": rows}, fh, indent=1)
        fh.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
