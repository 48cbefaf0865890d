"""How the bound controller's switching shapes its return map: the stance knee's
chatter, Newton on the map and a scan of the map along the trunk's pitch, for the
switching variants at one command; writes docs/bound/switching.json and
docs/bound/switching.png.

    python scripts/docs/bound_switching.py [--speed 1.5] [--iterations 12]
        [--variants tick dated latched latched-continuous] [--nthread 2]
        [--out docs/bound/switching.json] [--replot]

Variants (bound fields):
  tick      the default: each mode change acts at the tick that sees it, the thrust
            while the spring extends (switching tick, thrust_onset extending);
  dated     the same gains, each mode change dated within its tick and the late
            switch's impulse made up (switching blended);
  latched   dated, and the thrust latched from the spring's first extension to the
            stance's end, on its own searched gains (the `bound-latched` scenario);
  latched-continuous
            latched, on a floor whose impedance rises from zero over 1 mm
            (solver.contact_impedance continuous): not the issue's floor, run to
            tell the floor's jumps from the controller's.

Per variant: a 10 s run (chatter: the stance knee's flips between +-100 N m from one
tick to the next, metrics/chatter.py; stride CVs), `find_periodic` from the run's own
best return (residual history, largest |multiplier|, Jacobian columns agreeing at
1e-4), and the map's residual along q:rooty at 41 offsets within +-0.02 and within
+-0.0002 of its scale around Newton's last point (the median and largest step between
neighbours: a smooth map has steps of one size, a rough one jumps).
"""

from __future__ import annotations

import argparse
import json
import os
import sys

#: variant -> (scenario, fields set over it)
VARIANTS = {
    "tick": ("bound", {}),
    "dated": ("bound", {"bound.switching": "blended"}),
    "latched": ("bound-latched", {}),
    "latched-continuous": ("bound-latched", {"solver.contact_impedance": "continuous"}),
}


def plot(rows: dict, v: float, path: str) -> None:
    """The coarse and the fine scan's residuals and Newton's residuals, per variant."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, (a, f, b) = plt.subplots(1, 3, figsize=(15, 3.6))
    for name, row in rows.items():
        if "scan" in row:
            a.plot(row["scan"]["offsets_of_scale"], row["scan"]["residual"], ".-", label=name)
            fine = np.array(row["fine_scan"]["residual"])
            f.plot(1e4 * np.array(row["fine_scan"]["offsets_of_scale"]),
                   fine - fine[len(fine) // 2], ".-", label=name)
            b.semilogy(range(1, len(row["residual_history"]) + 1), row["residual_history"],
                       "o-", label=f"{name} ({row['knee_limit_flips']} knee flips in 10 s)")
    a.set_xlabel(f"pitch offset on the section (scales of 0.01 rad), {v:g} m/s")
    a.set_ylabel("scaled residual |P(x) - x|")
    a.legend(fontsize=7)
    f.set_xlabel("pitch offset, 100x finer (1e-4 of the scale)")
    f.set_ylabel("residual - residual at the centre")
    f.legend(fontsize=7)
    b.axhline(1e-3, color="k", ls="--", lw=0.8)
    b.set_xlabel("Newton iteration")
    b.set_ylabel("scaled residual")
    b.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed", type=float, default=1.5)
    ap.add_argument("--iterations", type=int, default=12)
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--nthread", type=int, default=2)
    ap.add_argument("--out", default="docs/bound/switching.json")
    ap.add_argument("--replot", action="store_true",
                    help="redraw switching.png from --out's JSON and stop")
    args = ap.parse_args(argv)
    out_dir = os.path.dirname(os.path.abspath(args.out))
    if not os.path.isdir(out_dir):
        print(f"--out {args.out!r}: no directory {out_dir!r}", file=sys.stderr)
        return 2
    if args.replot:
        if not os.path.isfile(args.out):
            print(f"--out {args.out!r}: no such file to replot", file=sys.stderr)
            return 2
        with open(args.out) as fh:
            done = json.load(fh)
        plot(done["variants"], done["speed"], os.path.join(out_dir, "switching.png"))
        return 0
    import numpy as np

    from mjbound.analysis.periodic import find_periodic, scan
    from mjbound.config import RunConfig, replace
    from mjbound.config.scenarios import SCENARIOS
    from mjbound.metrics.chatter import limit_flips
    from mjbound.sim.batch import run_batch

    v = args.speed

    def config(variant, duration=20.0):
        scenario, extra = VARIANTS[variant]
        return replace(RunConfig(), {**SCENARIOS[scenario], **extra,
                                     "scenario.speed_command": repr(v),
                                     "scenario.initial_speed": v,
                                     "scenario.duration": duration})

    n = args.nthread
    runs = run_batch([config(name, 10.0) for name in args.variants], nthread=n)
    rows = {}
    for name, r in zip(args.variants, runs):
        s = r.summary
        row = {"status": s["status"], "mean_speed_mps": s["mean_speed_mps"],
               "stride_period_cv": s["stride_period_cv"], "stride_speed_cv": s["stride_speed_cv"],
               "cycles": s["cycles"], "knee_limit_flips": limit_flips(r.log)}
        if s["status"] == "ok":
            p = find_periodic(config(name), iterations=args.iterations, nthread=n)
            row.update({k: p[k] for k in ("residual_history", "max_abs_multiplier",
                                          "jacobian_check", "stride_period_s")})
            for key, span in (("scan", 0.02), ("fine_scan", 0.0002)):
                sc = scan(config(name), p, offsets=np.linspace(-span, span, 41), nthread=n)
                steps = np.linalg.norm(np.diff(sc.pop("returns"), axis=0), axis=1)
                row[key] = {**sc, "median_step": float(np.nanmedian(steps)),
                            "largest_step": float(np.nanmax(steps))}
        rows[name] = row
        print(json.dumps({name: {k: row.get(k) for k in ("status", "knee_limit_flips",
                                                         "max_abs_multiplier")},
                          "residual": row.get("residual_history", [None])[-1],
                          "scan_steps": [row.get(key, {}).get(k)
                                         for key in ("scan", "fine_scan")
                                         for k in ("median_step", "largest_step")]}),
              flush=True)

    plot(rows, v, os.path.join(out_dir, "switching.png"))
    with open(args.out, "w") as fh:
        json.dump({"command": " ".join(["python scripts/docs/bound_switching.py"]
                                       + (argv if argv is not None else sys.argv[1:])),
                   "speed": v, "variants": rows}, fh, indent=1)
        fh.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
