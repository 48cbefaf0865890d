"""CMA-ES over the prototype's parameters for a bound that survives and repeats: 10 s
runs at one command on the default floor, one batch per generation.

    python docs/analysis/clocked_bound/search.py [--speed 1.0] [--generations 25]
        [--popsize 16] [--seed 1] [--out rows_search.json]

Cost of a run: a fall costs 10 plus the seconds it missed; a full run the stride
period CV + stride speed CV + --speed-weight × |mean speed / command - 1| + 0.05 per swing strike per
cycle + the share of cycles that are not a true bound (+ --double-stance-weight per
unit of double stance above 10 % of the time).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))  # beside runner.py

#: name -> (low, high); a pair name ending in "_b"/"_f" is that leg's entry of a field
BOX = {
    "td_knee": (0.4, 1.1), "swing_knee": (1.2, 2.2), "swing_kp_knee": (100.0, 800.0),
    "stance_kp_knee": (200.0, 1500.0), "thrust0_b": (0.0, 0.7), "thrust0_f": (0.0, 0.7),
    "thrust_max": (0.0, 1.0), "kH": (0.0, 6.0), "H_d": (0.5, 0.7), "kv": (0.0, 0.3),
    "kp_pitch": (-50.0, 100.0), "kd_pitch": (-5.0, 10.0), "tau_sweep_b": (-40.0, 10.0),
    "tau_sweep_f": (-40.0, 10.0), "t_retract": (0.0, 0.08), "swing_kp_hip": (50.0, 400.0),
    "window": (0.05, 0.5), "t_sw_min": (0.0, 0.1),
}


def params_of(u: np.ndarray) -> dict:
    """Controller parameters from a point u in [0, 1]^n of the box."""
    lo = np.array([b[0] for b in BOX.values()])
    hi = np.array([b[1] for b in BOX.values()])
    x = dict(zip(BOX, lo + np.clip(u, 0, 1) * (hi - lo)))
    p = {k: v for k, v in x.items() if not k.endswith(("_b", "_f"))}
    for pair in ("thrust0", "tau_sweep"):
        p[pair] = (x[pair + "_b"], x[pair + "_f"])
    p["gate"] = 0.0
    return p


def point_of(p: dict) -> np.ndarray:
    """The point of the box in [0, 1]^n that params_of maps to p."""
    x = {k: v for k, v in p.items() if k in BOX}
    for pair in ("thrust0", "tau_sweep"):
        x[pair + "_b"], x[pair + "_f"] = p[pair]
    return np.array([(x[k] - lo) / (hi - lo) for k, (lo, hi) in BOX.items()])


def cost(s: dict, command: float, duration: float, double_stance_weight: float = 0.0,
         speed_weight: float = 1.0) -> float:
    if s["status"] != "ok":
        return 10.0 + (duration - s["t_end_s"])
    if s["cycles"] < 4:
        return 10.0
    return float(s["stride_period_cv"] + s["stride_speed_cv"]
                 + speed_weight * abs(s["mean_speed_mps"] / command - 1)
                 + 0.05 * s["swing_strikes"] / s["cycles"] + (1 - s["bound_cycle_fraction"])
                 + double_stance_weight * max(0.0, s["double_stance_fraction"] - 0.1))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed", type=float, default=1.0)
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--generations", type=int, default=25)
    ap.add_argument("--popsize", type=int, default=16)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--start", help="a search file whose best_params are the start")
    ap.add_argument("--sigma", type=float, default=0.25)
    ap.add_argument("--speed-weight", type=float, default=1.0,
                    help="cost per unit of |mean speed / command - 1|")
    ap.add_argument("--double-stance-weight", type=float, default=0.0,
                    help="cost per unit of double stance above 10 %% of the time")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(__file__), "rows_search.json"),
                    help="the search file to write")
    args = ap.parse_args()
    import cma  # after the argument parse: --help stays instant

    import clocked
    import runner
    from mjbound.sim.batch import run_batch

    base = runner.default_floor_cfg(args.speed, args.duration)
    x0 = np.full(len(BOX), 0.5)
    if args.start:
        with open(args.start) as fh:
            x0 = point_of(json.load(fh)["best_params"])
    es = cma.CMAEvolutionStrategy(x0, args.sigma,
                                  {"popsize": args.popsize, "seed": args.seed, "bounds": [0, 1],
                                   "verbose": -9})
    best = (np.inf, None, None)
    history = []
    t0 = time.time()
    for g in range(args.generations):
        us = es.ask()
        ps = [params_of(np.asarray(u)) for u in us]
        clocked.Clocked.PARAMS = ps
        init = [runner.initial_state(args.speed, knee=p["td_knee"]) for p in ps]
        res = run_batch([base] * len(ps), controller=clocked.Clocked, nthread=2, initial=init)
        cs = [cost(r.summary, args.speed, args.duration, args.double_stance_weight,
                   args.speed_weight) for r in res]
        es.tell(us, cs)
        k = int(np.argmin(cs))
        if cs[k] < best[0]:
            s = res[k].summary
            best = (cs[k], ps[k], {key: s[key] for key in runner.KEYS})
        history.append(float(min(cs)))
        print(f"generation {g + 1:3d}  best {min(cs):7.3f}  overall {best[0]:7.3f}  "
              f"({time.time() - t0:4.0f} s)", flush=True)
    out = {"command": " ".join(["python docs/analysis/clocked_bound/search.py"] + sys.argv[1:]),
           "speed": args.speed, "duration_s": args.duration, "best_cost": best[0],
           "best_params": best[1], "best_summary": best[2], "generation_best": history}
    with open(args.out, "w") as fh:
        json.dump(out, fh, indent=1, default=float)
        fh.write("\n")
    print(json.dumps(best[2], default=float))


if __name__ == "__main__":
    main()
