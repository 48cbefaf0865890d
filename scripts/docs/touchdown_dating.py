"""How well the bound dates its touchdowns at a slow tick: the `bound-200hz` scenario
at 1.5 m/s, each touchdown dated by the touch force's crossing or by the toe's height,
against the true time (`mjbound.analysis.touchdown`). Writes
docs/bound/touchdown_dating.json and its figure, touchdown_dating.png.

    python scripts/docs/touchdown_dating.py [--seconds 20] [--out docs/bound/touchdown_dating.json]
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

DATINGS = ("force", "toe")


def measure(seconds: float, speed: float) -> dict:
    from mjbound.analysis.touchdown import touchdown_errors
    from mjbound.config import RunConfig, replace
    from mjbound.config.scenarios import SCENARIOS

    out = {"scenario": "bound-200hz", "speed_mps": speed, "seconds": seconds}
    for dating in DATINGS:
        config = replace(RunConfig(), {
            **SCENARIOS["bound-200hz"], "scenario.speed_command": repr(speed),
            "scenario.initial_speed": speed, "scenario.duration": seconds,
            "bound.touchdown_dating": dating})
        e = touchdown_errors(config)
        out[dating] = {"errors_s": [float(x) for x in e], "touchdowns": len(e),
                       "median_s": float(np.median(e)), "mean_s": float(e.mean()),
                       "within_1ms": float((e <= 0.001).mean())}
        print(f"{dating}: {len(e)} touchdowns, median error {np.median(e) * 1e3:.2f} ms, "
              f"{(e <= 0.001).mean():.0%} within 1 ms", flush=True)
    return out


def plot(report: dict, path: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.4))
    bins = np.linspace(0, 5.0, 21)
    for dating, color in zip(DATINGS, ("tab:red", "tab:blue")):
        r = report[dating]
        ax.hist(np.array(r["errors_s"]) * 1e3, bins=bins, alpha=0.6, color=color,
                label=f"{dating}: median {r['median_s'] * 1e3:.2f} ms ({r['touchdowns']})")
    ax.set_xlabel("|dated - true| touchdown time (ms), 5 ms tick")
    ax.set_ylabel("touchdowns")
    ax.set_title(f"{report['scenario']} at {report['speed_mps']:g} m/s, "
                 f"{report['seconds']:g} s", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--speed", type=float, default=1.5)
    ap.add_argument("--out", default="docs/bound/touchdown_dating.json")
    args = ap.parse_args(argv)
    from mjbound.config.paths import check_output_file, write_json
    from mjbound.errors import UsageError
    try:
        out = check_output_file(args.out, "--out")
    except UsageError as err:  # a bad --out is refused before any run
        print(err, file=sys.stderr)
        return 2
    report = {"command": " ".join(["python scripts/docs/touchdown_dating.py"]
                                  + (argv if argv is not None else sys.argv[1:])),
              **measure(args.seconds, args.speed)}
    write_json(out, report)
    plot(report, os.path.splitext(str(out))[0] + ".png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
