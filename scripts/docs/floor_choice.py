"""The floor's contact parameters against what they cost: the toes' peak penetration
(at every physics step), the energy bookkeeping's residual, swing strikes and the
gait's speed, over the floor's time constant and the physics step, on the hard floor
and its open-loop gait (docs/analysis/hard_floor_gait.json; MuJoCo's impedance at
every time constant); writes docs/analysis/floor_choice.json and
docs/figures/floor_choice.png.

    python scripts/docs/floor_choice.py            # about 3 minutes on 2 cores

The hard floor (docs/analysis/hard_floor.json: solver.floor_timeconst 0.7 ms,
critically damped, at a 0.25 ms step) keeps the peak penetration within 3 mm over
every experiment and the bookkeeping's residual within 1 % (docs/floor.md); the 15 ms
row is the soft pad's time constant (docs/analysis/pad_floor.json).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BASE = ROOT / "docs/analysis/hard_floor_gait.json"  # the hard floor and its open-loop gait
TIMECONSTS = (0.015, 0.004, 0.002, 0.001, 0.0007, 0.0005)  # s (0.015: the soft pad's)
STEPS = (0.0005, 0.00025, 0.000125)  # s


def measure(timeconst: float, step: float, duration: float) -> dict:
    from mjbound import config as cfg  # after the argument parse: --help stays instant
    from mjbound.sim.run import run

    c = cfg.replace(cfg.load(BASE), {"scenario.duration": duration,
                                     "solver.floor_timeconst": timeconst,
                                     "solver.timestep": step})
    s = run(c, energetics=True).summary
    return {"floor_timeconst_s": timeconst, "timestep_s": step, "status": s["status"],
            "mean_speed_mps": s["mean_speed_mps"], "cycles": s["cycles"],
            "max_toe_penetration_m": s["max_toe_penetration_m"],
            "energy_balance_error": s["energy_balance_error"],
            "swing_strikes": s["swing_strikes"],
            "median_swing_clearance_m": s["median_swing_clearance_m"]}


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib  # only when drawing

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # after the backend is chosen

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10, 4))
    for step in STEPS:
        mine = [r for r in rows if r["timestep_s"] == step and r["status"] == "ok"]
        tc = [1000 * r["floor_timeconst_s"] for r in mine]
        ax.plot(tc, [1000 * r["max_toe_penetration_m"] for r in mine], "o-",
                label=f"step {1000 * step:g} ms")
        bx.plot(tc, [100 * r["energy_balance_error"] for r in mine], "o-",
                label=f"step {1000 * step:g} ms")
    ax.axhline(3.0, color="k", lw=0.8, ls="--")
    bx.axhline(1.0, color="k", lw=0.8, ls="--")
    for a, label in ((ax, "peak toe penetration (mm)"), (bx, "energy bookkeeping residual (%)")):
        a.set_xscale("log")
        a.set_xlabel("floor time constant (ms)")
        a.set_ylabel(label)
        a.legend()
        a.grid(alpha=0.3)
    fig.suptitle("Default open-loop gait, 10 s: the floor's time constant and the physics step")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="s per run")
    parser.add_argument("--out", type=Path, default=ROOT / "docs/analysis/floor_choice.json")
    parser.add_argument("--figure", type=Path, default=ROOT / "docs/figures/floor_choice.png")
    args = parser.parse_args()
    rows = []
    for step in STEPS:
        for tc in TIMECONSTS:
            if tc < 2 * step:
                continue  # MuJoCo would raise it to two steps
            rows.append(measure(tc, step, args.duration))
            print(json.dumps(rows[-1]), flush=True)
    args.out.write_text(json.dumps({"command": "python scripts/docs/floor_choice.py",
                                    "duration_s": args.duration, "rows": rows}, indent=1)
                        + "\n")
    plot(rows, args.figure)
    print(f"wrote {args.out} and {args.figure}")


if __name__ == "__main__":
    main()
