"""How robust is the default gait? Rerun it from random starts and count survivors.

    python scripts/tools/robustness.py [--starts 16] [--duration 60] [--seed 0] [--config FILE]

Each start draws the forward speed (1.0–2.0 m/s) and the pitch rate (−1 to 2 rad/s)
at t = 0, the two initial conditions Table 1 leaves open; everything else is the
default configuration. Prints one JSON line per start and a summary line.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp

import numpy as np

from mjbound.config import RunConfig, load, replace  # the config layer loads no mujoco


def _one(args):
    from mjbound.sim.run import run  # here, not at the top: --help loads no mujoco

    base, speed, rate, duration = args
    s = run(replace(base, {"scenario.initial_speed": speed,
                           "scenario.initial_pitch_rate": rate,
                           "scenario.duration": duration})).summary
    return {"initial_speed": speed, "initial_pitch_rate": rate, "status": s["status"],
            "t_end_s": s["t_end_s"], "mean_speed_mps": s["mean_speed_mps"],
            "double_stance_fraction": s["double_stance_fraction"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts", type=int, default=16)
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--config", help="a config file (default: the default gait)")
    args = ap.parse_args(argv)
    base = load(args.config) if args.config else RunConfig()
    rng = np.random.default_rng(args.seed)
    jobs = [(base, float(rng.uniform(1.0, 2.0)), float(rng.uniform(-1.0, 2.0)), args.duration)
            for _ in range(args.starts)]
    with mp.get_context("spawn").Pool() as pool:
        rows = pool.map(_one, jobs)
    for row in rows:
        print(json.dumps(row))
    ok = [r for r in rows if r["status"] == "ok"]
    print(json.dumps({"starts": len(rows), "survived": len(ok), "duration_s": args.duration,
                      "median_t_end_s": float(np.median([r["t_end_s"] for r in rows])),
                      "mean_speed_mps_survivors": float(np.mean([r["mean_speed_mps"] for r in ok]))
                      if ok else None}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
