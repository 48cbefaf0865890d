"""Newton on the return map with least-squares Jacobians over a cloud of starts: what
the map looks like at scales larger than its smooth pieces (docs/analysis/README.md).

    python scripts/tools/regression_newton.py "--config docs/analysis/regular_slow_gait.json" \
        --set solver.control_period=0.0005 --iterations 12 --radius 0.1

Each iteration runs, as one batch, x and 2n starts x + dz * scale with dz ~ N(0, r^2)
(n = 17 coordinates), fits P(x + dz) - (x + dz) = f0 + G dz by least squares, and
tries the Newton step -G^-1 f0 and its halves; r follows the step length, and halves
when no step lowers the residual. The fit's RMS misfit is the map's jump noise at
scale r: it bounds the residual any Newton iterate can reach.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from mjbound import config as cfg  # the config layer loads no mujoco


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_args", help="arguments of `mjbound analyze periodic`, quoted")
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE")
    ap.add_argument("--iterations", type=int, default=12)
    ap.add_argument("--radius", type=float, default=0.1, help="initial r (scaled units)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    # after the parse: --help returns before mujoco loads
    from mjbound.analysis.periodic import Coordinates, return_map, start_point
    from mjbound.cli import config_from_args
    from mjbound.robot.model import build_model

    c = cfg.apply_overrides(config_from_args(args.run_args), args.set)
    co = Coordinates(build_model(c))
    sc, n = co.scale, len(co.scale)
    x, mode = start_point(c)
    rng = np.random.default_rng(args.seed)
    r, t0 = args.radius, time.time()
    for it in range(args.iterations):
        dz = rng.normal(size=(2 * n, n)) * r
        xs = np.vstack([x, x + dz * sc])
        px, _ = return_map(c, xs, mode=mode)
        ok = np.isfinite(px).all(axis=1)
        if not ok[0]:
            print("no return from the iterate", file=sys.stderr)
            return 1
        f = (px - xs) / sc
        design = np.c_[np.ones(ok.sum()), np.r_[np.zeros((1, n)), dz][ok]]
        coef, *_ = np.linalg.lstsq(design, f[ok], rcond=None)
        f0, g = coef[0], coef[1:].T
        misfit = float(np.sqrt(np.mean((design @ coef - f[ok]) ** 2)))
        res = float(np.linalg.norm(f[0]))
        lam = np.sort(np.abs(np.linalg.eigvals(g + np.eye(n))))[::-1]
        print(f"iteration {it:2d}: residual {res:.4f}, fitted {np.linalg.norm(f0):.4f}, "
              f"fit misfit {misfit:.4f} at r {r:.2g}, largest |lambda| "
              f"{', '.join(f'{v:.2f}' for v in lam[:3])} ({time.time() - t0:.0f} s)",
              flush=True)
        full = np.linalg.lstsq(g, -f0, rcond=None)[0]
        for frac in (1.0, 0.5, 0.25, 0.125):
            trial = x + frac * full * sc
            pt, _ = return_map(c, trial[None], mode=mode)
            if np.isfinite(pt[0]).all() and np.linalg.norm((pt[0] - trial) / sc) < res:
                x = trial
                r = max(min(r, 0.5 * np.linalg.norm(frac * full) / np.sqrt(n)), 1e-4)
                break
        else:
            r *= 0.5
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
