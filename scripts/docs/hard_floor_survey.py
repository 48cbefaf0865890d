"""The paper's experiments on hard floors: how the start's drop height decides
whether the open loop survives its first second, and each reproduce experiment's
outcome and peak toe penetration on the hard floor (docs/analysis/hard_floor.json:
MuJoCo's impedance, 0.7 ms at a 0.25 ms step) and on two other time constants and
steps, with the hard floor's open-loop gait (docs/analysis/hard_floor_gait.json);
writes docs/analysis/hard_floor_survey.json.

    python scripts/docs/hard_floor_survey.py       # about 12 minutes on 2 cores

Starts: 16 random ones (forward speed 1-2 m/s, pitch rate -1 to 2 rad/s, seeded) and
the default, flat and up the 0.1 rad incline, from a 5 cm drop (the default start) and
with the toes on the ground (Table 1's start). Experiments: those of `mjbound
reproduce` and a 60 s default run, with the toes on the ground.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BASE = ROOT / "docs/analysis/hard_floor_gait.json"  # the hard floor and its open-loop gait
FLOORS = {"0.7 ms at 0.25 ms (default)": {},
          "1 ms at 0.25 ms": {"solver.floor_timeconst": 0.001, "solver.timestep": 0.00025},
          "0.5 ms at 0.125 ms": {"solver.floor_timeconst": 0.0005,
                                 "solver.timestep": 0.000125}}
HEIGHTS = (0.05, 0.0)  # m: the default drop, and Table 1's toes on the ground


def starts_survey(values: dict) -> list[dict]:
    import numpy as np  # after the argument parse: --help stays instant

    from mjbound import config as cfg
    from mjbound.sim.batch import run_batch

    rng = np.random.default_rng(0)
    starts = [{"scenario.initial_speed": float(rng.uniform(1, 2)),
               "scenario.initial_pitch_rate": float(rng.uniform(-1, 2))} for _ in range(16)]
    rows = []
    for height in HEIGHTS:
        for incline in (0.0, 0.1):
            base = cfg.replace(cfg.load(BASE), {**values, "scenario.duration": 10.0,
                                                "scenario.incline": incline,
                                                "scenario.initial_height": height})
            rs = run_batch([base] + [cfg.replace(base, s) for s in starts])
            rows.append({"initial_height_m": height, "incline_rad": incline,
                         "default_start": rs[0].summary["status"],
                         "default_start_t_end_s": rs[0].summary["t_end_s"],
                         "random_starts_ok": sum(r.summary["status"] == "ok" for r in rs[1:]),
                         "random_starts": 16,
                         "falls_t_end_s": [r.summary["t_end_s"] for r in rs[1:]
                                           if r.summary["status"] != "ok"]})
            print(json.dumps(rows[-1]), flush=True)
    return rows


def experiments(values: dict) -> list[dict]:
    from mjbound import config as cfg
    from mjbound.experiments.reproduce import EXPERIMENTS
    from mjbound.sim.run import run

    rows = []
    for name, exp in [(e.name, e.values) for e in EXPERIMENTS] + [
            ("default_60s", {"scenario.duration": 60.0})]:
        c = cfg.replace(cfg.load(BASE), {**values, "scenario.initial_height": 0.0, **exp})
        s = run(c, energetics=True).summary
        rows.append({"experiment": name, **{k: s[k] for k in (
            "status", "t_end_s", "mean_speed_mps", "cycles", "bound_cycle_fraction",
            "double_stance_fraction", "swing_strikes", "median_swing_clearance_m",
            "max_toe_penetration_m", "energy_balance_error")}})
        print(json.dumps(rows[-1]), flush=True)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs/analysis/hard_floor_survey.json")
    args = parser.parse_args()
    out = {"command": "python scripts/docs/hard_floor_survey.py", "floors": {}}
    for label, values in FLOORS.items():
        out["floors"][label] = {"values": values,
                                "starts": starts_survey(values) if not values else None,
                                "experiments": experiments(values)}
    args.out.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
