"""Plot scripts/explore_bound.py's CSV: what a clean bound can reach with the paper's
parameters (docs/gait_search/explore.png).

    python scripts/plot_explore.py docs/gait_search/explore.csv docs/figures/explore_bound.png
"""

from __future__ import annotations

import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(path):
    rows = [r for r in csv.DictReader(open(path)) if r["status"] == "ok" and r["late_speed"]]
    f = lambda k: np.array([float(r[k]) for r in rows])  # noqa: E731
    return rows, f


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    paths, out = argv[:-1], argv[-1]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    total = ok = 0
    for path in paths:
        rows, f = load(path)
        total += sum(1 for _ in csv.DictReader(open(path)))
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
