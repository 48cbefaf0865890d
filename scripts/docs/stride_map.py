"""Why no per-stride controller holds every stride within +-10 %: the stride map's
authority and predictability, and the chaos of the bound under every numerical setting.
Every run starts from the hard floor and its open-loop gait
(docs/analysis/hard_floor_gait.json: MuJoCo's impedance, 0.7 ms at a 0.25 ms step), "the
default" below.

    python scripts/docs/stride_map.py [--runs 32] [--duration 30] [--dither 0.08]
        [--json docs/analysis/stride_map.json] [--out docs/figures/stride_map.png]

1. Identification (one batch): `--runs` open-loop runs of the default gait with
   `scenario.touchdown_dither` (seeds 0..runs-1); the lift-off-to-lift-off samples of
   even-numbered runs fit a linear model of each stride's mean speed from the state at
   its back lift-off and the angles chosen there, and serve as the reference set of a
   5-nearest-neighbour predictor; odd-numbered runs score both
   (`mjbound.analysis.stride_map`).
2. A per-stride controller built on the linear model (local to this script, not a
   package controller; passed to `run` as `controller=`): at each back lift-off it
   sets both touchdown angles so that the model predicts the commanded mean speed,
   within +-`--limit` rad of the defaults; 20 s at 1.0, 1.4 and 1.8 m/s.
3. Chaos against numerics: the default open loop for 20 s at the default setting, with
   the controller at every physics step, at 0.125 and 0.0625 ms steps, with MuJoCo's
   and the continuous contact impedance, and on the soft pad (15 ms at a 0.5 ms step,
   docs/analysis/pad_floor.json's floor): stride speed and period scatter,
   and the rate at which pairs of starts 1e-9 apart (initial speed, pitch rate,
   height) separate (largest Lyapunov exponent, 1/s).
4. Which rule ends each push (`mjbound.metrics.push_ends`) against the stride
   period's scatter, over 38 gaits around the default and the regular slow gait: a
   gait is regular only where one rule ends every stance.

Takes about 8 minutes on 2 cores.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import sys
import time
from pathlib import Path

import numpy as np

from mjbound import config as cfg  # the config layer loads no mujoco

ROOT = Path(__file__).resolve().parents[2]  # scripts/docs/ -> the repository
NUMERICS = (  # (label, overrides)
    ("default (0.25 ms step, 5 ms tick)", {}),
    ("controller every 0.25 ms step", {"solver.control_period": 0.00025}),
    ("0.125 ms, every step", {"solver.timestep": 0.000125,
                              "solver.control_period": 0.000125}),
    ("0.0625 ms, every step", {"solver.timestep": 0.0000625,
                               "solver.control_period": 0.0000625}),
    ("continuous contact, 0.25 ms every step", {"solver.contact_impedance": "continuous",
                                                "solver.control_period": 0.00025}),
    ("continuous contact, 0.125 ms every step", {
        "solver.contact_impedance": "continuous", "solver.timestep": 0.000125,
        "solver.control_period": 0.000125}),
    ("the old soft pad (15 ms floor, 0.5 ms step, 5 ms tick)", {
        "solver.floor_timeconst": 0.015, "solver.timestep": 0.0005,
        "scenario.initial_height": 0.05}),
)
SEPARATION = 1e-9  # m/s, rad/s or m: how far apart the two starts of a pair are
REGULAR_SLOW = ROOT / "docs" / "analysis" / "regular_slow_gait.json"
HARD_FLOOR_GAIT = ROOT / "docs" / "analysis" / "hard_floor_gait.json"


def _base() -> cfg.RunConfig:
    """The set-up every run starts from: the hard floor and its open-loop gait."""
    return cfg.load(HARD_FLOOR_GAIT)


def predictive_controller(model: dict) -> type:
    """An open-loop controller that at each back lift-off sets both touchdown angles
    so that the linear stride model `model` (with its "speed" command, "limit" and
    "rootx") predicts the command (least-norm change, clipped)."""
    # here, not at the top: --help returns before mujoco loads
    from mjbound.analysis.stride_map import predict
    from mjbound.control.open_loop import OpenLoopController

    class Predictive(OpenLoopController):
        """The open loop with touchdown angles from the linear stride model (per-stride
        speed control, scripts/docs/stride_map.py)."""

        name = "predictive-stride"

        def place_feet(self, time, qpos, qvel, lifted, state):
            if not lifted[0, 0]:
                return
            m = model
            keep = np.arange(qpos.shape[1]) != m["rootx"]
            free = predict(m, np.r_[qpos[0, keep], qvel[0]][None],
                           self.touchdown_angle0[:1])[0]
            du = np.clip((m["speed"] - free) * m["b"] / (m["b"] @ m["b"]),
                         -m["limit"], m["limit"])
            state.touchdown_angle[0] = self.touchdown_angle0[0] + du

    return Predictive


def _predictive_run(args):
    from mjbound.analysis.stride_map import liftoff_strides
    from mjbound.metrics.summary import TRACKING_TOLERANCE
    from mjbound.sim.run import run

    model, speed, duration = args
    controller = predictive_controller({**model, "speed": speed})
    r = run(cfg.replace(_base(), {"scenario.duration": duration}),
            controller=controller)
    s = liftoff_strides(r.log, rootx=model["rootx"])["speed"][2:]
    on = np.abs(s / speed - 1) <= TRACKING_TOLERANCE
    return {"command_mps": speed, "limit_rad": model["limit"], "status": r.summary["status"],
            "t_end_s": r.summary["t_end_s"], "strides": int(s.size),
            "mean_speed_mps": float(s.mean()) if s.size else None,
            "speed_cv": float(s.std() / s.mean()) if s.size else None,
            "on_command": float(on.mean()) if s.size else None}


PERTURBED = ("scenario.initial_speed", "scenario.initial_pitch_rate", "scenario.initial_height")


def _stride_stats(r) -> dict:
    """Scatter of the strides after the first quarter of the run (the gait's attractor,
    not its start): the summary's regularity figures, and those strides' mean speed."""
    s = r.summary
    late = [row["mean_speed_mps"] for row in r.strides if row["t_start"] >= s["t_end_s"] / 4]
    return {"status": s["status"], "t_end_s": s["t_end_s"], "strides": len(late),
            "mean_speed_mps": float(np.mean(late)) if s["stride_speed_cv"] is not None
            else None,
            "speed_cv": s["stride_speed_cv"], "period_cv": s["stride_period_cv"]}


def _lyapunov(a: dict, b: dict) -> float | None:
    """Growth rate (1/s) of the scaled distance between two runs' states, fitted over
    its exponential phase: from 1e-6 scaled units until it first reaches 0.1 (beyond,
    the two runs are different strides of the same attractor)."""
    from mjbound.analysis.periodic import POSITION_SCALE, VELOCITY_SCALE

    n = min(len(a["time"]), len(b["time"]))
    scale = np.r_[np.full(a["qpos"].shape[1], POSITION_SCALE),
                  np.full(a["qvel"].shape[1], VELOCITY_SCALE)]
    d = np.linalg.norm((np.c_[a["qpos"][:n], a["qvel"][:n]]
                        - np.c_[b["qpos"][:n], b["qvel"][:n]]) / scale, axis=1)
    t = a["time"][:n]
    top = np.flatnonzero(d >= 0.1)
    end = top[0] if top.size else n
    grow = np.flatnonzero(d[:end] > 1e-6)
    if grow.size < 10 or t[grow[-1]] - t[grow[0]] < 0.5:
        return None
    return float(np.polyfit(t[grow], np.log(d[grow]), 1)[0])


def _numerics_run(args):
    from mjbound.sim.run import run

    label, over, duration = args
    base = cfg.replace(_base(), {"scenario.duration": duration, **over})
    r = run(base)
    out = {"label": label, "overrides": over, **_stride_stats(r)}
    rates = []
    for name in PERTURBED:
        sec, fld = name.split(".")
        nudged = cfg.replace(base, {name: getattr(getattr(base, sec), fld) + SEPARATION})
        rates.append(_lyapunov(r.log, run(nudged).log))
    found = [x for x in rates if x is not None]
    out["lyapunov_per_s"] = rates
    out["lyapunov_median_per_s"] = float(np.median(found)) if found else None
    return out


def _rule_survey_configs() -> list[tuple[str, dict]]:
    """Gaits around the default and the regular slow gait (touchdown angles +-0.1 rad,
    and the slow gait with the paper's torques scaled by 1.25 and 1.5)."""
    g = _base().gait
    out = []
    for db in (-0.05, 0.0, 0.05):
        for df in (-0.05, 0.0, 0.05):
            out.append(("default", {"gait.back_touchdown_angle": g.back_touchdown_angle + db,
                                    "gait.front_touchdown_angle": g.front_touchdown_angle + df}))
    slow = json.loads(REGULAR_SLOW.read_text())
    flat = {f"{sec}.{k}": v for sec, d in slow.items() for k, v in d.items()}
    for db in (-0.1, -0.05, 0.0, 0.05, 0.1):
        for df in (-0.1, -0.05, 0.0, 0.05, 0.1):
            out.append(("regular slow", {
                **flat, "gait.back_touchdown_angle": flat["gait.back_touchdown_angle"] + db,
                "gait.front_touchdown_angle": flat["gait.front_touchdown_angle"] + df}))
    for k in (1.25, 1.5):
        for db in (-0.1, 0.0):
            out.append((f"regular slow, torques x{k}", {
                **flat, "gait.back_touchdown_angle": flat["gait.back_touchdown_angle"] + db,
                "gait.front_touchdown_angle": flat["gait.front_touchdown_angle"] - 0.05,
                "gait.back_hip_torque": 15.0 * k, "gait.front_hip_torque": 25.0 * k,
                "gait.back_knee_torque": 30.0 * k, "gait.front_knee_torque": 50.0 * k}))
    return out


def _rule_run(args):
    from mjbound.metrics.push_ends import push_ends
    from mjbound.sim.run import run

    family, over, duration = args
    c = cfg.replace(_base(), {"scenario.duration": duration, **over})
    r = run(c)
    ends = push_ends(r.log, after=r.summary["t_end_s"] / 4)
    return {"family": family, "overrides": over, **_stride_stats(r), "push_ends": ends,
            "rule_consistency": r.summary["push_end_consistency"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=32)
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--dither", type=float, default=0.08)
    ap.add_argument("--limit", type=float, default=0.1, help="controller's angle change, rad")
    ap.add_argument("--json", default=str(ROOT / "docs" / "analysis" / "stride_map.json"))
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures" / "stride_map.png"))
    args = ap.parse_args(argv)
    # after the parse: --help returns before mujoco and matplotlib load
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mjbound.analysis.stride_map import describe, identify, linear_model
    from mjbound.metrics.summary import TRACKING_TOLERANCE
    from mjbound.robot.model import Layout, build_model

    t0 = time.time()
    base = cfg.replace(_base(), {"scenario.duration": args.duration})
    ident, fits, train = identify(base, runs=args.runs, dither=args.dither)
    rootx = Layout.of(build_model(base)).rootx
    for m in ident["models"]:
        print(f"{describe(m)} ({time.time() - t0:.0f} s)", flush=True)
    model = {**linear_model(train), "limit": args.limit, "rootx": rootx}
    with mp.Pool(2) as pool:
        control = pool.map(_predictive_run, [(model, v, 20.0) for v in (1.0, 1.4, 1.8)])
        for c in control:
            print(f"per-stride predictive control at {c['command_mps']} m/s: {c['status']} "
                  f"t={c['t_end_s']:.1f}, speed CV {c['speed_cv']:.3f}, on command "
                  f"{100 * c['on_command']:.0f} %", flush=True)
        numerics = pool.map(_numerics_run, [(lab, o, 20.0) for lab, o in NUMERICS])
        for r in numerics:
            lyap = ", ".join("-" if x is None else f"{x:.1f}" for x in r["lyapunov_per_s"])
            print(f"{r['label']:42s} {r['status']:4s} {r['mean_speed_mps']:.2f} m/s, speed "
                  f"CV {r['speed_cv']:.3f}, period CV {r['period_cv']:.3f}, Lyapunov "
                  f"{lyap} /s", flush=True)
        rules = pool.map(_rule_run, [(f, o, 20.0) for f, o in _rule_survey_configs()])
    for fam in dict.fromkeys(r["family"] for r in rules):
        mine = [r for r in rules if r["family"] == fam and r["status"] == "ok"
                and r["period_cv"] is not None]
        regular = [r for r in mine if r["period_cv"] < 0.1]
        top = max((r["mean_speed_mps"] for r in regular), default=float("nan"))
        print(f"{fam}: {len(mine)} ran 20 s, {len(regular)} with period CV < 0.1 (fastest "
              f"{top:.2f} m/s), their rule consistency "
              f"{min((r['rule_consistency'] for r in regular), default=float('nan')):.2f}"
              f"-1; the others' at most "
              f"{max((r['rule_consistency'] for r in mine if r['period_cv'] >= 0.1), default=float('nan')):.2f}",
              flush=True)
    summary = {"identification": ident, "predictive_control": control, "numerics": numerics,
               "push_end_rules": rules,
               "command": "python scripts/docs/stride_map.py "
               + " ".join(sys.argv[1:] if argv is None else argv)}
    with open(args.json, "w") as fh:
        json.dump(summary, fh, indent=1)

    fig, axes = plt.subplots(2, 2, figsize=(13, 9))
    ax = axes.ravel()
    lin = fits[0]
    ax[0].plot(lin["observed"], lin["predicted"], ".", ms=3, alpha=0.5)
    lo, hi = lin["observed"].min(), lin["observed"].max()
    ax[0].plot([lo, hi], [lo, hi], "k-", lw=1)
    ax[0].fill_between([lo, hi], [lo * 0.9, hi * 0.9], [lo * 1.1, hi * 1.1], color="0.85",
                       zorder=0, label="±10 %")
    ax[0].set(xlabel="stride mean speed, observed (m/s)", ylabel="linear model (m/s)",
              title=f"held-out strides: residual {100 * lin['residual_share']:.1f} %, "
                    f"r² {lin['r2']:.2f}")
    ax[0].legend(loc="upper left")
    for f, style in zip(fits, ("-", "--")):
        rel = (f["observed"] - f["predicted"]) / f["observed"].mean()
        what = ("linear" if f["method"] == "linear"
                else f"{f['neighbours']} nearest neighbours")
        ax[1].hist(rel, bins=40, histtype="step", density=True, ls=style,
                   label=f"{what}: {100 * f['residual_share']:.1f} %")
    for s in (-TRACKING_TOLERANCE, TRACKING_TOLERANCE):
        ax[1].axvline(s, color="k", lw=0.8)
    ax[1].set(xlabel="residual / mean speed", ylabel="density",
              title="what no per-stride decision explains")
    ax[1].legend()
    labels = [r["label"].replace(", every step", "\nevery step").replace("contact, ",
                                                                        "contact\n")
              for r in numerics]
    y = np.arange(len(numerics))
    ax[2].barh(y - 0.2, [r["speed_cv"] for r in numerics], 0.4, label="stride speed CV")
    ax[2].barh(y + 0.2, [r["period_cv"] for r in numerics], 0.4, label="stride period CV")
    ax[2].set_yticks(y, labels, fontsize=7)
    ax[2].invert_yaxis()
    ax[2].set(xlabel="coefficient of variation, default open loop, 20 s",
              title="the scatter does not shrink with the step")
    ax[2].legend(fontsize=8)
    families = list(dict.fromkeys(r["family"] for r in rules))
    for fam, marker in zip(families, "osD^"):
        mine = [r for r in rules if r["family"] == fam and r["period_cv"] is not None
                and r["status"] == "ok"]
        sc = ax[3].scatter([r["rule_consistency"] for r in mine], [r["period_cv"] for r in mine],
                           c=[r["mean_speed_mps"] for r in mine], cmap="viridis", vmin=0.2,
                           vmax=1.6, marker=marker, label=fam, edgecolors="k", linewidths=0.4)
    fig.colorbar(sc, ax=ax[3], label="mean speed (m/s)")
    ax[3].set(xlabel="share of stances ended by the leg's most frequent rule (worse leg)",
              ylabel="stride period CV", yscale="log",
              title="regular (period CV < 0.1) only where one rule ends ~every push")
    ax[3].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.json} and {args.out} ({time.time() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
