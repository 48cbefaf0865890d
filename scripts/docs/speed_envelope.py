"""How fast can Table 2's robot bound? Per-stride speeds of every gait-library entry
(open loop, 20 s) against the paper's commands, as a figure for the docs. Each entry's
values are set over the hard floor and its open-loop gait
(docs/analysis/hard_floor_gait.json: MuJoCo's impedance, 0.7 ms at a 0.25 ms step; the
gait's servo frequency and spring free length, which the entries do not hold).

    python scripts/docs/speed_envelope.py [--out docs/figures/speed_envelope.png]

Three 20 s runs, a few seconds.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from mjbound import config as cfg  # the config layer loads no mujoco
from mjbound.config.commands import parse
from mjbound.config.scenarios import PAPER_SCHEDULE
from mjbound.control.gait_library import BUILTIN

ROOT = Path(__file__).resolve().parents[2]  # scripts/docs/ -> the repository
BASE = ROOT / "docs" / "analysis" / "hard_floor_gait.json"  # the hard floor and its gait


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures" / "speed_envelope.png"))
    args = ap.parse_args(argv)
    # after the parse: --help returns before mujoco and matplotlib load
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mjbound.sim.run import run

    lib = json.loads(BUILTIN.read_text())
    base = cfg.load(BASE)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 4.2), gridspec_kw={"width_ratios": [3, 1]})
    rows = []
    for k, e in enumerate(lib["entries"]):
        c = cfg.replace(base, {**e["values"], "scenario.duration": 20.0})
        r = run(c)
        t = np.array([s["t_start"] for s in r.strides])
        v = np.array([s["mean_speed_mps"] for s in r.strides])
        torques = "/".join(f"{e['values'][f]:.0f}" for f in (
            "gait.back_hip_torque", "gait.back_knee_torque", "gait.front_hip_torque",
            "gait.front_knee_torque"))
        label = f"{e['name']}: τ1-4 = {torques} N m"
        ax.plot(t, v, ".-", lw=0.8, ms=3, color=f"C{k}", label=label)
        bx.boxplot([v[t >= 3]], positions=[k], widths=0.6)
        rows.append((e["name"], float(v[t >= 3].mean()), float(v[t >= 3].std())))
    for speed in parse(PAPER_SCHEDULE).speeds:
        text = f"paper's {speed:g} m/s"
        for a in (ax, bx):
            a.axhline(speed, color="C3", ls="--", lw=1)
        ax.text(0.2, speed + 0.03, text, color="C3", fontsize=8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("per-stride mean speed (m/s)")
    ax.set_title("Open-loop gaits of the library (Table 2 robot)")
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)
    bx.set_xticks(range(len(rows)), [r[0] for r in rows])
    bx.set_title("strides after 3 s")
    bx.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    for name, mean, sd in rows:
        print(f"{name:8s} mean {mean:.3f} m/s, sd {sd:.3f} m/s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
