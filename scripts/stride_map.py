"""Why no per-stride controller holds every stride within +-10 %: the stride map's
authority and predictability, and the chaos of the bound under every numerical setting.

    python scripts/stride_map.py [--runs 32] [--duration 30] [--dither 0.08]
        [--json docs/analysis/stride_map.json] [--out docs/figures/stride_map.png]

1. Identification (one batch): `--runs` open-loop runs of the default gait with
   `scenario.touchdown_dither` (seeds 0..runs-1); the lift-off-to-lift-off samples of
   even-numbered runs fit a linear model of each stride's mean speed from the state at
   its back lift-off and the angles chosen there, and serve as the reference set of a
   5-nearest-neighbour predictor; odd-numbered runs score both (`mjbound.stride_map`).
2. A per-stride controller built on the linear model (local to this script, not a
   package controller): at each back lift-off it sets both touchdown angles so that
   the model predicts the commanded mean speed, within +-`--limit` rad of the
   defaults; 20 s at 1.0, 1.4 and 1.8 m/s.
3. Chaos against numerics: the default open loop for 20 s at the default setting, with
   the controller at every physics step, at 0.25 and 0.125 ms steps, each with
   MuJoCo's and the continuous contact impedance: stride speed and period scatter,
   and the rate at which two starts 1e-9 m/s apart separate (largest Lyapunov
   exponent, 1/s).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mjbound import config as cfg  # noqa: E402
from mjbound import controller as ctl  # noqa: E402
from mjbound.batch import run_batch  # noqa: E402
from mjbound.metrics import TRACKING_TOLERANCE  # noqa: E402
from mjbound.model import Layout, build_model  # noqa: E402
from mjbound.run import run  # noqa: E402
from mjbound.stride_map import (fit, linear_model, liftoff_strides, pooled, predict,  # noqa: E402
                                share_within)

NUMERICS = (  # (label, overrides)
    ("default (0.5 ms step, 5 ms tick)", {}),
    ("controller every 0.5 ms step", {"solver.control_period": 0.0005}),
    ("0.25 ms, every step", {"solver.timestep": 0.00025, "solver.control_period": 0.00025}),
    ("0.125 ms, every step", {"solver.timestep": 0.000125,
                              "solver.control_period": 0.000125}),
    ("continuous contact, 0.5 ms every step", {"solver.contact_impedance": "continuous",
                                               "solver.control_period": 0.0005}),
    ("continuous contact, 0.25 ms every step", {
        "solver.contact_impedance": "continuous", "solver.timestep": 0.00025,
        "solver.control_period": 0.00025}),
    ("continuous contact, 0.125 ms every step", {
        "solver.contact_impedance": "continuous", "solver.timestep": 0.000125,
        "solver.control_period": 0.000125}),
)
SEPARATION = 1e-9  # m/s, difference of the two starts' initial speed


def identify(runs: int, duration: float, dither: float) -> tuple[dict, list, dict, int]:
    configs = [cfg.replace(cfg.RunConfig(), {"scenario.duration": duration,
                                             "scenario.touchdown_dither": dither,
                                             "scenario.dither_seed": s})
               for s in range(runs)]
    results = run_batch(configs)
    rootx = Layout.of(build_model(configs[0])).rootx
    samples = [liftoff_strides(r.log, rootx=rootx) for r in results]
    train, test = pooled(samples[0::2]), pooled(samples[1::2])
    fits = [fit(train, test, method="linear"), fit(train, test, method="neighbours")]
    status = [r.summary["status"] for r in results]
    return {"runs": runs, "duration_s": duration, "dither_rad": dither,
            "statuses": {s: status.count(s) for s in set(status)},
            "models": [{k: v for k, v in f.items() if k not in ("predicted", "observed")}
                       | {"best_share_within_10pct": share_within(f["residual_share"],
                                                                  TRACKING_TOLERANCE)}
                       for f in fits]}, fits, train, rootx


class _Predictive(ctl.OpenLoopController):
    """At each back lift-off: both angles set so that the linear model predicts the
    command (least-norm change, clipped)."""

    model: dict = {}

    def place_feet(self, time, qpos, qvel, lifted, state):
        if not lifted[0, 0]:
            return
        m = self.model
        keep = np.arange(qpos.shape[1]) != m["rootx"]
        free = predict(m, np.r_[qpos[0, keep], qvel[0]][None], self.touchdown_angle0[:1])[0]
        du = np.clip((m["speed"] - free) * m["b"] / (m["b"] @ m["b"]), -m["limit"], m["limit"])
        state.touchdown_angle[0] = self.touchdown_angle0[0] + du


def _predictive_run(args):
    model, speed, duration = args
    _Predictive.model = {**model, "speed": speed}
    ctl.CONTROLLERS["open-loop"] = lambda: _Predictive
    try:
        r = run(cfg.replace(cfg.RunConfig(), {"scenario.duration": duration}))
    finally:
        ctl.CONTROLLERS["open-loop"] = lambda: ctl.OpenLoopController
    s = liftoff_strides(r.log, rootx=model["rootx"])["speed"][2:]
    on = np.abs(s / speed - 1) <= TRACKING_TOLERANCE
    return {"command_mps": speed, "limit_rad": model["limit"], "status": r.summary["status"],
            "t_end_s": r.summary["t_end_s"], "strides": int(s.size),
            "mean_speed_mps": float(s.mean()) if s.size else None,
            "speed_cv": float(s.std() / s.mean()) if s.size else None,
            "on_command": float(on.mean()) if s.size else None}


def _numerics_run(args):
    label, over, duration = args
    ctl.CONTROLLERS["open-loop"] = lambda: ctl.OpenLoopController  # a pool worker may
    # have run the predictive controller before
    out = {"label": label, "overrides": over}
    logs = []
    for dv in (0.0, SEPARATION):
        c = cfg.replace(cfg.RunConfig(), {"scenario.duration": duration, **over,
                                          "scenario.initial_speed": 1.5 + dv})
        r = run(c)
        logs.append(r.log)
        if dv == 0.0:
            v = np.array([s["mean_speed_mps"] for s in r.strides][4:])
            p = np.array([s["duration_s"] for s in r.strides][4:])
            out.update(status=r.summary["status"], t_end_s=r.summary["t_end_s"],
                       strides=int(v.size), mean_speed_mps=float(v.mean()),
                       speed_cv=float(v.std() / v.mean()), period_cv=float(p.std() / p.mean()))
    n = min(len(logs[0]["time"]), len(logs[1]["time"]))
    scale = np.r_[np.full(logs[0]["qpos"].shape[1], 0.01), np.full(logs[0]["qvel"].shape[1], 0.1)]
    d = np.linalg.norm((np.c_[logs[0]["qpos"][:n], logs[0]["qvel"][:n]]
                        - np.c_[logs[1]["qpos"][:n], logs[1]["qvel"][:n]]) / scale, axis=1)
    t = logs[0]["time"][:n]
    # the exponential phase: from 1e-6 scaled units up to the first time it reaches 1
    # (beyond that the two runs are different strides of the same attractor)
    top = np.flatnonzero(d >= 1.0)
    end = top[0] if top.size else n
    grow = np.flatnonzero((d[:end] > 1e-6))
    if grow.size > 10:
        slope = np.polyfit(t[grow], np.log(d[grow]), 1)[0]
        out["lyapunov_per_s"] = float(slope)
        out["separated_by_s"] = float(t[end - 1])
    else:
        out["lyapunov_per_s"], out["separated_by_s"] = None, None
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=32)
    ap.add_argument("--duration", type=float, default=30.0)
    ap.add_argument("--dither", type=float, default=0.08)
    ap.add_argument("--limit", type=float, default=0.1, help="controller's angle change, rad")
    ap.add_argument("--json", default="docs/analysis/stride_map.json")
    ap.add_argument("--out", default="docs/figures/stride_map.png")
    args = ap.parse_args(argv)
    t0 = time.time()
    ident, fits, train, rootx = identify(args.runs, args.duration, args.dither)
    for m in ident["models"]:
        auth = (f", authority back {m['authority_back_mps_per_rad']:.2f} front "
                f"{m['authority_front_mps_per_rad']:.2f} m/s per rad"
                if m["method"] == "linear" else "")
        print(f"{m['method']}: held-out residual {m['residual_std_mps']:.3f} m/s "
              f"({100 * m['residual_share']:.1f} % of {m['speed_mean_mps']:.2f} m/s), "
              f"r2 {m['r2']:.2f}{auth}; best share within 10 %: "
              f"{100 * m['best_share_within_10pct']:.0f} % ({time.time() - t0:.0f} s)",
              flush=True)
    model = {**linear_model(train), "limit": args.limit, "rootx": rootx}
    with mp.Pool(2) as pool:
        control = pool.map(_predictive_run, [(model, v, 20.0) for v in (1.0, 1.4, 1.8)])
        for c in control:
            print(f"per-stride predictive control at {c['command_mps']} m/s: {c['status']} "
                  f"t={c['t_end_s']:.1f}, speed CV {c['speed_cv']:.3f}, on command "
                  f"{100 * c['on_command']:.0f} %", flush=True)
        numerics = pool.map(_numerics_run, [(lab, o, 20.0) for lab, o in NUMERICS])
    for r in numerics:
        lyap = "-" if r["lyapunov_per_s"] is None else f"{r['lyapunov_per_s']:.1f}/s"
        print(f"{r['label']:42s} {r['status']:4s} {r['mean_speed_mps']:.2f} m/s, speed CV "
              f"{r['speed_cv']:.3f}, period CV {r['period_cv']:.3f}, Lyapunov {lyap}",
              flush=True)
    summary = {"identification": ident, "predictive_control": control, "numerics": numerics,
               "command": "python scripts/stride_map.py " + " ".join(argv or [])}
    with open(args.json, "w") as fh:
        json.dump(summary, fh, indent=1)

    fig, ax = plt.subplots(1, 3, figsize=(15, 4.4))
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
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.json} and {args.out} ({time.time() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
