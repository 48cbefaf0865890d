"""The return map of the regular bound (rows_search_1.0_bound.json at a 1.0 m/s command,
default floor): Newton on P(x) - x from its closest return in a 30 s run, and the
Floquet multipliers there (mjbound.analysis.periodic, with the prototype registered
as a controller). The prototype's filters (speed, stance time) and its thrust restart
at each crossing, so this is the map of a controller that forgets them every stride.

    python docs/analysis/clocked_bound/periodic_bound.py [--iterations 10]
"""

import argparse
import json
import os
import sys

HERE = os.path.dirname(__file__)
sys.path.insert(0, HERE)  # beside runner.py


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--iterations", type=int, default=10)
    ap.add_argument("--out", default=os.path.join(HERE, "periodic_bound.json"))
    args = ap.parse_args()
    import numpy as np

    import clocked
    import runner
    from mjbound import config as cfg
    from mjbound.analysis import periodic
    from mjbound.control import registry
    from mjbound.robot.model import build_model
    from mjbound.sim.batch import run_batch

    p = runner.best_params("rows_search_1.0_bound.json")
    clocked.Clocked.PARAMS = p  # one dict: every simulation of a batch
    registry.register(clocked.Clocked)
    c = cfg.replace(runner.default_floor_cfg(1.0, 30.0),
                    {"scenario.controller": clocked.Clocked.name})
    r = run_batch([c], initial=[runner.initial_state(1.0, knee=p["td_knee"])])[0]
    model = build_model(c)
    co = periodic.Coordinates(model)
    secs = periodic.crossings(r.log, model, after=5.0, substeps=c.substeps)
    x = np.array([co.reduce(s.qpos, s.qvel) for s in secs])
    gaps = np.linalg.norm((x[1:] - x[:-1]) / co.scale, axis=1)
    same = np.array([np.array_equal(a.mode, b.mode) for a, b in zip(secs[:-1], secs[1:])])
    gaps[~same] = np.inf
    k = int(np.argmin(gaps))
    print(f"{len(secs)} crossings after 5 s; closest return: gap {gaps[k]:.3g} (scaled)",
          flush=True)
    out = periodic.find_periodic(c, iterations=args.iterations, x0=x[k], mode=secs[k].mode)
    out["command"] = "python docs/analysis/clocked_bound/periodic_bound.py " + " ".join(sys.argv[1:])
    out["closest_return_gap"] = float(gaps[k])
    with open(args.out, "w") as fh:
        json.dump(out, fh, indent=1)
        fh.write("\n")
    print(json.dumps({key: out[key] for key in ("residual_history", "converged",
                                                "max_abs_multiplier", "stable",
                                                "stride_period_s", "jacobian_check")}))
    mags = sorted((abs(complex(*m)) for m in out["floquet_multipliers"]), reverse=True)
    print("largest |multipliers|:", [round(v, 3) for v in mags[:5]])


if __name__ == "__main__":
    main()
