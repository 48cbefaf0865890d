"""The bound controller across speed commands, beside the paper's laws: speed reached,
stride period CV, largest |Floquet multiplier|, peak hip and knee torque, cost of
transport and the toes' touchdown speed against the commanded speed.

    python scripts/docs/bound_speed_curve.py [--speeds 0.5 1.0 1.5 2.0 2.5]
        [--duration 20] [--no-stability] [--seeds 0 1 2] [--samples N] [--refit]
        [--out docs/bound/speed_curve.json] [--replot]

The bound runs each command from `mjbound run --speed V`'s start; eq. 9 (`paper-pd`)
runs the same constant commands from the paper's start; the open loop is one point at
the speed it reaches. Speeds and CVs count the strides from the 8th. The multipliers
are `mjbound analyze periodic --speed V`'s (Newton where the stride map is smooth,
otherwise the regression's estimate), its fit rerun with each of `--seeds`: the error
bar reaches the highest of their 95 % bounds, and `stable_every_seed` holds only if
each is below 1. About an hour on 2 cores with three seeds' fits, 2 minutes without. A
speed whose bound run gives --out's row to the last bit (`GAIT_KEYS`: the same gait,
the same config) keeps --out's fits unless `--refit`.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from mjbound import config as cfg  # the config layer loads no mujoco
from mjbound.config.scenarios import SCENARIOS

ROOT = Path(__file__).resolve().parents[2]  # scripts/docs/ -> the repository

FIRST_STRIDE = 7  # the 8th stride: the rows' transient is over
JOINTS = ("back_hip", "front_hip", "back_knee", "front_knee")


def _row(result) -> dict:
    s, strides = result.summary, result.strides[FIRST_STRIDE:]
    speeds = np.array([r["mean_speed_mps"] for r in strides])
    periods = np.array([r["duration_s"] for r in strides])
    peak = s.get("joint_torque_peak_nm") or {}
    rms = s.get("joint_torque_rms_nm") or {}

    def cv(x):
        return float(np.std(x) / np.mean(x)) if x.size > 1 else None

    return {
        "status": s["status"], "t_end_s": s["t_end_s"],
        "speed_mps": float(speeds.mean()) if speeds.size else None,
        "strides": int(speeds.size),
        "stride_period_cv": cv(periods), "stride_speed_cv": cv(speeds),
        "swing_strikes": s["swing_strikes"],
        "cost_of_transport": s.get("cost_of_transport"),
        "peak_hip_nm": max((peak.get(j, 0.0) for j in JOINTS[:2]), default=None),
        "peak_knee_nm": max((peak.get(j, 0.0) for j in JOINTS[2:]), default=None),
        "torque_peak_nm": peak, "torque_rms_nm": rms,
        "toe_touchdown_speed_mps": s.get("toe_touchdown_speed_mps"),
        "toe_touchdown_normal_speed_mps": s.get("toe_touchdown_normal_speed_mps"),
    }


def _bound(speed: float, duration: float) -> cfg.RunConfig:
    return cfg.replace(cfg.RunConfig(), {**SCENARIOS["bound"], "scenario.speed_command":
                                         f"{speed:g}", "scenario.initial_speed": speed,
                                         "scenario.duration": duration})


#: a row's figures that say its gait is the same run's, to the last bit
GAIT_KEYS = ("status", "t_end_s", "speed_mps", "strides", "stride_period_cv",
             "stride_speed_cv", "swing_strikes", "cost_of_transport", "torque_peak_nm",
             "torque_rms_nm")


def _same_gait(row: dict, old: dict | None) -> bool:
    """The run's row is the old one's in every `GAIT_KEYS` figure, to the last bit."""
    if old is None or any(k not in old for k in GAIT_KEYS):
        return False
    return all(json.dumps(row[k], sort_keys=True) == json.dumps(old[k], sort_keys=True)
               for k in GAIT_KEYS)


def measure(speeds, duration: float, stability: bool, seeds=(0, 1, 2),
            samples: int | None = None, previous: dict | None = None) -> dict:
    """previous: an earlier record of the same duration, seeds and samples, whose
    fits a speed with an unchanged row keeps."""
    from mjbound.analysis.periodic import SAMPLES, find_periodic_seeds
    from mjbound.sim.batch import run_batch

    def eq9(v):
        return cfg.replace(cfg.RunConfig(), {"scenario.controller": "paper-pd",
                                             "scenario.speed_command": f"{v:g}",
                                             "scenario.duration": duration})
    open_loop = cfg.replace(cfg.RunConfig(), {"scenario.duration": duration})
    configs = [_bound(v, duration) for v in speeds] + [eq9(v) for v in speeds] + [open_loop]
    print(f"{len(configs)} runs of {duration:g} s", file=sys.stderr, flush=True)
    results = run_batch(configs, nthread=2, energetics=True)
    n = len(speeds)
    out = {"duration_s": duration, "speeds": list(speeds),
           "bound": [_row(r) for r in results[:n]],
           "paper_pd": [_row(r) for r in results[n:2 * n]],
           "open_loop": _row(results[-1])}
    kept = {} if previous is None else dict(zip(previous["speeds"], previous["bound"]))
    for v, row in zip(speeds, out["bound"]):
        if not stability:
            break
        if _same_gait(row, kept.get(v)) and "stability" in kept[v]:
            print(f"stability at {v:g} m/s: the gait is --out's, its fits kept",
                  file=sys.stderr, flush=True)
            row["stability"] = kept[v]["stability"]
            continue
        config = _bound(v, duration)
        # one start, Newton step and smoothness check for every seed's fit: each
        # seed draws its own strides
        print(f"stability at {v:g} m/s, seeds {', '.join(map(str, seeds))}",
              file=sys.stderr, flush=True)
        reps = find_periodic_seeds(config, seeds, iterations=1, nthread=2,
                                   samples=SAMPLES if samples is None else samples)
        row["stability"] = {k: reps[0][k] for k in ("method", "max_abs_multiplier",
                                                    "max_abs_multiplier_upper95", "stable",
                                                    "converged", "residual")}
        # the claim stands only if every seed's fit makes it
        row["stability"]["by_seed"] = [
            {"seed": seed, **{k: r[k] for k in ("max_abs_multiplier",
                                                "max_abs_multiplier_upper95", "stable")}}
            for seed, r in zip(seeds, reps)]
        row["stability"]["stable_every_seed"] = all(r["stable"] for r in reps)
        row["stability"]["samples"] = (reps[0]["regression"] or {}).get("samples")
    return out


def _highest_bound(stability: dict) -> float:
    """The highest 95 % bound of the fits (every seed's; a Newton estimate has none)."""
    bounds = [b["max_abs_multiplier_upper95"] for b in stability.get("by_seed", [stability])]
    return np.nan if None in bounds else max(bounds)


def plot(data: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mjbound.config.stamp import save_figure

    v = np.array(data["speeds"])
    fig, axes = plt.subplots(1, 6, figsize=(20, 3.6))

    def series(name, key):
        return np.array([np.nan if r[key] is None else r[key] for r in data[name]], float)

    ol = data["open_loop"]
    panels = (("speed reached (m/s)", "speed_mps"), ("stride period CV", "stride_period_cv"),
              (None, None), ("peak torque (N m)", None), ("cost of transport", "cost_of_transport"))
    for ax, (label, key) in zip(axes, panels):
        ax.set_xlabel("commanded speed (m/s)")
        ax.grid(alpha=0.3)
        if key is not None:
            ax.plot(v, series("bound", key), "o-", label="bound (ours)")
            ax.plot(v, series("paper_pd", key), "s--", label="eq. 9 (paper)")
            if ol[key] is not None:
                ax.plot([ol["speed_mps"]], [ol[key]], "k^", label="open loop (paper)")
            ax.set_ylabel(label)
    axes[0].plot(v, v, ":", color="gray", lw=1, label="command")
    axes[0].legend(fontsize=7)
    axes[1].axhline(0.02, color="C3", lw=1, ls=":", label="period-one row: 0.02")
    axes[1].legend(fontsize=7)
    ax = axes[2]
    stab = [r.get("stability") for r in data["bound"]]
    if any(stab):
        lam = np.array([np.nan if s is None or s["max_abs_multiplier"] is None
                        else s["max_abs_multiplier"] for s in stab])
        hi = np.array([np.nan if s is None else _highest_bound(s) for s in stab])
        ax.errorbar(v, lam, yerr=[np.zeros_like(lam), np.nan_to_num(hi - lam)], fmt="o",
                    capsize=3, label="bound: largest |multiplier|\n(bar: highest 95 % "
                    "bound of the seeds' fits)")
        ax.axhline(1.0, color="C3", lw=1, ls=":", label="stable below 1")
        ax.set_ylim(0.0, max(1.1, 1.05 * float(np.nanmax(np.r_[hi, lam, 1.0]))))
        ax.legend(fontsize=7)
    ax.set_ylabel("largest |Floquet multiplier|")
    ax = axes[3]
    for name, mark in (("bound", "o-"), ("paper_pd", "s--")):
        ax.plot(v, series(name, "peak_hip_nm"), mark, label=f"{name}: hips")
        ax.plot(v, series(name, "peak_knee_nm"), mark, alpha=0.5, label=f"{name}: knees")
    ax.axhline(150, color="k", lw=1, ls=":", label="motor range 150 N m")
    ax.legend(fontsize=6)
    ax = axes[5]
    ax.set_xlabel("commanded speed (m/s)")
    ax.grid(alpha=0.3)

    def toe(row, leg):
        d = row.get("toe_touchdown_speed_mps") or {}
        return np.nan if d.get(leg) is None else d[leg]

    for name, mark, label in (("bound", "o-", "bound"), ("paper_pd", "s--", "eq. 9")):
        for leg, alpha in (("back", 1.0), ("front", 0.5)):
            ax.plot(v, [toe(r, leg) for r in data[name]], mark, alpha=alpha,
                    label=f"{label}: {leg} toe")
    for leg, alpha in (("back", 1.0), ("front", 0.5)):
        ax.plot([ol["speed_mps"]], [toe(ol, leg)], "k^", alpha=alpha,
                label=f"open loop: {leg} toe")
    ax.set_ylabel("toe touchdown speed, median (m/s)")
    ax.legend(fontsize=6)
    fig.suptitle(f"The bound controller against the command, {data['duration_s']:g} s "
                 "runs (speeds and CVs from the 8th stride)")
    fig.tight_layout()
    save_figure(fig, path, dpi=100)
    plt.close(fig)


def _previous(args) -> dict | None:
    """--out's record when it was made with the same duration, seeds and samples."""
    try:
        with open(args.out) as fh:
            old = json.load(fh)
    except (OSError, ValueError):
        return None
    stab = [r.get("stability") for r in old.get("bound", [])]
    same = (old.get("duration_s") == args.duration and all(
        s is None or ([b["seed"] for b in s.get("by_seed", [])] == list(args.seeds)
                      and (args.samples is None or s.get("samples") == args.samples))
        for s in stab))
    return old if same else None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", type=float, nargs="+", default=[0.5, 1.0, 1.5, 2.0, 2.5])
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--no-stability", action="store_true")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2],
                    help="the regression's seeds: `stable_every_seed` needs every fit's "
                         "95 %% bound below 1")
    ap.add_argument("--samples", type=int,
                    help="the regression's perturbed strides (default analyze periodic's)")
    ap.add_argument("--out", default=str(ROOT / "docs/bound/speed_curve.json"),
                    help="the JSON; its figure is written beside it (.png)")
    ap.add_argument("--replot", action="store_true", help="redraw the figure from --out")
    ap.add_argument("--refit", action="store_true",
                    help="refit every speed's stability, even where --out has the same gait")
    args = ap.parse_args(argv)
    if args.samples is not None and args.samples < 200:
        print(f"--samples {args.samples} must be at least 200", file=sys.stderr)
        return 2
    from mjbound.cli.report_files import write_or_replot

    return write_or_replot(
        "scripts/docs/bound_speed_curve.py", sys.argv[1:] if argv is None else argv,
        args.out, args.replot,
        lambda: measure(args.speeds, args.duration, not args.no_stability, args.seeds,
                        args.samples, None if args.refit else _previous(args)),
        lambda data, figure: plot(data, Path(figure)))


if __name__ == "__main__":
    sys.exit(main())
