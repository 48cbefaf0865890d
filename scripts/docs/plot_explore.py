"""Plot scripts/docs/explore_bound.py's CSVs: what a clean bound can reach with the
paper's parameters (docs/figures/explore_bound.png).

    python scripts/docs/plot_explore.py docs/gait_search/explore.csv \
        docs/gait_search/explore_frames.csv docs/figures/explore_bound.png

(the committed figure is drawn from both files). Takes a second or two.
"""

from __future__ import annotations

import argparse
import csv
import sys

import numpy as np


def load(path) -> tuple[int, list[dict], callable]:
    """(rows in the file, the rows of runs that survived with late strides, column k of
    those as an array)."""
    with open(path, newline="") as fh:
        every = list(csv.DictReader(fh))
    rows = [r for r in every if r["status"] == "ok" and r["late_speed"]]

    def f(k):
        return np.array([float(r[k]) for r in rows])

    return len(every), rows, f


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("csv", nargs="+", help="explore_bound.py output(s), drawn together")
    ap.add_argument("out", help="the figure to write (.png)")
    args = ap.parse_args(argv)
    paths, out = args.csv, args.out
    import matplotlib  # after the parse: --help returns before matplotlib loads

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    total = ok = 0
    for path in paths:
        n, rows, f = load(path)
        total += n
        ok += len(rows)
        speed, ds, bound, cv = (f("late_speed"), f("late_double_stance"),
                                f("late_bound_fraction"), f("late_period_cv"))
        sc = axes[0].scatter(speed, 100 * ds, c=bound, s=9, cmap="viridis", vmin=0.5, vmax=1)
        axes[1].scatter(speed, cv, c=bound, s=9, cmap="viridis", vmin=0.5, vmax=1)
    for ax in axes:
        ax.axvspan(1.275, 1.725, color="tab:orange", alpha=0.12, label="1.5 m/s ± 15 %")
        ax.set_xlabel("mean speed, second half of a 20 s run (m/s)")
    axes[0].axhline(10, color="tab:red", lw=1, label="10 % double stance")
    axes[0].set_ylabel("double stance (% of time)")
    axes[1].set_ylabel("stride-period coefficient of variation")
    axes[0].legend(loc="upper right", fontsize=8)
    fig.colorbar(sc, ax=axes, label="share of cycles that are a true bound")
    fig.suptitle(f"Open-loop gaits with the paper's torques: {ok} of {total} random "
                 "settings survive 20 s")
    fig.savefig(out, dpi=110, bbox_inches="tight")
    return 0


if __name__ == "__main__":
    sys.exit(main())
