"""Does a gait return after a push? Stride statistics before, just after and long after
a push of the trunk's forward speed, for several push sizes, in one batch.

    python scripts/tools/push_recovery.py [--config docs/analysis/regular_slow_gait.json]
                                          [--pushes 0,-0.3,-0.1,0.1,0.3]

Prints, per push: status, and (mean stride period s, its coefficient of variation,
mean speed m/s) over 5-10 s (before the push at 10 s), 10-12 s and 20-30 s.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from mjbound import config as cfg  # the config layer loads no mujoco

ROOT = Path(__file__).resolve().parents[2]  # scripts/tools/ -> the repository


def window(rows, a: float, b: float) -> list[float]:
    t = np.array([r["t_start"] for r in rows])
    d = np.array([r["duration_s"] for r in rows])
    v = np.array([r["mean_speed_mps"] for r in rows])
    m = (t >= a) & (t < b)
    if not m.any():
        return [float("nan")] * 3
    return [float(d[m].mean()), float(d[m].std() / d[m].mean()), float(v[m].mean())]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=str(ROOT / "docs" / "analysis" / "regular_slow_gait.json"))
    ap.add_argument("--pushes", default="0,-0.3,-0.1,0.1,0.3", help="m/s, comma-separated")
    args = ap.parse_args(argv)
    from mjbound.sim.batch import run_batch  # after the parse: --help loads no mujoco

    base = cfg.load(args.config)
    pushes = [float(p) for p in args.pushes.split(",")]
    runs = run_batch([cfg.replace(base, {"scenario.duration": 30.0, "scenario.push_time": 10.0,
                                         "scenario.push_speed": p}) for p in pushes])
    for p, r in zip(pushes, runs):
        print(json.dumps({"push_mps": p, "status": r.summary["status"],
                          "before": window(r.strides, 5, 10),
                          "just_after": window(r.strides, 10, 12),
                          "later": window(r.strides, 20, 30)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
