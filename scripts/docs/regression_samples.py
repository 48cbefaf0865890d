"""How many perturbed strides the stride map's regression needs: one pool of strides
about the bound's orbit at a command, refitted over subsets of several sizes drawn from
it, and the range of the largest |Floquet multiplier| and of its bootstrap 95 % bound
across the subsets.

    python scripts/docs/regression_samples.py [--speed 2.0] [--pool 3000]
        [--sizes 300 600 1000 1500 2000] [--subsets 6] [--spread 0.2]
        [--out docs/bound/regression_samples.json] [--replot]

The config, section and fit are `bound_speed_curve.py`'s: the regression of
`find_periodic` (here its `fit_map` on the pool's strides) about the point one Newton
iteration from the run's best section state. Subsets of one pool overlap (2000
of 3000 share two thirds), so the range at the larger sizes is narrower than that of
independent draws; `scripts/docs/bound_speed_curve.py --seeds` fits independent ones.
About 6 minutes on 2 cores with a pool of 3000.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]  # scripts/docs/ -> the repository


def measure(speed: float, pool: int, sizes: list[int], subsets: int, spread: float) -> dict:
    import bound_speed_curve  # this folder's: the speed curve's config of a command

    from mjbound.analysis import periodic
    from mjbound.cli.progress import Progress
    from mjbound.sim.setup import prepare

    config, model = prepare(bound_speed_curve._bound(speed, 20.0))
    scale = periodic.Coordinates.of(config, model).scale
    x0, mode = periodic.start_point(config)

    def step(xs, progress=None):
        return periodic.return_map(config, xs, nthread=2, mode=mode, progress=progress)

    x0 = periodic.newton(step, x0, scale, iterations=1)["x"]  # as find_periodic's start
    dz = np.random.default_rng(0).normal(size=(pool, len(x0))) * spread
    with Progress(f"{pool} perturbed strides at {speed:g} m/s") as bar:
        px, _ = step(x0 + dz * scale, bar.update)
    rows = []
    for size in sizes:
        fits = []
        for k in range(subsets):
            pick = np.random.default_rng(1000 * size + k).choice(pool, size, replace=False)
            fit = periodic.fit_map(dz[pick], px[pick], x0, scale,
                                   rng=np.random.default_rng(k))
            fits.append((fit["max_abs_multiplier"], fit["max_abs_multiplier_upper95"],
                         fit["misfit"]))
        lam, up, misfit = (np.array(x) for x in zip(*fits))
        rows.append({"size": size, "max_abs_multiplier": lam.tolist(),
                     "max_abs_multiplier_upper95": up.tolist(), "misfit": misfit.tolist()})
        print(f"{size:5d} strides: largest |multiplier| {lam.min():.3f}-{lam.max():.3f}, "
              f"95 % bound {up.min():.3f}-{up.max():.3f}", file=sys.stderr, flush=True)
    whole = periodic.fit_map(dz, px, x0, scale, rng=np.random.default_rng(0))
    return {"speed": speed, "pool": pool, "spread_of_scale": spread, "subsets": subsets,
            "returned": int(np.isfinite(px).all(axis=1).sum()),
            "pool_fit": {k: whole[k] for k in (
                "max_abs_multiplier", "max_abs_multiplier_upper95", "misfit",
                "stride_misfit_median", "stride_misfit_max")},
            "sizes": rows}


def plot(data: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mjbound.config.stamp import save_figure

    sizes = np.array([r["size"] for r in data["sizes"]])
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    for key, label, colour in (("max_abs_multiplier", "largest |multiplier|", "C0"),
                               ("max_abs_multiplier_upper95", "its 95 % bound", "C1")):
        values = [np.array(r[key]) for r in data["sizes"]]
        ax.fill_between(sizes, [v.min() for v in values], [v.max() for v in values],
                        color=colour, alpha=0.3)
        ax.plot(sizes, [np.median(v) for v in values], "o-", color=colour,
                label=f"{label} (median, band: range of {data['subsets']} subsets)")
    ax.axhline(1.0, color="C3", lw=1, ls=":", label="stable below 1")
    ax.axhline(data["pool_fit"]["max_abs_multiplier"], color="k", lw=1, ls="--",
               label=f"fit over the whole pool of {data['pool']}")
    ax.set_xlabel("perturbed strides fitted")
    ax.set_ylabel("|Floquet multiplier|")
    ax.set_title(f"The stride map's regression at {data['speed']:g} m/s, spread "
                 f"{data['spread_of_scale']:g} of a scale", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, path, dpi=100)
    plt.close(fig)


def _bad_option(args) -> str | None:
    """The first option out of its range, in one line (None if all are in range)."""
    bad = [s for s in args.sizes if not 200 <= s <= args.pool]
    if bad:
        return f"--sizes {bad[0]}: a subset needs 200 to --pool {args.pool} strides"
    if args.subsets < 1:
        return f"--subsets {args.subsets} must be at least 1"
    if not 0 < args.spread <= 0.5:
        return f"--spread {args.spread!r} must be in (0, 0.5] of a scale"
    return None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed", type=float, default=2.0)
    ap.add_argument("--pool", type=int, default=3000)
    ap.add_argument("--sizes", type=int, nargs="+", default=[300, 600, 1000, 1500, 2000])
    ap.add_argument("--subsets", type=int, default=6)
    ap.add_argument("--spread", type=float, default=0.2)
    ap.add_argument("--out", default=str(ROOT / "docs/bound/regression_samples.json"),
                    help="the JSON; its figure is written beside it (.png)")
    ap.add_argument("--replot", action="store_true", help="redraw the figure from --out")
    args = ap.parse_args(argv)
    problem = None if args.replot else _bad_option(args)
    if problem:
        print(problem, file=sys.stderr)
        return 2
    from mjbound.cli.report_files import write_or_replot
    from mjbound.errors import ConfigError

    try:
        return write_or_replot(
            "scripts/docs/regression_samples.py", sys.argv[1:] if argv is None else argv,
            args.out, args.replot,
            lambda: measure(args.speed, args.pool, args.sizes, args.subsets, args.spread),
            lambda data, figure: plot(data, Path(figure)))
    except ConfigError as err:  # a --speed with no orbit to fit: nothing is written
        print(f"--speed {args.speed:g}: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
