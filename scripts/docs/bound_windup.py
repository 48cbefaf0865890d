"""The speed integral's clip (`bound.speed_integral_limit`) against shoves: a scan at
1.5 m/s that chooses the clip on the report's three shoves and checks it on shoves it
was not chosen on; writes docs/bound/windup.json and docs/bound/windup.png.

    python scripts/docs/bound_windup.py [--scenario bound] [--speed 1.5]
        [--limits 0.08 0.1 ...] [--nthread 2] [--out docs/bound/windup.json]
    python scripts/docs/bound_windup.py --replot     # the figure from the JSON

The stance hip's integral term k_i e, e the integral of (v - v_d) clipped to
±limit, removes the steady error the other terms leave. A shove fills it far beyond
that value, and the strides after the shove overshoot the command by as much (the
integral's windup). Per clip, in one batch:
  plain    the command from the scenario's start, 30 s: every stride from the 8th
           within ±5 %, and the integral's value at the end (its steady state);
  chosen   the report's shoves at 10 s (forward +0.5 and -0.5 m/s, up 0.3 m/s), 30 s;
  held out forward +0.4, -0.4 and +0.3, -0.3 m/s and up 0.2 m/s, at 12 and 14 s, 30 s;
  starts   the report's 16 random starts (seed 0), 20 s: which run to the end.
For a shove, the strides from the 6th after it count, as in the report. The clip is a
scheduled field (`bound_schedule.HELD`): each clip runs the builtin schedule with every
point's clip replaced (a temporary schedule file), so the runs are otherwise the
report's, and a clip that did not act (an integral beyond it) stops the scan.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile

import numpy as np

CHOSEN = (("+0.5 forward", 10.0, {"scenario.push_speed": 0.5}),
          ("-0.5 forward", 10.0, {"scenario.push_speed": -0.5}),
          ("+0.3 up", 10.0, {"scenario.push_vertical_speed": 0.3}))
HELD_OUT = (("+0.4 forward", 14.0, {"scenario.push_speed": 0.4}),
            ("-0.4 forward", 14.0, {"scenario.push_speed": -0.4}),
            ("+0.3 forward", 12.0, {"scenario.push_speed": 0.3}),
            ("-0.3 forward", 12.0, {"scenario.push_speed": -0.3}),
            ("+0.2 up", 14.0, {"scenario.push_vertical_speed": 0.2}))
LIMITS = (0.08, 0.1, 0.11, 0.12, 0.13, 0.15, 0.2, 0.5, 1.0)


def _counted(strides, at, v):
    """(within ±5 %, counted) of the strides the report counts: from the 8th (at None)
    or from the 6th after time at."""
    from mjbound.metrics.counted import after, from_nth, outside

    idx = (from_nth(8) if at is None else after(at, 6))(strides)
    return int((~outside(strides, idx, v)).sum()), len(idx)


def clipped_schedule(limit: float, folder: str) -> str:
    """A copy of the builtin schedule, in folder, with every point's speed integral
    clipped at limit (m): its path."""
    from mjbound.control import bound_schedule

    with open(bound_schedule.BUILTIN) as fh:
        data = json.load(fh)
    for point in data["points"]:
        point["values"]["bound.speed_integral_limit"] = float(limit)
    path = os.path.join(folder, f"schedule_clip_{limit!r}.json")
    with open(path, "w") as fh:
        json.dump(data, fh)
    return path


def run_scan(scenario: str, v: float, limits, nthread: int) -> dict:
    import bound_report  # this folder's: the report's random starts

    from mjbound.config import RunConfig, replace
    from mjbound.config.scenarios import SCENARIOS
    from mjbound.control.bound import BoundController
    from mjbound.sim.batch import run_batch

    e_col = BoundController.memory_names.index("speed_integral")
    base = replace(RunConfig(), {**SCENARIOS[scenario], "scenario.speed_command": repr(v),
                                 "scenario.initial_speed": v, "scenario.duration": 30.0})
    draws = [extra for _, _, extra, _, _ in bound_report.cases("starts")]
    cases = [("plain", "plain", None, {})]
    cases += [("chosen", lab, at, {"scenario.push_time": at, **push}) for lab, at, push in CHOSEN]
    cases += [("held out", lab, at, {"scenario.push_time": at, **push})
              for lab, at, push in HELD_OUT]
    cases += [("starts", (f"v0={x['scenario.initial_speed']:.2f} "
                          f"w0={x['scenario.initial_pitch_rate']:.2f}"), None,
               {**x, "scenario.duration": 20.0}) for x in draws]
    with tempfile.TemporaryDirectory() as tmp:
        schedules = {lim: clipped_schedule(lim, tmp) for lim in limits}
        configs = [replace(base, {**extra, "bound.schedule": schedules[lim]})
                   for lim in limits for _, _, _, extra in cases]
        results = run_batch(configs, nthread=nthread)
    rows = []
    for k, lim in enumerate(limits):
        runs = []
        for (kind, label, at, _), r in zip(cases, results[k * len(cases):(k + 1) * len(cases)]):
            within, counted = _counted(r.strides, at, v)
            e = r.log["controller_memory"][:, e_col]
            if np.abs(e).max() > lim * (1 + 1e-12):
                raise RuntimeError(f"the clip {lim} m did not act: the integral reached "
                                   f"{np.abs(e).max():.4f} m ({label})")
            runs.append({"kind": kind, "label": label, "status": r.summary["status"],
                         "t_end_s": r.summary["t_end_s"], "within_5pct": within,
                         "strides_counted": counted, "integral_end_m": float(e[-1]),
                         "integral_min_m": float(e.min()), "integral_max_m": float(e.max())})
        rows.append({"speed_integral_limit": float(lim), "runs": runs,
                     **tallies(runs)})
        print(json.dumps({"limit": lim, **tallies(runs)}), flush=True)
    return {"scenario": scenario, "speed": v, "limits": rows}


def tallies(runs) -> dict:
    """Per kind, the runs whose every counted stride is within ±5 % (starts: that run to
    the end), and the plain run's steady integral."""
    def clean(r):
        return r["status"] == "ok" and r["strides_counted"] > 0 \
            and r["within_5pct"] == r["strides_counted"]
    out = {}
    for kind in ("plain", "chosen", "held out"):
        sel = [r for r in runs if r["kind"] == kind]
        out[kind] = [sum(clean(r) for r in sel), len(sel)]
        out[kind + " ok"] = sum(r["status"] == "ok" for r in sel)
    sel = [r for r in runs if r["kind"] == "starts"]
    out["starts"] = [sum(r["status"] == "ok" for r in sel), len(sel)]
    out["plain integral at the end"] = next(r["integral_end_m"] for r in runs
                                            if r["kind"] == "plain")
    return out


def plot(report: dict, path: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = report["limits"]
    lim = np.array([r["speed_integral_limit"] for r in rows])
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 3.6))
    for kind, marker in (("chosen", "o-"), ("held out", "s-")):
        n = rows[0][kind][1]
        ax.plot(lim, [r[kind][0] / n for r in rows], marker,
                label=f"{kind} shoves ({n}): every stride within ±5 %")
        ax.plot(lim, [r[kind + " ok"] / n for r in rows], marker, alpha=0.35,
                label=f"{kind} shoves: status ok")
    ax.plot(lim, [r["starts"][0] / r["starts"][1] for r in rows], "^-",
            label="random starts (16) that run 20 s")
    e_ss = rows[-1]["plain integral at the end"]
    ax.set_xscale("log")
    ax.set_xlabel("bound.speed_integral_limit (m)")
    ax.set_ylabel("share of runs")
    ax.set_ylim(-0.05, 1.05)
    ax.legend(fontsize=7)
    ax.set_title(f"{report['scenario']} at {report['speed']} m/s (its steady integral "
                 f"{e_ss:.3f} m)", fontsize=9)
    for r in rows:
        e_min = [x["integral_min_m"] for x in r["runs"] if x["kind"] in ("chosen", "held out")]
        ax2.plot([r["speed_integral_limit"]] * len(e_min), e_min, "k.", ms=4)
    ax2.plot(lim, -lim, "r--", lw=1, label="-limit")
    ax2.axhline(e_ss, color="0.5", ls=":",
                label="steady integral (plain run)")
    ax2.set_xscale("log")
    for a in (ax, ax2):
        ticks = [x for x in lim if x in (0.08, 0.12, 0.2, 0.5, 1.0)] or lim
        a.set_xticks(ticks, [f"{x:g}" for x in ticks], fontsize=7)
        a.minorticks_off()
    ax2.set_xlabel("bound.speed_integral_limit (m)")
    ax2.set_ylabel("lowest integral in each shove run (m)")
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="bound", choices=("bound",))
    ap.add_argument("--speed", type=float, default=1.5)
    ap.add_argument("--limits", type=float, nargs="+", default=list(LIMITS))
    ap.add_argument("--nthread", type=int, default=2)
    ap.add_argument("--out", default="docs/bound/windup.json")
    ap.add_argument("--replot", action="store_true", help="the figure from --out's JSON")
    args = ap.parse_args(argv)
    from mjbound.cli.report_files import write_or_replot
    from mjbound.config import RunConfig, replace
    from mjbound.errors import ConfigError
    try:  # a clip out of the field's range is refused in one line, before any run
        for lim in args.limits:
            replace(RunConfig(), {"bound.speed_integral_limit": lim})
    except ConfigError as err:
        print(f"--limits: {err}", file=sys.stderr)
        return 2
    return write_or_replot(
        "scripts/docs/bound_windup.py", argv if argv is not None else sys.argv[1:],
        args.out, args.replot,
        lambda: run_scan(args.scenario, args.speed, args.limits, args.nthread), plot)


if __name__ == "__main__":
    sys.exit(main())
