"""CMA-ES over the bound controller's searched fields for a regular bound at one
command: each generation is one batch of runs on the default floor, from the `bound`
scenario's start at the command's speed.

    python scripts/tools/search_bound.py --speed 1.0 [--generations 40] [--popsize 16]
        [--duration 10] [--seed 1] [--sigma 0.15] [--start FILE] [--speed-weight 3]
        [--robust] [--up-shove] [--slopes RAD] [--starts N] [--band-weight W]
        [--plain-weight W] [--cv-weight W] [--bound-weight W] [--travel-weight W] [--wide]
        [--from V0 ...] [--step-to V1 ...] [--report-groups G ...]
        [--in-schedule [--base-schedule FILE]]
        [--set FIELD=VALUE ...] [--nthread 2]
        --out docs/bound/search_1.0.json

Cost of a run: a fall costs 10 plus the seconds it missed; a full run cv-weight (1) ×
(stride period CV + stride speed CV) + speed-weight × |mean speed / command − 1| +
strike-weight (0.05) per swing strike and per stance knee command flipped between its
limits from one tick to the next (chatter, metrics/chatter.py) per cycle + bound-weight
(1) × the share of cycles that are not a true bound + double-stance-weight per unit of
double stance above 10 % of the time + travel-weight (0) if the lower link comes within
1 mm of its travel limit + band-weight × the share of counted strides (from the 8th;
after a shove, not the 6 that follow it) outside ±5 % of the command. `--starts N` adds
N random starts (forward speed 2/3 to 4/3 of the command, pitch rate -1 to 2 rad/s,
drawn with `--starts-seed`, 1 by default: the report's random starts, seed 0, stay
unseen by the search). `--from V0 ...` adds runs from those start speeds (0: a
standstill) to the command, their band counted from the 10th stride. `--step-to V1 ...` adds runs
at the command that step to V1 at STEP_TIME, their band held to each stride's logged
command, counted as the report's steps (from the 8th stride before the step and the 4th
after it). `--report-groups G ...` adds the report's runs of those groups (tracking,
ramp, standstill), priced as the report counts them (with `--in-schedule` they
cross the other points as the report's do). With
`--in-schedule` every run reads the builtin schedule with the candidate in place of its
point at the command and incline, so a run from another speed ramps through the other
points as a user's does (without it, the candidate's gains act at every speed). The
output's "values" are dotted config fields: `--config`-ready, and the form of the
packaged preset bound_gains.json.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

from mjbound.metrics import counted

#: searched field (bound.*) -> (low, high)
#: The torque clip the builtin schedule's sets were searched under (bound.hip_torque_limit,
#: bound.knee_torque_limit), a search's default.
LIMITS = {"bound.hip_torque_limit": 50.0, "bound.knee_torque_limit": 100.0}

BOX = {
    "touchdown_knee": (0.4, 1.5), "swing_knee": (1.2, 2.4), "swing_knee_kp": (100.0, 800.0),
    "stance_knee_kp": (200.0, 2000.0), "back_thrust": (0.0, 1.0), "front_thrust": (0.0, 1.0),
    "thrust_limit": (0.0, 1.2), "apex_gain": (0.0, 8.0), "apex_height": (0.5, 0.75),
    "speed_gain": (-0.1, 0.3), "pitch_kp": (-50.0, 150.0), "pitch_kd": (-10.0, 10.0),
    "back_sweep_torque": (-50.0, 20.0), "front_sweep_torque": (-50.0, 20.0),
    "retract_time": (0.0, 0.08), "swing_hip_kp": (50.0, 600.0),
    "touchdown_window": (0.05, 0.8), "min_swing": (0.0, 0.1),
    "sweep_speed_gain": (0.0, 100.0), "sweep_integral_gain": (0.0, 200.0),
}
#: `--wide`: the box widened where the 2.0 and 2.5 m/s sets sat at its edge (the
#: stance knee's stiffness, the apex gain, the sweep torques and speed feedback, a
#: straighter touchdown knee); each field's own range still holds (`mjbound fields`).
WIDE = {"touchdown_knee": (0.4, 2.0), "stance_knee_kp": (200.0, 4000.0),
        "apex_gain": (0.0, 16.0), "back_sweep_torque": (-100.0, 40.0),
        "front_sweep_torque": (-50.0, 60.0), "sweep_speed_gain": (0.0, 250.0),
        "sweep_integral_gain": (0.0, 400.0)}
#: `--step-to`: when the step runs' command steps (s), as the report's steps
STEP_TIME = 6.0
KEYS = ("status", "t_end_s", "mean_speed_mps", "stride_period_cv", "stride_speed_cv",
        "bound_cycle_fraction", "swing_strikes", "median_swing_clearance_m",
        "double_stance_fraction", "flight_fraction", "cycles")


def values_of(u: np.ndarray, box: dict = BOX) -> dict:
    lo = np.array([b[0] for b in box.values()])
    hi = np.array([b[1] for b in box.values()])
    return {f"bound.{k}": float(x) for k, x in zip(box, lo + np.clip(u, 0, 1) * (hi - lo))}


def point_of(values: dict, box: dict = BOX) -> np.ndarray:
    return np.array([np.clip((values[f"bound.{k}"] - lo) / (hi - lo), 0, 1)
                     for k, (lo, hi) in box.items()])


def start_config(speed: float, duration: float, incline: float = 0.0):
    """The search's run: the `bound` scenario (its start: the touchdown posture 1 cm up,
    no pitch rate) at a constant command and the command's speed."""
    from mjbound.config import RunConfig, replace
    from mjbound.config.scenarios import SCENARIOS
    return replace(RunConfig(), {**SCENARIOS["bound"],
                                 "scenario.speed_command": repr(float(speed)),
                                 "scenario.initial_speed": float(speed),
                                 "scenario.incline": incline,
                                 "scenario.duration": duration})


def cost(s: dict, command: float, duration: float, speed_weight: float,
         double_stance_weight: float, flips: int = 0, strike_weight: float = 0.05,
         bound_weight: float = 1.0, cv_weight: float = 1.0) -> float:
    if s["status"] != "ok":
        return 10.0 + (duration - s["t_end_s"])
    if s["cycles"] < 4 or s["stride_period_cv"] is None or s["stride_speed_cv"] is None:
        return 10.0
    return float(cv_weight * (s["stride_period_cv"] + s["stride_speed_cv"])
                 + speed_weight * abs(s["mean_speed_mps"] / command - 1)
                 + strike_weight * (s["swing_strikes"] + flips) / s["cycles"]
                 + bound_weight * (1 - s["bound_cycle_fraction"])
                 + double_stance_weight * max(0.0, s["double_stance_fraction"] - 0.1))


def band_miss(strides: list, command: float, shove_time: float | None, first: int = 8) -> float:
    """The share of counted strides (from the first-th; after a shove, not the 6 that
    follow it) outside ±5 % of the command (0 when none count)."""
    idx = counted.skipping(counted.from_nth(first), shove_time, 6)(strides)
    return float(np.mean(counted.outside(strides, idx, command))) if idx else 0.0


def step_miss(strides: list, at: float) -> float:
    """A step run's band: the share of strides the report counts for a step at `at` (from
    the 8th before it, and from the 4th after it) outside ±5 % of their logged command;
    1 when none count."""
    return report_miss(strides, counted.around_step(at), ramp=False)


def report_cases(group: str) -> list:
    """The report's runs of one group (`bound_report.cases`): (label, command, extra
    config values, picker, duration)."""
    import importlib.util

    path = os.path.join(os.path.dirname(__file__), "..", "docs", "bound_report.py")
    spec = importlib.util.spec_from_file_location("bound_report", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.cases(group)


def report_miss(strides: list, pick, ramp: bool) -> float:
    """A report run's band: the share of the strides `pick` counts outside ±5 % of their
    logged command (the ramp's: of the ramp at their mid-time); 1 when none count."""
    idx = pick(strides)
    want = counted.at_mid_time(strides, idx, counted.ramp_speed) if ramp else None
    return float(np.mean(counted.outside(strides, idx, want))) if idx else 1.0


def at_travel_end(r) -> bool:
    """The lower link came within 1 mm of its travel limit (the period-one row's test)."""
    low = min(r.log["back_spring_length"].min(), r.log["front_spring_length"].min())
    return bool(low < r.config.robot.lower_link_min_length + 0.001)


def random_starts(command: float, n: int, seed: int) -> list[dict]:
    """n starts about the command: speed 2/3 to 4/3 of it, pitch rate -1 to 2 rad/s."""
    rng = np.random.default_rng(seed)
    return [{"scenario.initial_speed": float(rng.uniform(2 / 3, 4 / 3) * command),
             "scenario.initial_pitch_rate": float(rng.uniform(-1.0, 2.0))} for _ in range(n)]


class CandidateSchedules:
    """Schedule files, one per candidate: the builtin schedule with the point at the
    search's speed and incline replaced (or added) by the candidate's values and the
    held fields the search holds (its --set, else the defaults), as the builder writes
    them. base: the schedule file the candidates go into (default: the builtin one)."""

    def __init__(self, speed: float, incline: float, fixed: list[str], base=None):
        import tempfile

        from mjbound.control.bound_schedule import BUILTIN, SEARCHED, held_fields
        from mjbound.errors import UsageError

        self.searched = [f"bound.{k}" for k in SEARCHED]
        self.held = held_fields(fixed, LIMITS)
        try:
            with open(base or BUILTIN) as fh:
                self.points = json.load(fh)["points"]
            # a schedule's points set the same fields: the candidate's
            fields = {*self.searched, *self.held}
            if any(set(p["values"]) != fields for p in self.points):
                raise ValueError("its points do not set the searched and held fields "
                                 "(bound_schedule.SCHEDULED)")
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise UsageError(f"--base-schedule {str(base or BUILTIN)!r}: {exc}") from None
        self.speed, self.incline = float(speed), float(incline)
        self._dir = tempfile.TemporaryDirectory(prefix="search_bound_")  # gone at exit
        self.count = 0

    def write(self, values: dict) -> str:
        point = {"speed": self.speed, **({"incline": self.incline} if self.incline else {}),
                 "values": {**{k: float(values[k]) for k in self.searched}, **self.held}}
        same = lambda p: (float(p["speed"]), float(p.get("incline", 0.0))) == (  # noqa: E731
            self.speed, self.incline)
        points = [p for p in self.points if not same(p)] + [point]
        self.count += 1
        path = os.path.join(self._dir.name, f"candidate_{self.count}.json")
        with open(path, "w") as fh:
            json.dump({"points": points}, fh)
        return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--speed", type=float, required=True, help="the command, m/s")
    ap.add_argument("--incline", type=float, default=0.0, help="ground slope, rad")
    ap.add_argument("--duration", type=float, default=10.0)
    ap.add_argument("--generations", type=int, default=40)
    ap.add_argument("--popsize", type=int, default=16)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--sigma", type=float, default=0.15)
    ap.add_argument("--start", help="a search file whose values are the start (default: "
                    "the packaged preset)")
    ap.add_argument("--speed-weight", type=float, default=3.0)
    ap.add_argument("--double-stance-weight", type=float, default=5.0)
    ap.add_argument("--strike-weight", type=float, default=0.05,
                    help="cost per swing strike (and knee limit flip) per cycle")
    ap.add_argument("--wide", action="store_true",
                    help="search the widened box (WIDE) instead of BOX's edges")
    ap.add_argument("--travel-weight", type=float, default=0.0,
                    help="cost of a run whose lower link comes within 1 mm of its travel "
                         "limit (the period-one row's criterion)")
    ap.add_argument("--cv-weight", type=float, default=1.0,
                    help="weight of the stride period and speed CVs")
    ap.add_argument("--bound-weight", type=float, default=1.0,
                    help="cost per unit share of cycles that are not a true bound")
    ap.add_argument("--set", action="append", default=[], metavar="FIELD=VALUE",
                    help="a config field held fixed through the search (repeatable)")
    ap.add_argument("--nthread", type=int, default=2)
    ap.add_argument("--robust", action="store_true",
                    help="cost each candidate over four runs: the plain one, forward shoves "
                         "of +0.5 and -0.5 m/s at 4 s, and a start at 1.2 x the command with "
                         "a 1.5 rad/s pitch rate (the mean of their costs, the plain run's "
                         "weighted by --plain-weight)")
    ap.add_argument("--up-shove", action="store_true",
                    help="also an upward shove of 0.3 m/s at 4 s")
    ap.add_argument("--slopes", type=float, default=0.0, metavar="RAD",
                    help="also runs on +RAD and -RAD slopes (the controller told the slope)")
    ap.add_argument("--starts", type=int, default=0,
                    help="also this many random starts, each run --start-duration s")
    ap.add_argument("--starts-seed", type=int, default=1)
    ap.add_argument("--start-duration", type=float, default=6.0)
    ap.add_argument("--from", dest="from_speeds", type=float, nargs="+", default=[],
                    metavar="V0", help="also runs from these start speeds (0: a standstill) "
                    "up or down the ramp to the command, each --duration s, their band "
                    "counted from the 10th stride (the report's standstill rows)")
    ap.add_argument("--step-to", type=float, nargs="+", default=[], metavar="V1",
                    help=f"also runs at the command that step to V1 at {STEP_TIME:g} s, "
                         "each --duration s, their band held to the logged command (the "
                         "report's steps)")
    ap.add_argument("--report-groups", nargs="+", default=[], metavar="GROUP",
                    choices=("tracking", "ramp", "standstill"),
                    help="add the report's runs of these groups "
                         "(scripts/docs/bound_report.py), each priced by its counted "
                         "strides outside ±5 %% as the report counts them")
    ap.add_argument("--in-schedule", action="store_true",
                    help="each candidate replaces (or adds) the builtin schedule's point at "
                         "--speed and --incline and every run reads that schedule, so a run "
                         "from another speed ramps through the other points' gains as a "
                         "user's run does")
    ap.add_argument("--base-schedule", metavar="FILE",
                    help="with --in-schedule: the schedule the candidates go into "
                         "(default: the builtin one)")
    ap.add_argument("--band-weight", type=float, default=0.0)
    ap.add_argument("--plain-weight", type=float, default=1.0,
                    help="the plain run's weight in a candidate's mean cost (the other "
                         "runs weigh 1 each)")
    ap.add_argument("--out", required=True, help="the search file to write")
    args = ap.parse_args()
    from mjbound.config.paths import check_output_file
    from mjbound.errors import UsageError
    try:
        check_output_file(args.out, "--out")  # refused before the search, not after it
        if args.base_schedule and not args.in_schedule:
            raise UsageError("--base-schedule needs --in-schedule")
        candidates = CandidateSchedules(args.speed, args.incline, args.set,
                                        args.base_schedule) if args.in_schedule else None
    except UsageError as err:
        print(err, file=sys.stderr)
        raise SystemExit(2) from None
    import cma  # after the parse: --help stays instant

    box = {**BOX, **WIDE} if args.wide else BOX

    from mjbound.config import apply_overrides, presets, replace
    from mjbound.metrics.chatter import limit_flips
    from mjbound.sim.batch import run_batch

    start = dict(presets.load("bound_gains")["values"])
    if args.start:
        with open(args.start) as fh:
            start.update(json.load(fh)["values"])
    # the searched fields act as they are: no schedule replaces them; the torque clip
    # is the schedule's sets' unless --set raises it
    base = apply_overrides(replace(start_config(args.speed, args.duration, args.incline),
                                   {"bound.schedule": "none", **LIMITS}), args.set)
    variants = [{}]
    if args.robust:
        variants += [{"scenario.push_time": 4.0, "scenario.push_speed": 0.5},
                     {"scenario.push_time": 4.0, "scenario.push_speed": -0.5},
                     {"scenario.initial_speed": 1.2 * args.speed,
                      "scenario.initial_pitch_rate": 1.5}]
    if args.up_shove:
        variants.append({"scenario.push_time": 4.0, "scenario.push_vertical_speed": 0.3})
    if args.slopes:
        variants += [{"scenario.incline": args.slopes}, {"scenario.incline": -args.slopes}]
    variants += [{**draw, "scenario.duration": args.start_duration}
                 for draw in random_starts(args.speed, args.starts, args.starts_seed)]
    # each run's band as the report counts its kind (a shove's from the 6th after it,
    # an arrival's from the 10th stride, a step's held to the logged command) and
    # whether its speed and CVs are priced (a step run's span two commands)
    scored = [(lambda st, t=w.get("scenario.push_time"): band_miss(st, args.speed, t), True)
              for w in variants]
    variants += [{"scenario.initial_speed": v0} for v0 in args.from_speeds]
    scored += [(lambda st: band_miss(st, args.speed, None, 10), True)] * len(args.from_speeds)
    variants += [{"scenario.speed_command": f"{args.speed!r}@0,{v1!r}@{STEP_TIME!r}"}
                 for v1 in args.step_to]
    scored += [(lambda st: step_miss(st, STEP_TIME), False)] * len(args.step_to)
    for group in args.report_groups:
        for _, command, extra, pick, duration in report_cases(group):
            variants.append({"scenario.speed_command": command,
                             "scenario.duration": duration, **extra})
            scored.append((lambda st, pick=pick, ramp=group == "ramp":
                           report_miss(st, pick, ramp), False))

    es = cma.CMAEvolutionStrategy(point_of(start, box), args.sigma,
                                  {"popsize": args.popsize, "seed": args.seed,
                                   "bounds": [0, 1], "verbose": -9})
    best, history, t0 = (np.inf, None, None), [], time.time()
    for g in range(args.generations):
        us = es.ask()
        vals = [dict(start, **values_of(np.asarray(u), box)) for u in us]
        runs = [{**v, "bound.schedule": candidates.write(v)} if candidates else v
                for v in vals]
        res = run_batch([replace(base, {**v, **w}) for v in runs for w in variants],
                        nthread=args.nthread)
        each = np.array([
            cost(r.summary, args.speed, r.config.scenario.duration,
                 args.speed_weight if priced else 0.0, args.double_stance_weight,
                 limit_flips(r.log), args.strike_weight, args.bound_weight,
                 args.cv_weight if priced else 0.0)
            + args.band_weight * band(r.strides) + args.travel_weight * at_travel_end(r)
            for r, (band, priced) in zip(res, scored * len(vals))])
        weights = np.r_[args.plain_weight, np.ones(len(variants) - 1)]
        cs = list(each.reshape(len(vals), len(variants)) @ weights / weights.sum())
        res = res[::len(variants)]  # the plain runs: the summary kept for the best
        es.tell(us, cs)
        k = int(np.argmin(cs))
        if cs[k] < best[0]:
            best = (cs[k], vals[k], {key: res[k].summary[key] for key in KEYS})
        history.append(float(min(cs)))
        print(f"generation {g + 1:3d}  best {min(cs):7.3f}  overall {best[0]:7.3f}  "
              f"({time.time() - t0:4.0f} s)", flush=True)
    out = {"command": " ".join(["python scripts/tools/search_bound.py"] + sys.argv[1:]),
           "speed": args.speed, "incline": args.incline, "duration_s": args.duration,
           "fixed": args.set,
           "best_cost": best[0], "values": best[1], "best_summary": best[2],
           "generation_best": history}
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump(out, fh, indent=1)
        fh.write("\n")
    print(json.dumps(best[2]))


if __name__ == "__main__":
    main()
