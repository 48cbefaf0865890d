"""Can Table 2's robot bound at the paper's 16 cycles in 10 s? A spring-mass estimate.

In a bound each leg pair carries the body alone during its stance, and over a cycle of
period T each pair must return the vertical impulse m g T / 2. A stance on a linear
spring of stiffness k under the effective mass m_eff the hip sees while the trunk
pitches lasts about T_s = pi sqrt(m_eff / k), with a half-sine force whose peak is
F = (pi / 2) (m g T / 2) / T_s, compressing the leg by F / k. The figure sets that
compression against the stride frequency, with the frequency and the largest
compression our simulated gait reaches, read from a run's log.

    python scripts/docs/paper_consistency.py [--log out/flat/log.npz]
                                             [--out docs/figures/paper_consistency.png]

Our gait is the open loop on the hard floor (docs/analysis/hard_floor_gait.json: its
gait on MuJoCo's impedance, 0.7 ms at a 0.25 ms step); without --log the script runs it
for 10 s first (a few seconds).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]  # scripts/docs/ -> the repository
BASE = ROOT / "docs" / "analysis" / "hard_floor_gait.json"  # the hard floor and its gait


def effective_mass(model) -> tuple[float, float]:
    """(total mass, effective mass at a hip of the pitching robot), kg, of a
    mujoco.MjModel."""
    import mujoco  # here, not at the top: --help returns before mujoco loads

    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    trunk = model.body("trunk").id
    mass = float(model.body_subtreemass[trunk])
    com = data.subtree_com[trunk]
    inertia = 0.0
    for b in range(trunk, model.nbody):
        r = data.xipos[b] - com
        inertia += model.body_inertia[b, 1] + model.body_mass[b] * (r[0] ** 2 + r[2] ** 2)
    half = abs(data.body("front_thigh").xpos[0] - com[0])
    rho2 = inertia / mass
    return mass, mass * rho2 / (rho2 + half ** 2)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--log", help="a run's log.npz (default: run the hard floor's gait, 10 s)")
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures" / "paper_consistency.png"))
    args = ap.parse_args(argv)
    # after the parse: --help returns before mujoco and matplotlib load
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mjbound.config import load
    from mjbound.metrics.contact import stance_touchdowns
    from mjbound.robot.model import GRAVITY, build_model
    from mjbound.sim.output import read_log
    from mjbound.sim.run import run

    config = load(BASE)
    model = build_model(config)
    mass, m_eff = effective_mass(model)
    k = config.robot.spring_k
    if args.log:
        log = read_log(args.log)
    else:
        log = run(config).log
    # stance touchdowns, not contact onsets: a bounce or a swing strike is no stride
    back_td = stance_touchdowns(log, 0)
    ours_f = (len(back_td) - 1) / (back_td[-1] - back_td[0])
    l0 = config.robot.spring_free_length
    ours_dx = l0 - min(log["back_spring_length"].min(), log["front_spring_length"].min())

    freq = np.linspace(1.0, 5.0, 200)
    t_s = np.pi * np.sqrt(m_eff / k)
    peak = (np.pi / 2) * (mass * GRAVITY / (2 * freq)) / t_s
    travel = -model.jnt_range[model.joint("back_spring").id, 0] + (l0 - config.robot.shank_length)
    print(f"mass {mass:.2f} kg, effective mass at a hip {m_eff:.2f} kg, k {k:g} N/m")
    print(f"stance time {t_s * 1e3:.0f} ms; at 1.6 Hz the peak leg force is "
          f"{np.interp(1.6, freq, peak):.0f} N, compression "
          f"{np.interp(1.6, freq, peak) / k:.3f} m (spring travel {travel:.3f} m)")
    print(f"our gait: {ours_f:.2f} Hz, largest compression {ours_dx:.3f} m")

    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    ax.plot(freq, peak / k, label=f"needed compression, k = {k:g} N/m")
    ax.plot(freq, peak / (2 * k), "--", label=f"the same with k = {2 * k:g} N/m")
    ax.axhline(travel, color="k", lw=1, label=f"spring travel of the model ({travel:.2f} m)")
    ax.axvline(1.6, color="C3", lw=1)
    ax.text(1.62, 0.9 * ax.get_ylim()[1], "paper: 16 cycles\nin 10 s (1.6 Hz)", color="C3",
            va="top", fontsize=8)
    ax.plot([ours_f], [ours_dx], "o", color="C2", label="our simulated gait")
    ax.set_xlabel("stride frequency (Hz)")
    ax.set_ylabel("peak leg compression (m)")
    ax.set_title("Stance impulse on Table 2's springs", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
