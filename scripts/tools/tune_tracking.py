"""Tune the tracking controller's gains (tracking.*) by CMA-ES on speed-tracking runs.

Each candidate runs the speed-control targets' commands (the paper's schedule, 1.0 and
2.0 m/s held, a step 1.6 -> 2.0 m/s: 2.5 m/s is beyond every gait found); its cost is
the sum over runs of the RMS relative per-stride speed error after the first
`SETTLE_S` seconds following each command step, plus a penalty for a run that falls
(larger the earlier it falls). `--objective settle` and `--objective regularity` score
the settling count and the stride-to-stride variation instead.

    python scripts/tools/tune_tracking.py --evals 320 --seed 23 --sigma 0.25 --workers 2 \
        --out docs/tracking/search_tracking_gains.json

Each search in docs/tracking/search_*.json holds its command. The costs are this
script's own: `mjbound.analysis.gait_search` scores open-loop gaits against a speed
and stride frequency, not a controller's tracking of a command.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import sys
import time

import numpy as np

from mjbound import config as cfg  # the config layer loads no mujoco
from mjbound.config.scenarios import PAPER_SCHEDULE

SPACE = {
    "tracking.angle_kv": (-0.3, 0.4),
    "tracking.angle_ki": (-0.3, 0.3),
    "tracking.torque_kv": (-1.0, 4.0),
    "tracking.torque_ki": (-2.0, 4.0),
    "tracking.pitch_gain": (-60.0, 60.0),
    "tracking.pitch_rate_gain": (-15.0, 15.0),
    "tracking.speed_filter": (0.05, 0.5),
    "tracking.command_rate": (0.3, 5.0),
}
#: (speed command, duration s)
RUNS = ((PAPER_SCHEDULE, 12.0), ("1.0", 10.0), ("2.0", 10.0), ("1.6@0,2.0@5", 10.0))
SETTLE_S = 1.5


def cost_of(result, command: str) -> float:
    s = result.summary
    duration = s["config"]["scenario"]["duration"]
    if s["status"] != "ok":
        return 10.0 + 10.0 * (1 - s["t_end_s"] / duration)
    steps = [float(item.partition("@")[2] or 0) for item in command.split(",")]
    errs = [r["speed_error_mps"] / r["commanded_speed_mps"] for r in result.strides
            if all(not (t <= r["t_start"] < t + SETTLE_S) for t in steps)]
    return float(np.sqrt(np.mean(np.square(errs)))) if errs else 10.0


def settle_cost(result) -> float:
    """The settling criterion (every stride within +-10 % of the command soon after a
    step) as a cost: per command segment, the share of its strides before the
    per-stride speed is within +-10 % for good (all of them if it never is), plus the
    RMS relative error of the strides after each segment's first four."""
    s = result.summary
    duration = s["config"]["scenario"]["duration"]
    if s["status"] != "ok":
        return 10.0 + 10.0 * (1 - s["t_end_s"] / duration)
    total, errs = 0.0, []
    segments = s["tracking_segments"]
    ends = [g["t_start"] for g in segments[1:]] + [duration]
    for seg, end in zip(segments, ends):
        rows = [r for r in result.strides if seg["t_start"] <= r["t_start"] < end]
        if not rows:
            total += 1.0
            continue
        settle = seg["settle_strides"]
        total += 1.0 if settle is None else settle / len(rows)
        errs += [r["speed_error_mps"] / r["commanded_speed_mps"] for r in rows[4:]]
    return total + (float(np.sqrt(np.mean(np.square(errs)))) if errs else 1.0)


#: --objective regularity: hold 1.6 m/s and make the strides alike (the gait is
#: chaotic; a stabilising attitude loop would make it period one).
REGULARITY_RUNS = (("1.6", 10.0), ("1.2", 10.0))
REGULARITY_SPACE = {
    "tracking.pitch_gain": (-200.0, 200.0),
    "tracking.pitch_rate_gain": (-50.0, 50.0),
    "tracking.torque_kv": (-1.0, 4.0),
    "tracking.angle_kv": (-0.3, 0.4),
    "tracking.speed_filter": (0.05, 0.5),
}

#: --space placement: the regularity search over the continuous attitude foot
#: placement (touchdown angle per rad of pitch and rad/s of pitch rate, per leg) as
#: well as the stance attitude and speed gains.
PLACEMENT_SPACE = {
    "tracking.back_touchdown_pitch_gain": (-0.4, 0.4),
    "tracking.front_touchdown_pitch_gain": (-0.4, 0.4),
    "tracking.back_touchdown_pitch_rate_gain": (-0.06, 0.06),
    "tracking.front_touchdown_pitch_rate_gain": (-0.06, 0.06),
    **{k: SPACE[k] for k in ("tracking.pitch_gain", "tracking.pitch_rate_gain",
                             "tracking.torque_kv", "tracking.angle_kv")},
}

#: --space hop: the placement space and hop regulation (per-leg knee thrust on the
#: hip's landing speed).
HOP_SPACE = {**PLACEMENT_SPACE,
             "tracking.back_thrust_gain": (-2.0, 2.0),
             "tracking.front_thrust_gain": (-2.0, 2.0),
             "tracking.back_landing_speed": (0.05, 1.5),
             "tracking.front_landing_speed": (0.05, 1.5)}


def regularity_cost(result) -> float:
    s = result.summary
    duration = s["config"]["scenario"]["duration"]
    if s["status"] != "ok":
        return 10.0 + 10.0 * (1 - s["t_end_s"] / duration)
    late = [r for r in result.strides if r["t_start"] >= 3.0]
    if len(late) < 5:
        return 10.0
    v = np.array([r["mean_speed_mps"] for r in late])
    period = np.array([r["duration_s"] for r in late])
    command = late[0]["commanded_speed_mps"]
    # the speed's CV is taken against the command, and missing the command costs too:
    # a gait that stands or runs backwards is not a regular bound at that speed
    return float(v.std() / command + period.std() / period.mean()
                 + abs(v.mean() / command - 1))


OBJECTIVES = {  # name: (runs, cost of one run's result given its command)
    "settle": (RUNS, lambda r, _: settle_cost(r)),
    "regularity": (REGULARITY_RUNS, lambda r, _: regularity_cost(r)),
    "speed": (RUNS, cost_of),
}


def evaluate(args):
    from mjbound.sim.run import run  # here, not at the top: --help loads no mujoco

    base, values, objective = args if len(args) == 3 else (*args, "speed")
    runs, cost = OBJECTIVES[objective]
    costs = []
    for command, duration in runs:
        c = cfg.replace(base, {**values, "scenario.controller": "tracking",
                               "scenario.speed_command": command,
                               "scenario.duration": duration})
        costs.append(cost(run(c), command))
    return values, float(sum(costs)), costs


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--evals", type=int, default=300)
    p.add_argument("--seed", type=int, default=3)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--sigma", type=float, default=0.25)
    p.add_argument("--out", default="tune_tracking.json")
    p.add_argument("--start", metavar="JSON", help="start from this file's best_values")
    p.add_argument("--library", help="tracking.library of every run (default: builtin)")
    p.add_argument("--objective", choices=("speed", "regularity", "settle"), default="speed",
                   help="speed: RMS per-stride error; settle: strides until every later "
                        "one is within 10 %% of the command; regularity: "
                        "stride-to-stride variation")
    p.add_argument("--space", choices=("default", "placement", "hop", "all"), default="default",
                   help="placement: search the attitude foot-placement gains too")
    args = p.parse_args(argv)
    import cma  # after the parse: --help needs no optimiser

    base = cfg.RunConfig()
    if args.library:
        base = cfg.replace(base, {"tracking.library": args.library})
    if args.start:
        with open(args.start) as fh:
            base = cfg.replace(base, json.load(fh)["best_values"])
    default = REGULARITY_SPACE if args.objective == "regularity" else SPACE
    space = {"all": {**SPACE, **HOP_SPACE}, "hop": HOP_SPACE,
             "placement": PLACEMENT_SPACE}.get(args.space, default)
    names = list(space)
    lo = np.array([space[n][0] for n in names])
    hi = np.array([space[n][1] for n in names])
    x0 = np.array([(getattr(base.tracking, n.split(".")[1]) - l) / (h - l)
                   for n, l, h in zip(names, lo, hi)])
    es = cma.CMAEvolutionStrategy(x0, args.sigma, {"bounds": [0, 1], "seed": args.seed,
                                                   "verbose": -9})
    best = (np.inf, None, None)
    history = []
    t0 = time.time()
    command = "python scripts/tools/tune_tracking.py " + " ".join(
        sys.argv[1:] if argv is None else argv)
    with mp.get_context("spawn").Pool(args.workers) as pool:
        while es.countevals < args.evals:
            xs = es.ask()
            cands = [{n: float(l + x_i * (h - l)) for n, l, h, x_i in zip(names, lo, hi, x)}
                     for x in xs]
            results = pool.map(evaluate, [(base, c, args.objective) for c in cands])
            es.tell(xs, [r[1] for r in results])
            for values, total, costs in results:
                history.append({"values": values, "cost": total, "costs": costs})
                if total < best[0]:
                    best = (total, values, costs)
            print(f"{es.countevals:4d} evals {time.time() - t0:6.0f} s  best {best[0]:.3f} "
                  f"{[round(c, 3) for c in best[2]]}", file=sys.stderr, flush=True)
            with open(args.out, "w") as fh:
                json.dump({"command": command, "space": space, "objective": args.objective,
                           "runs": OBJECTIVES[args.objective][0], "settle_s": SETTLE_S,
                           "seed": args.seed, "evals": es.countevals, "best_cost": best[0],
                           "best_costs": best[2], "best_values": best[1],
                           "history": history}, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
