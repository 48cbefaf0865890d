"""Broad random exploration of the open-loop gait's free parameters for a clean bound.

The target is a true bound (every cycle a back-only and a front-only stance, double
stance under 10 %) at 1.5 m/s +-15 %. The CMA-ES searches (`mjbound calibrate`)
refine around a start; this script samples the whole box of the fields
the paper leaves open, plus our discrete controller choices, in batches, and
records per candidate the statistics of the run's second half (after the start's
transient), so that the reachable region of (speed, double stance, bound share,
stride scatter) can be plotted (scripts/docs/plot_explore.py,
docs/figures/explore_bound.png). Every candidate runs on the hard floor
(docs/analysis/hard_floor.json: MuJoCo's impedance, 0.7 ms at a 0.25 ms step) unless
`--fix` sets a solver field (explore_frames.csv: the soft pad's 15 ms at a 0.5 ms
step, from a 5 cm drop).

    python scripts/docs/explore_bound.py --samples 3072 --seed 1 --no-frame-choices \
        --out docs/gait_search/explore.csv
    python scripts/docs/explore_bound.py --samples 3072 --seed 2 \
        --fix solver.floor_timeconst=0.015 --fix solver.timestep=0.0005 \
        --fix scenario.initial_height=0.05 --out docs/gait_search/explore_frames.csv

About 6 minutes per 3072 samples on 2 cores (64 in 8 s). `--fix` holds a field at a
value but still draws it, so the other fields' draws do not change; with
`--no-frame-choices` the lift-off and touchdown frames are not drawn at all (they keep
the defaults), which changes every later draw.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time

import numpy as np

from mjbound import config as cfg  # the config layer loads no mujoco

BOX = {
    "gait.back_touchdown_angle": (-0.15, 0.5),
    "gait.front_touchdown_angle": (-0.15, 0.5),
    "gait.back_touchdown_knee": (0.0, 1.3),
    "gait.front_touchdown_knee": (0.0, 1.3),
    "gait.back_swing_knee": (0.3, 2.2),
    "gait.front_swing_knee": (0.3, 2.2),
    "gait.touchdown_window": (0.05, 1.0),
    "gait.servo_frequency": (6.0, 40.0),
    "robot.spring_free_length": (0.26, 0.38),
}
CHOICES = {
    "gait.unload_knee": ("fold", "hold", "extend"),
    "gait.liftoff_on_touchdown": ("off", "on"),
    "gait.liftoff_frame": ("ground", "trunk"),
    "gait.touchdown_frame": ("gravity", "trunk"),
}
FRAME_CHOICES = ("gait.liftoff_frame", "gait.touchdown_frame")


def late_stats(result, t_from: float) -> dict:
    rows = [r for r in result.strides if r["t_start"] >= t_from]
    if len(rows) < 3:
        return {"late_cycles": len(rows)}
    dur = np.array([r["duration_s"] for r in rows])
    ds = np.array([r["double_stance_s"] for r in rows])
    bound = np.array([r["back_stance_s"] > 0 and r["front_stance_s"] > 0 for r in rows])
    speed = np.array([r["mean_speed_mps"] for r in rows])
    return {"late_cycles": len(rows), "late_speed": float((speed * dur).sum() / dur.sum()),
            "late_double_stance": float(ds.sum() / dur.sum()),
            "late_bound_fraction": float(bound.mean()),
            "late_period_cv": float(dur.std() / dur.mean()),
            "late_speed_cv": float(speed.std() / max(speed.mean(), 1e-9))}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=512)
    ap.add_argument("--chunk", type=int, default=64)
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--out", required=True)
    ap.add_argument("--fix", action="append", default=[], metavar="FIELD=VALUE",
                    help="hold a field (box, choice or any other) at a value")
    ap.add_argument("--no-frame-choices", action="store_true",
                    help="do not draw the lift-off and touchdown frames (they keep their "
                         "defaults; how docs/gait_search/explore.csv was made)")
    args = ap.parse_args(argv)
    # after the parse: --help loads no mujoco
    from mjbound.analysis.contact_convergence import HARD_FLOOR
    from mjbound.sim.batch import run_batch

    rng = np.random.default_rng(args.seed)
    base = cfg.replace(cfg.RunConfig(), {**HARD_FLOOR, "scenario.duration": args.duration})
    try:  # parsed and range-checked once, by each field's type
        held = cfg.apply_overrides(cfg.RunConfig(), args.fix)
    except cfg.ConfigError as exc:
        print(f"explore_bound: {exc}", file=sys.stderr)
        return 2
    fixed = {}
    for item in args.fix:
        section, _, name = item.partition("=")[0].partition(".")
        fixed[f"{section}.{name}"] = getattr(getattr(held, section), name)
    choices = {k: c for k, c in CHOICES.items()
               if not (args.no_frame_choices and k in FRAME_CHOICES)}
    names = list(BOX) + list(choices)
    names += [k for k in fixed if k not in names]
    stats_keys = ["status", "t_end_s", "late_cycles", "late_speed", "late_double_stance",
                  "late_bound_fraction", "late_period_cv", "late_speed_cv"]
    t0 = time.perf_counter()
    with open(args.out, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=names + stats_keys)
        writer.writeheader()
        for start in range(0, args.samples, args.chunk):
            n = min(args.chunk, args.samples - start)
            cands = []
            for _ in range(n):
                v = {k: float(rng.uniform(lo, hi)) for k, (lo, hi) in BOX.items()}
                v.update({k: str(rng.choice(c)) for k, c in choices.items()})
                v.update(fixed)
                cands.append(v)
            results = run_batch([cfg.replace(base, v) for v in cands], nthread=args.threads)
            for v, r in zip(cands, results):
                row = {**v, "status": r.summary["status"], "t_end_s": r.summary["t_end_s"],
                       **late_stats(r, args.duration / 2)}
                writer.writerow(row)
            fh.flush()
            print(f"{start + n}/{args.samples} candidates, {time.perf_counter() - t0:.0f} s",
                  file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
