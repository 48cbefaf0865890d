"""The bound controller's return map across commands: Newton on the map (the
controller's memory carried as coordinates), the largest |Floquet multiplier| and the
cost of transport at each command, beside the paper's open loop; writes
docs/bound/stability.json and docs/bound/stability.png.

    python scripts/docs/bound_stability.py [--speeds 0.5 1.0 1.5 2.0 2.5]
        [--iterations 8] [--set FIELD=VALUE ...] [--out docs/bound/stability.json]

Each command: `mjbound analyze periodic --scenario bound --speed V` (find_periodic),
and a 20 s run of the `bound` scenario at V for the cost of transport. The open loop's
point is its own analysis (docs/analysis/periodic_open_loop.json) and its 10 s run.
At --scan-speed (default 1.5 m/s) the map's residual is also scanned along the pitch
coordinate around Newton's last point, ±0.02 of its scale in 41 steps: where the map
jumps (an event moving across a control tick), Newton cannot go below the jump.
"""

from __future__ import annotations

import argparse
import json
import os
import sys


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speeds", type=float, nargs="+", default=[0.5, 1.0, 1.5, 2.0, 2.5])
    ap.add_argument("--iterations", type=int, default=8)
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    ap.add_argument("--scan-speed", type=float, default=1.5)
    ap.add_argument("--out", default="docs/bound/stability.json")
    args = ap.parse_args(argv)
    out_dir = os.path.dirname(os.path.abspath(args.out))
    if not os.path.isdir(out_dir):
        print(f"--out {args.out!r}: no directory {out_dir!r}", file=sys.stderr)
        return 2
    import numpy as np

    from mjbound.analysis.periodic import find_periodic, scan
    from mjbound.config import RunConfig, apply_overrides, replace
    from mjbound.config.scenarios import SCENARIOS
    from mjbound.sim.batch import run_batch

    def config(v, duration=20.0):
        return apply_overrides(replace(RunConfig(), {
            **SCENARIOS["bound"], "scenario.speed_command": repr(v),
            "scenario.initial_speed": v, "scenario.duration": duration}), args.set)

    runs = run_batch([config(v) for v in args.speeds] + [RunConfig()], nthread=2,
                     energetics=True)
    rows, scan_row = [], None
    for v, r in zip(args.speeds, runs):
        row = {"command_mps": v, "status": r.summary["status"],
               "mean_speed_mps": r.summary["mean_speed_mps"],
               "cost_of_transport": r.summary["cost_of_transport"]}
        if r.summary["status"] == "ok":
            p = find_periodic(config(v), iterations=args.iterations, nthread=2)
            row.update({k: p[k] for k in ("residual", "residual_history", "converged",
                                          "max_abs_multiplier", "stable", "stride_period_s",
                                          "jacobian_check", "discontinuous_columns")})
            row["abs_multipliers"] = [float(np.hypot(a, b)) for a, b in
                                      p["floquet_multipliers"]]
            if v == args.scan_speed:
                sc = scan(config(v), p, nthread=2)
                sc.pop("returns")
                scan_row = {"coordinate": sc["coordinate"],
                            "steps_of_scale": sc["offsets_of_scale"],
                            "residual": sc["residual"], "return_time_s": sc["return_time_s"]}
        rows.append(row)
        print(json.dumps({k: row.get(k) for k in ("command_mps", "status", "mean_speed_mps",
                                                  "cost_of_transport", "residual",
                                                  "max_abs_multiplier", "converged")}),
              flush=True)
    with open("docs/analysis/periodic_open_loop.json") as fh:
        ol = json.load(fh)
    open_loop = {"mean_speed_mps": runs[-1].summary["mean_speed_mps"],
                 "cost_of_transport": runs[-1].summary["cost_of_transport"],
                 "max_abs_multiplier": ol["max_abs_multiplier"], "residual": ol["residual"]}

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b, c3) = plt.subplots(1, 3, figsize=(13, 3.4))
    got = [x for x in rows if x.get("max_abs_multiplier") is not None]
    a.plot([x["command_mps"] for x in got], [x["max_abs_multiplier"] for x in got], "o-",
           label="bound: at Newton's last point")
    for x in got:
        a.annotate(f"res {x['residual']:.2g}", (x["command_mps"], x["max_abs_multiplier"]),
                   fontsize=7, textcoords="offset points", xytext=(3, 4))
    a.plot([open_loop["mean_speed_mps"]], [open_loop["max_abs_multiplier"]], "s", color="C3",
           label="paper's open loop")
    a.axhline(1.0, color="k", lw=0.8, ls="--")
    a.set_xlabel("commanded speed (m/s; open loop: its speed)")
    a.set_ylabel("largest |Floquet multiplier|")
    a.set_yscale("log")
    a.legend(fontsize=7)
    ok = [x for x in rows if x["status"] == "ok"]
    b.plot([x["command_mps"] for x in ok], [x["cost_of_transport"] for x in ok], "o-",
           label="bound (20 s)")
    b.plot([open_loop["mean_speed_mps"]], [open_loop["cost_of_transport"]], "s", color="C3",
           label="paper's open loop (10 s)")
    b.set_xlabel("commanded speed (m/s; open loop: its speed)")
    b.set_ylabel("cost of transport")
    b.legend(fontsize=7)
    if scan_row:
        c3.plot(scan_row["steps_of_scale"], scan_row["residual"], ".-")
        c3.set_xlabel(f"pitch offset (scales of 0.01 rad), {args.scan_speed:g} m/s")
        c3.set_ylabel("scaled residual |P(x) - x|")
        c3.set_title("the map jumps within 1e-4 rad", fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "stability.png"), dpi=110)
    plt.close(fig)
    with open(args.out, "w") as fh:
        json.dump({"command": " ".join(["python scripts/docs/bound_stability.py"]
                                       + (argv if argv is not None else sys.argv[1:])),
                   "rows": rows, "open_loop": open_loop, "scan": scan_row}, fh, indent=1)
        fh.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
