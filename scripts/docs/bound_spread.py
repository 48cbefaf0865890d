"""The period-one rows against a perturbation at the last bits: each constant command
run from copies of its start whose speeds differ by k·eps (k = 0 … copies − 1, eps
1e-9 m/s by default), 60 s each, in one batch; writes docs/bound/spread_NAME.json and
its figure, and prints one line per run.

    python scripts/docs/bound_spread.py [--scenario bound] [--speeds 0.5 1.0 1.5 2.0]
        [--copies 8] [--eps 1e-9] [--set FIELD=VALUE ...] [--nthread 2]
        [--out docs/bound/spread_bound.json]
    python scripts/docs/bound_spread.py --replot --out FILE   # the figure from the JSON

A perturbation of 1e-9 m/s is far below anything a user sets, and of the size of the
rounding by which two machines differ (a CPU's or a numpy build's last bit in sin
and cos). A row met on one copy and missed on the next is met by the orbit's luck,
not by its design; a row met on every copy is met.
Each copy is scored as `bound_report.py` scores the period group (its `measure`), and
against the period-one row: status ok; every stride from the 8th within ±5 % of the
command; their mean within ±2 %; period and speed CVs at most 0.02; every cycle a true
bound; no swing strike; median swing clearance at least 20 mm; the lower link never
within 1 mm of its travel limit.
"""

from __future__ import annotations

import argparse
import sys

SPEEDS = (0.5, 1.0, 1.5, 2.0)


def misses(row: dict, travel_end: float) -> list[str]:
    """The period-one criteria this run misses (empty: the row is met)."""
    out = []
    if row["status"] != "ok":
        out.append(f"{row['status']} at {row['t_end_s']:.1f} s")
        return out
    if row["within_5pct"] < row["strides_counted"] or not row["strides_counted"]:
        out.append(f"{row['within_5pct']} of {row['strides_counted']} strides within ±5 %")
    cmd = float(row["command"])
    if row["mean_counted_mps"] is None or abs(row["mean_counted_mps"] / cmd - 1) > 0.02:
        out.append("mean outside ±2 %")
    for key in ("period_cv", "speed_cv"):
        if row[key] is None or row[key] > 0.02:
            out.append(f"{key} {row[key]:.4f}" if row[key] is not None else f"{key} none")
    if row["bound_cycle_fraction"] < 1.0:
        out.append(f"true bound {row['bound_cycle_fraction']:.0%}")
    if row["swing_strikes"]:
        out.append(f"{row['swing_strikes']} strikes")
    if (row["median_swing_clearance_m"] or 0.0) < 0.02:
        out.append("clearance under 20 mm")
    if row["min_lower_link_m"] < travel_end + 0.001:
        out.append("lower link at its travel limit")
    return out


def run_spread(scenario: str, speeds, copies: int, eps: float, duration: float,
               nthread: int, overrides=()) -> dict:
    import bound_report  # this folder's: the period group's scoring

    from mjbound.config import RunConfig, apply_overrides, replace
    from mjbound.config.scenarios import SCENARIOS
    from mjbound.metrics.counted import from_nth
    from mjbound.sim.batch import run_batch

    runs = [(v, k) for v in speeds for k in range(copies)]
    configs = [apply_overrides(replace(RunConfig(), {
        **SCENARIOS[scenario], "scenario.speed_command": repr(v),
        "scenario.initial_speed": v + k * eps, "scenario.duration": duration}), overrides)
        for v, k in runs]
    travel_end = configs[0].robot.lower_link_min_length
    results = run_batch(configs, nthread=nthread, energetics=False)
    rows = []
    for (v, k), r in zip(runs, results):
        row = {"speed": v, "copy": k, **bound_report.measure(r, repr(v), from_nth(8))}
        row["misses"] = misses(row, travel_end)
        rows.append(row)
        print(f"{scenario} {v} m/s copy {k}: " + ("met" if not row["misses"]
                                                  else "; ".join(row["misses"])), flush=True)
    summary = {repr(v): sum(not r["misses"] for r in rows if r["speed"] == v) for v in speeds}
    return {"scenario": scenario, "set": list(overrides), "eps_mps": eps, "copies": copies,
            "duration_s": duration, "met_of_copies": summary, "runs": rows}


def plot(report: dict, path: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for r in report["runs"] if r["status"] == "ok"]
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2))
    for ax, (key, label) in zip(axes, (("period_cv", "stride period CV"),
                                       ("speed_cv", "stride speed CV"))):
        for r in report["runs"]:
            x = r["speed"] + 0.02 * (r["copy"] - report["copies"] / 2)
            if r["status"] != "ok":
                ax.plot(x, 0.0, "rx")
                continue
            ax.plot(x, r[key], "o", ms=4, color="C0" if not r["misses"] else "C1")
        ax.axhline(0.02, color="k", lw=0.8, ls="--")
        ax.set_xlabel("command (m/s)")
        ax.set_ylabel(label)
        ax.set_yscale("log")
        shown = [r[key] for r in rows if r[key]]
        ax.set_ylim(min([1e-3] + shown) / 2, max([0.1] + shown) * 1.2)
    ground = ", ".join(report.get("set") or [])
    axes[0].set_title(f"{report['scenario']}: {report['copies']} starts {report['eps_mps']:g} m/s"
                      f" apart, {report['duration_s']:g} s" + (f", {ground}" if ground else ""),
                      fontsize=9)
    axes[1].set_title("blue: row met, orange: missed, x: fell; dashed: 0.02", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="bound", choices=("bound",))
    ap.add_argument("--speeds", type=float, nargs="+", default=list(SPEEDS))
    ap.add_argument("--copies", type=int, default=8)
    ap.add_argument("--eps", type=float, default=1e-9, help="m/s between copies' starts")
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--nthread", type=int, default=2)
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                    help="a config field over the scenario's (repeatable)")
    ap.add_argument("--out", help="default: docs/bound/spread_SCENARIO.json")
    ap.add_argument("--replot", action="store_true", help="the figure from --out's JSON")
    args = ap.parse_args(argv)
    from mjbound.cli.report_files import write_or_replot
    if args.copies < 1 or args.eps <= 0 or args.duration <= 0:
        print(f"--copies {args.copies}, --eps {args.eps}, --duration {args.duration}: "
              "each must be positive", file=sys.stderr)
        return 2
    return write_or_replot(
        "scripts/docs/bound_spread.py", argv if argv is not None else sys.argv[1:],
        args.out or f"docs/bound/spread_{args.scenario}.json", args.replot,
        lambda: run_spread(args.scenario, args.speeds, args.copies, args.eps,
                           args.duration, args.nthread, args.set), plot)


if __name__ == "__main__":
    sys.exit(main())
