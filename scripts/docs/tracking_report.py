"""The tracking experiments in one go: per-stride speed against command for the
tracking controller and the paper's eq. 9, flat and on the 0.1 rad incline, on the
hard floor and its open-loop gait (docs/analysis/hard_floor_gait.json).

Prints one line per experiment (status, strides to settle per command step, singly
and on the 4-stride mean, the share of strides from each segment's 5th on within
+-10 % of the command, RMS error after settling, mean speed over each segment's last
half) and draws docs/figures/tracking.png.

    python scripts/docs/tracking_report.py [--out docs/figures/tracking.png] [--json FILE]
                                           [--library FILE]

About 10 s on 2 cores. The docs' tables (docs/tracking/README.md):

    python scripts/docs/tracking_report.py --json docs/tracking/report.json \
        > docs/tracking/report.txt
    python scripts/docs/tracking_report.py \
        --library docs/tracking/gait_library_true_bound_base.json \
        --out docs/figures/tracking_true_bound_base.png \
        --json docs/tracking/report_true_bound_base.json \
        > docs/tracking/report_true_bound_base.txt
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
from pathlib import Path

import numpy as np

from mjbound import config as cfg  # the config layer loads no mujoco
from mjbound.config.scenarios import PAPER_SCHEDULE

ROOT = Path(__file__).resolve().parents[2]  # scripts/docs/ -> the repository
#: the hard floor and its open-loop gait, where the tracking library and gains were
#: searched (on the foot pad, the default, the tracking controller falls)
BASE = ROOT / "docs/analysis/hard_floor_gait.json"
EXPERIMENTS = (  # (label, controller, command, duration s, incline rad)
    ("paper schedule, tracking", "tracking", PAPER_SCHEDULE, 12.0, 0.0),
    ("paper schedule, paper-pd (eq. 9)", "paper-pd", PAPER_SCHEDULE, 12.0, 0.0),
    ("1.0 m/s held", "tracking", "1.0", 10.0, 0.0),
    ("2.0 m/s held", "tracking", "2.0", 10.0, 0.0),
    ("step 1.6 -> 2.5 m/s", "tracking", "1.6@0,2.5@5", 10.0, 0.0),
    ("step 1.6 -> 2.0 m/s", "tracking", "1.6@0,2.0@5", 10.0, 0.0),
    ("incline 0.1, paper schedule, tracking", "tracking", PAPER_SCHEDULE, 10.0, 0.1),
    ("incline 0.1, 1.8 m/s, tracking", "tracking", "1.8", 10.0, 0.1),
    ("incline 0.1, 2.0 m/s, tracking", "tracking", "2.0", 10.0, 0.1),
    ("incline 0.1, open loop", "open-loop", "", 10.0, 0.1),
)


def one(exp):
    from mjbound.sim.run import run  # here, not at the top: --help loads no mujoco

    label, controller, command, duration, incline, *library = exp
    extra = {"tracking.library": library[0]} if library and library[0] else {}
    c = cfg.replace(cfg.load(BASE), {**extra, "scenario.controller": controller,
                                      "scenario.speed_command": command,
                                      "scenario.duration": duration,
                                      "scenario.incline": incline})
    r = run(c)
    s = r.summary
    segments = s["tracking_segments"]
    ends = [g["t_start"] for g in segments[1:]] + [duration]
    return {"label": label, "status": s["status"], "t_end_s": s["t_end_s"],
            "mean_speed_mps": s["mean_speed_mps"], "cycles": s["cycles"],
            "settle_strides": s["settle_strides"],
            "speed_rms_error_mps": s["speed_rms_error_mps"],
            "segments": segments,
            "late_mean": [float(np.mean([row["mean_speed_mps"] for row in r.strides
                                         if seg["t_start"] + 0.5 * (end - seg["t_start"])
                                         <= row["t_start"] < end] or [np.nan]))
                          for seg, end in zip(segments, ends)],
            # share of each segment's strides from its 5th on within +-10 % of the
            # command: how far from the per-stride target (all of them) a run is
            "on_command": [float("nan") if seg["on_command_share"] is None
                           else seg["on_command_share"] for seg in segments],
            "window_settle_strides": s["window_settle_strides"],
            "t": [row["t_start"] for row in r.strides],
            "v": [row["mean_speed_mps"] for row in r.strides],
            "cmd_t": r.log["time"][::10].tolist(),
            "cmd": np.nan_to_num(r.log["speed_command"][::10], nan=0.0).tolist()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures" / "tracking.png"))
    ap.add_argument("--json", help="also write the results here")
    ap.add_argument("--library", help="tracking.library of every tracking run "
                    "(default: builtin)")
    args = ap.parse_args(argv)
    # after the parse: --help returns before mujoco and matplotlib load
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mjbound.metrics.summary import SPEED_WINDOW_STRIDES

    with mp.get_context("spawn").Pool(2) as pool:
        results = pool.map(one, [(*e, args.library) for e in EXPERIMENTS])
    fig, axes = plt.subplots(4, 3, figsize=(15, 13), sharey=True)
    for ax, res in zip(axes.flat, results):
        ax.step(res["t"], res["v"], where="post", lw=1.5, label="per-stride mean speed")
        if any(res["cmd"]):
            ax.plot(res["cmd_t"], res["cmd"], "C3--", lw=1.2, label="command")
            cmd = np.array(res["cmd"])
            ax.fill_between(res["cmd_t"], 0.9 * cmd, 1.1 * cmd, color="C3", alpha=0.1,
                            label="±10 %")
        ax.set_title(f"{res['label']}: {res['status']}", fontsize=9)
        ax.grid(alpha=0.3)
        ax.set_xlabel("time (s)")
    for ax in axes.flat[len(results):]:
        ax.axis("off")
    for ax in axes[:, 0]:
        ax.set_ylabel("speed (m/s)")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    for res in results:
        segs = ", ".join(f"{g['speed_mps']:g} m/s: settle {g['settle_strides']} "
                         f"({SPEED_WINDOW_STRIDES}-stride mean: "
                         f"{g['window_settle_strides']}), on command {share:.0%}, "
                         f"late mean {m:.2f}"
                         for g, m, share in zip(res["segments"], res["late_mean"],
                                                res["on_command"]))
        rms = res["speed_rms_error_mps"]
        print(f"{res['label']:40s} {res['status']:4s} t={res['t_end_s']:5.2f} "
              f"mean {res['mean_speed_mps']:.2f} m/s; {segs or 'no command'}; "
              f"RMS after settling {'-' if rms is None else f'{rms:.3f}'}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump([{k: v for k, v in r.items() if k not in ("cmd_t", "cmd")}
                       for r in results], fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
