"""How far the bound at 1.5 m/s forgives: its survival over a grid of starts and
under small changes of one gain; writes
docs/bound/basin.json and docs/bound/basin.png.

    python scripts/docs/bound_basin.py [--speed 1.5] [--grid 21] [--gains 16]
        [--nthread 2] [--out docs/bound/basin.json]

For the `bound` scenario, through its schedule:
  starts  a grid of initial forward speeds (2/3 to 4/3 of the command) by initial pitch
          rates (-1 to 2 rad/s), the box the report's random starts draw from
          (`bound_report.py`'s starts group, drawn on the figure), 8 s each: which run
          to the end;
  gain    the gains at the command held fixed (bound.schedule none) and
          bound.speed_gain moved by up to +-0.002 in --gains steps, 30 s from the
          scenario's start: status, time of the fall, strikes and stride speed CV. A
          gait whose fate flips between neighbouring gains has a start that lands on a
          chaotic transient, not in the orbit's basin.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed", type=float, default=1.5)
    ap.add_argument("--grid", type=int, default=21, help="starts per axis")
    ap.add_argument("--gains", type=int, default=16, help="gain steps")
    ap.add_argument("--nthread", type=int, default=2)
    ap.add_argument("--out", default="docs/bound/basin.json")
    args = ap.parse_args(argv)
    from mjbound.config.paths import check_output_file
    from mjbound.errors import UsageError
    try:
        out_dir = str(check_output_file(args.out, "--out").parent)
    except UsageError as err:  # a bad --out is refused before any run
        print(err, file=sys.stderr)
        return 2
    import numpy as np

    from mjbound.config import RunConfig, replace
    from mjbound.config.scenarios import SCENARIOS
    from mjbound.control import bound_schedule
    from mjbound.sim.batch import run_batch

    v = args.speed
    speeds = np.linspace(2 / 3 * v, 4 / 3 * v, args.grid)
    rates = np.linspace(-1.0, 2.0, args.grid)
    offsets = np.linspace(-0.002, 0.002, args.gains)
    base = replace(RunConfig(), {**SCENARIOS["bound"], "scenario.speed_command": repr(v),
                                 "scenario.initial_speed": v})
    held = {**bound_schedule.values_at(base.bound.schedule, v), "bound.schedule": "none"}
    k0 = held["bound.speed_gain"]
    starts = [replace(base, {"scenario.duration": 8.0, "scenario.initial_speed": float(s),
                             "scenario.initial_pitch_rate": float(w)})
              for w in rates for s in speeds]
    gains = [replace(base, {**held, "scenario.duration": 30.0,
                            "bound.speed_gain": k0 + float(d)}) for d in offsets]
    results = run_batch(starts + gains, nthread=args.nthread)
    t_end = np.array([r.summary["t_end_s"] for r in results[:len(starts)]])
    survived = (t_end >= 8.0 - 1e-6).reshape(len(rates), len(speeds))
    gain_rows = [{"speed_gain": k0 + float(d), "status": r.summary["status"],
                  "t_end_s": r.summary["t_end_s"], "swing_strikes": r.summary["swing_strikes"],
                  "stride_speed_cv": r.summary["stride_speed_cv"]}
                 for d, r in zip(offsets, results[len(starts):])]
    row = {"scenario": "bound", "speed_gain": k0,
           "starts": {"initial_speed": speeds.tolist(), "initial_pitch_rate": rates.tolist(),
                      "survived": survived.astype(int).tolist(),
                      "t_end_s": t_end.reshape(survived.shape).tolist()},
           "gain": gain_rows}
    print(json.dumps({"bound": {"starts_survived": int(survived.sum()),
                                "starts": int(survived.size),
                                "gains_ok": sum(g["status"] == "ok" for g in gain_rows),
                                "gains": len(gain_rows)}}), flush=True)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from bound_report import cases  # the report beside this script: its random starts

    draws = [(x["scenario.initial_speed"], x["scenario.initial_pitch_rate"])
             for _, command, x, _, _ in cases("starts") if float(command) == v]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    st, ax = row["starts"], axes[0]
    ds, dw = np.ptp(speeds) / max(len(speeds) - 1, 1), np.ptp(rates) / max(len(rates) - 1, 1)
    ax.imshow(np.array(st["survived"]), origin="lower", cmap="Greens", vmin=0, vmax=1.3,
              aspect="auto", extent=(speeds[0] - ds / 2, speeds[-1] + ds / 2,
                                     rates[0] - dw / 2, rates[-1] + dw / 2))
    if draws:
        ax.plot(*zip(*draws), "k+", ms=7, label="the report's 16 random starts")
        ax.legend(fontsize=7, loc="upper right")
    ax.set_title(f"{int(np.sum(st['survived']))} of {len(speeds) * len(rates)} "
                 "starts run 8 s (green)", fontsize=9)
    ax.set_xlabel("initial forward speed, m/s")
    ax.set_ylabel("initial pitch rate, rad/s")
    ax = axes[1]
    g = row["gain"]
    ax.plot([1e3 * (x["speed_gain"] - row["speed_gain"]) for x in g],
            [x["t_end_s"] for x in g], "o-",
            label=f"{sum(x['status'] == 'ok' for x in g)} of {len(g)} run 30 s")
    ax.set_xlabel("bound.speed_gain - its value at the command (x 1e-3)")
    ax.set_ylabel("seconds run (30: to the end)")
    ax.legend(fontsize=8)
    fig.suptitle(f"The bound at {v:g} m/s: starts and gains that run",
                 fontsize=10)
    fig.tight_layout()
    os.makedirs(out_dir, exist_ok=True)  # --out was checked: its folder can be made
    fig.savefig(os.path.join(out_dir, "basin.png"), dpi=110)
    plt.close(fig)
    tmp = args.out + ".tmp"
    with open(tmp, "w") as fh:
        json.dump({"command": " ".join(["python scripts/docs/bound_basin.py"]
                                       + (argv if argv is not None else sys.argv[1:])),
                   "speed": v, "variants": {"bound": row}}, fh, indent=1)
        fh.write("\n")
    os.replace(tmp, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
