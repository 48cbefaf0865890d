"""How near the bound's toes come to the friction cone, against the speed command: each
command from `mjbound run --speed V`'s start, 8 starts 1e-9 m/s apart, every physics
step replayed (`analysis.friction`); and the report's random start that falls. Writes
docs/bound/friction.json and friction.png.

    python scripts/docs/bound_friction.py [--speeds 0.5 1.0 1.5 2.0 2.5 2.75 3.0]
        [--copies 8] [--duration 20] [--from 5]      # about 6 minutes on 2 cores

With μ = 0.35 (Table 2) a leg whose force runs along it grips only while it leans less
than atan(0.35) = 0.337 rad from the ground normal. Per run and leg: the share of the
loaded physics steps (at least 50 N) whose force sits at the cone's edge (|F_t| ≥ 0.95
μ F_n), the median distance a loaded toe slides in one stance, and the leg angle at
touchdown, over the stances from --from seconds. Above 2.5 m/s the bound holds its
2.5 m/s set (`bound_schedule.beyond`).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from concurrent.futures import ProcessPoolExecutor

#: the report's random start that falls (scripts/docs/bound_report.py, group "starts",
#: its 9th draw): forward speed and pitch rate at t = 0, at 1.5 m/s
FALLING_START = (1.8631789223498867, 0.624383660747275)


def measure(job: tuple) -> dict:
    from mjbound.analysis.friction import friction_summary, replay_toe_friction, stance_slides
    from mjbound.config import RunConfig, replace
    from mjbound.config.scenarios import SCENARIOS
    from mjbound.sim.run import run

    command, speed, rate, duration, t_from = job
    config = replace(RunConfig(), {**SCENARIOS["bound"], "scenario.speed_command": repr(command),
                                   "scenario.initial_speed": speed,
                                   "scenario.initial_pitch_rate": rate,
                                   "scenario.duration": duration})
    result = run(config)
    steps = replay_toe_friction(result.config, result.log)
    dt = result.config.solver.timestep
    row = {"command": command, "initial_speed": speed, "initial_pitch_rate": rate,
           "status": result.summary["status"], "t_end_s": result.summary["t_end_s"],
           "mean_speed_mps": result.summary["mean_speed_mps"],
           **friction_summary(steps, result.log, result.config.robot.friction, dt, t_from)}
    if t_from == 0.0:  # the falling start: its every stance
        row["stances"] = dict(zip(("back", "front"), stance_slides(steps, result.log, dt)))
    return row


def plot(report: dict, path: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cone = report["cone_rad"]
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.3))
    panels = (("touchdown_angle_rad", "leg angle at touchdown (rad, median)"),
              ("share_at_edge", "loaded steps at the cone's edge"),
              ("slide_per_stance_m", "slide per stance (mm, median)"))
    for ax, (key, label) in zip(axes, panels):
        for j, (leg, color) in enumerate((("back", "C0"), ("front", "C1"))):
            for r in report["runs"]:
                value = r[leg][key]
                if value is None:
                    continue
                value = value["median"] if key == "touchdown_angle_rad" else value
                value = value * 1e3 if key == "slide_per_stance_m" else value
                x = r["command"] + 0.03 * (j - 0.5)
                ax.plot(x, value, "o" if r["status"] == "ok" else "x", ms=3, color=color,
                        label=leg if r is report["runs"][0] else None)
        ax.axvspan(report["schedule_top_mps"] + 0.1, max(report["speeds"]) + 0.2,
                   color="0.9", zorder=0)
        ax.set_xlabel("command (m/s)")
        ax.set_title(label, fontsize=9)
    axes[0].axhline(cone, color="k", lw=0.8, ls="--")
    axes[0].text(0.5, cone + 0.005, f"atan(μ) = {cone:.3f}", fontsize=8)
    axes[0].legend(fontsize=8, loc="lower right")
    axes[1].set_ylim(0, 1)
    fig.suptitle(f"the bound's toes and the friction cone (μ = {report['friction']:g}), "
                 f"{report['copies']} starts {report['eps_mps']:g} m/s apart, "
                 f"{report['duration_s']:g} s from {report['from_s']:g} s; grey: beyond "
                 "the schedule's sets", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def run_all(speeds, copies: int, eps: float, duration: float, t_from: float) -> dict:
    from mjbound.config import RunConfig
    from mjbound.control.bound_schedule import beyond

    jobs = [(v, v + k * eps, 0.0, duration, t_from) for v in speeds for k in range(copies)]
    jobs.append((1.5, *FALLING_START, 2.0, 0.0))
    rows = []
    with ProcessPoolExecutor(2) as pool:
        for row in pool.map(measure, jobs):
            rows.append(row)
            print(f"{row['command']} m/s from {row['initial_speed']:.12g} m/s: {row['status']}, "
                  f"{row['mean_speed_mps']:.2f} m/s; loaded steps at the cone's edge: back "
                  f"{row['back']['share_at_edge']:.2f}, front {row['front']['share_at_edge']:.2f}",
                  flush=True)
    friction = RunConfig().robot.friction
    return {"friction": friction, "cone_rad": math.atan(friction), "speeds": list(speeds),
            "copies": copies, "eps_mps": eps, "duration_s": duration, "from_s": t_from,
            "schedule_top_mps": beyond("builtin", [])[2], "runs": rows[:-1],
            "falling_start": rows[-1]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", type=float, nargs="+",
                    default=[0.5, 1.0, 1.5, 2.0, 2.5, 2.75, 3.0])
    ap.add_argument("--copies", type=int, default=8)
    ap.add_argument("--eps", type=float, default=1e-9, help="m/s between the starts")
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--from", dest="t_from", type=float, default=5.0,
                    help="s: the steps and stances counted begin here")
    ap.add_argument("--out", default="docs/bound/friction.json")
    ap.add_argument("--replot", action="store_true", help="the figure from --out's JSON")
    args = ap.parse_args(argv)
    from mjbound.cli.report_files import write_or_replot
    if args.copies < 1 or args.eps <= 0 or not 0 <= args.t_from < args.duration:
        print(f"--copies {args.copies}, --eps {args.eps}, --from {args.t_from}, --duration "
              f"{args.duration}: the copies and eps must be positive, --from within the run",
              file=sys.stderr)
        return 2
    return write_or_replot(
        "scripts/docs/bound_friction.py", argv if argv is not None else sys.argv[1:],
        args.out, args.replot,
        lambda: run_all(args.speeds, args.copies, args.eps, args.duration, args.t_from),
        plot)


if __name__ == "__main__":
    raise SystemExit(main())
