"""Search for the gait parameters the paper leaves open (touchdown posture, swing,
servo, free leg length, start), aiming at the paper's open-loop result.

Table 2 and the paper's torques and lift-off angles stay fixed: only the fields in
`SPACE` move. The search is coarse to fine: round 0 samples the whole box uniformly;
each later round samples a box around the best candidate so far, half as wide.
Candidates run in parallel processes. Everything is seeded, so a search reruns
exactly (`mjbound search-gait --seed S`).

`method="cma"` (needs the optional `cma` package, `pip install "mjbound[search]"`)
runs CMA-ES instead, in coordinates scaled to the box, from base's values; it is the
better refiner on this rugged landscape.

The score (lower is better) of a run is infinite unless it survives the whole
duration, and otherwise

    |v - 1.5| / 1.5  +  6 max(0, double_stance - 0.08)  +  2 (1 - bound_fraction)
    +  0.1 |f - 1.6| / 1.6  +  cv

with v the mean speed (m/s), f the stride frequency (Hz, the paper's 16 cycles in
10 s) and bound_fraction the share of cycles with both a back-only and a front-only
stance, and cv the coefficient of variation of the stride period over the second half
of the run (0 for a period-one gait; large for a chaotic one).
"""

from __future__ import annotations

import json
import multiprocessing as mp
import os
from pathlib import Path
from typing import Callable

import numpy as np

from .. import config as cfg
from ..errors import ignore_interrupts
from ..sim.batch import run_batch
from ..sim.run import run
from .spaces import SPACE, SPACES

#: Each candidate also runs from these perturbed starts; its score is the worst one,
#: so that the search prefers an attracting gait to a lucky chaotic survivor.
PERTURBATIONS = ({}, {"scenario.initial_speed": 1.2, "scenario.initial_pitch_rate": 0.5},
                 {"scenario.initial_speed": 1.8, "scenario.initial_pitch_rate": 0.0})
TARGET_SPEED = 1.5  # m/s, paper: "average velocity around 1.5 m/s"
TARGET_FREQUENCY = 1.6  # Hz, paper: 16 cycles in 10 s
MAX_DOUBLE_STANCE = 0.08  # share of time, a margin below the target's 10 %
MIN_CLEARANCE = 0.02  # m, the swing clearance aimed at (the worse leg's median)


def score(summary: dict, periods: np.ndarray, target_speed: float = TARGET_SPEED,
          target_frequency: float = TARGET_FREQUENCY, *, double_stance_weight: float = 6.0,
          bound_weight: float = 2.0, strike_weight: float = 0.0,
          clearance_weight: float = 0.0) -> float:
    """Lower is better; inf for a run that did not last its whole duration.

    strike_weight: per swing strike per cycle; clearance_weight: per share of
    MIN_CLEARANCE that the worse leg's median swing clearance falls short by.

    Args:
      summary: the run's summary.
      periods: (cycles,) s, the stride periods in order.
    """
    if summary["status"] != "ok" or summary["cycles"] < 4:
        return float("inf")
    late = periods[len(periods) // 2:]
    return (float(late.std() / late.mean())
            + abs(summary["mean_speed_mps"] - target_speed) / target_speed
            + double_stance_weight * max(0.0, summary["double_stance_fraction"]
                                         - MAX_DOUBLE_STANCE)
            + bound_weight * (1 - summary["bound_cycle_fraction"])
            + 0.1 * abs(summary["stride_frequency_hz"] - target_frequency) / target_frequency
            + strike_weight * summary["swing_strikes"] / summary["cycles"]
            + clearance_weight * max(0.0, MIN_CLEARANCE - (summary["median_swing_clearance_m"]
                                                           or 0.0)) / MIN_CLEARANCE)


def _evaluate(args: tuple) -> tuple[dict[str, float], float, dict]:
    """(values, worst score over PERTURBATIONS, summary of the unperturbed run).

    args: (base, values) or (base, values, target_speed).
    """
    base, values, target = (*args, TARGET_SPEED) if len(args) == 2 else args
    worst, first = -1.0, None
    for extra in PERTURBATIONS:
        result = run(cfg.replace(base, {**values, **extra}))
        periods = np.array([r["duration_s"] for r in result.strides])
        worst = max(worst, score(result.summary, periods, target))
        if first is None:
            first = result.summary
            first.pop("config")
        if not np.isfinite(worst):
            break
    return values, worst, first


def evaluate_batch(base: cfg.RunConfig, candidates: list[dict[str, float]], *,
                   target_speed: float = TARGET_SPEED,
                   target_frequency: float = TARGET_FREQUENCY,
                   nthread: int = 0, weights: dict | None = None
                   ) -> list[tuple[dict[str, float], float, dict]]:
    """Like `_evaluate` for many candidates at once: every candidate from every start
    of PERTURBATIONS in one `mujoco.batch` run. Same (values, worst score, summary)."""
    configs = [cfg.replace(base, {**v, **extra}) for v in candidates for extra in PERTURBATIONS]
    results = run_batch(configs, nthread=nthread)
    out = []
    k = len(PERTURBATIONS)
    for i, values in enumerate(candidates):
        mine = results[i * k:(i + 1) * k]
        worst = max(score(r.summary, np.array([row["duration_s"] for row in r.strides]),
                          target_speed, target_frequency, **(weights or {})) for r in mine)
        first = {key: v for key, v in mine[0].summary.items() if key != "config"}
        out.append((values, worst, first))
    return out


def calibrate(base: cfg.RunConfig, *, target_speed: float = TARGET_SPEED,
              target_cycles: float = 16.0, space: str = "full", samples: int = 16,
              rounds: int = 20, seed: int = 0, sigma: float = 0.15, nthread: int = 0,
              double_stance_weight: float = 6.0, bound_weight: float = 2.0,
              strike_weight: float = 1.0, clearance_weight: float = 1.0,
              progress: Callable[[float], None] | None = None) -> dict:
    """CMA-ES (the `cma` package) over a space, each generation one batch: fits the
    paper's free parameters to a mean speed and a cycle count over base's duration."""
    _check_targets(space, target_speed)
    if not 1 <= target_cycles <= 1000:
        raise cfg.ConfigError(f"--target-cycles {target_cycles!r} is out of range: valid is "
                              "[1, 1000]")
    if samples < 2 or rounds < 1:
        raise cfg.ConfigError(f"--samples {samples} must be >= 2 and --rounds {rounds} >= 1")
    es, x0, to_values = _cma_start(base, SPACES[space], sigma=sigma, samples=samples,
                                   seed=seed, command="calibrate")
    frequency = target_cycles / base.scenario.duration
    kw = dict(target_speed=target_speed, target_frequency=frequency, nthread=nthread,
              weights={"double_stance_weight": double_stance_weight,
                       "bound_weight": bound_weight, "strike_weight": strike_weight,
                       "clearance_weight": clearance_weight})
    best = evaluate_batch(base, [to_values(x0)], **kw)[0]
    best = (best[1], best[0], best[2])
    history, evaluated, survived = [], 1, int(best[2]["status"] == "ok")
    for r in range(rounds):
        asked = es.ask()
        results = evaluate_batch(base, [to_values(u) for u in asked], **kw)
        scores = []
        for values, s, summary in results:
            evaluated += 1
            survived += summary["status"] == "ok"
            scores.append(s if np.isfinite(s) else 1e3)
            if s < best[0]:
                best = (s, values, summary)
        es.tell(asked, scores)
        history.append(best[0])
        if progress is not None:
            progress((r + 1) / rounds)
    report = _report(base, best, evaluated, survived, history, seed, "cma-batch")
    report.update(target_speed=target_speed, target_cycles=target_cycles, space=space,
                  double_stance_weight=double_stance_weight, bound_weight=bound_weight,
                  strike_weight=strike_weight, clearance_weight=clearance_weight)
    return report


def _sample(rng: np.random.Generator, centre: dict[str, float] | None, width: float,
            n: int) -> list[dict[str, float]]:
    out = []
    for _ in range(n):
        values = {}
        for name, (lo, hi) in SPACE.items():
            if centre is None:
                values[name] = float(rng.uniform(lo, hi))
            else:
                half = 0.5 * width * (hi - lo)
                values[name] = float(np.clip(rng.uniform(centre[name] - half,
                                                         centre[name] + half), lo, hi))
        out.append(values)
    return out


def search(base: cfg.RunConfig, *, samples: int = 96, rounds: int = 3, seed: int = 0,
           workers: int = 0, refine: bool = False,
           progress: Callable[[float], None] | None = None) -> dict:
    """Coarse-to-fine random search over SPACE.

    With refine, the search starts from base's own values (a box half as wide as
    SPACE around them) instead of sampling the whole box first.

    Returns:
      {"best_values", "best_score", "best_summary", "best_config", "evaluated",
       "survived", "rounds": [per-round best scores]}.
    """
    if samples < 1 or rounds < 1:
        raise cfg.ConfigError(f"--samples {samples} and --rounds {rounds} must be at least 1")
    rng = np.random.default_rng(seed)
    workers = workers or os.cpu_count() or 1
    best: tuple[float, dict, dict] | None = None
    if refine:
        start = {name: float(getattr(getattr(base, name.split(".")[0]), name.split(".")[1]))
                 for name in SPACE}
        best = (float("inf"), start, {})
    history, evaluated, survived = [], 0, 0
    total = samples * rounds
    ctx = mp.get_context("spawn")  # a clean interpreter: no inherited MuJoCo state
    with ctx.Pool(workers, initializer=ignore_interrupts) as pool:
        for r in range(rounds):
            centre = None if best is None else best[1]
            width = 1.0 if centre is None else 0.5 ** (r + refine)
            candidates = _sample(rng, centre, width, samples)
            if centre is not None:
                candidates[0] = dict(centre)  # re-scored: the search never loses its best
            for values, s, summary in pool.imap(_evaluate, [(base, v) for v in candidates]):
                evaluated += 1
                survived += summary["status"] == "ok"
                if best is None or s < best[0]:
                    best = (s, values, summary)
                if progress is not None:
                    progress(evaluated / total)
            history.append(best[0])
    return _report(base, best, evaluated, survived, history, seed, "grid")


def _report(base, best, evaluated, survived, history, seed, method) -> dict:
    s, values, summary = best
    return {"best_values": values, "best_score": s, "best_summary": summary,
            "best_config": cfg.replace(base, values).to_dict(), "evaluated": evaluated,
            "survived": survived, "rounds": history, "seed": seed, "method": method}


def _check_targets(space: str, target_speed: float) -> None:
    if space not in SPACES:
        raise cfg.ConfigError(f"--space {space!r} is not valid: choose one of {', '.join(SPACES)}")
    if not 0.1 <= target_speed <= 5.0:
        raise cfg.ConfigError(f"--target-speed {target_speed!r} is out of range: valid is "
                              "[0.1, 5.0] m/s")


def _cma_start(base: cfg.RunConfig, box: dict[str, tuple[float, float]], *, sigma: float,
               samples: int, seed: int, command: str):
    """CMA-ES in coordinates scaled to the box, started from base's values.

    Returns (strategy, x0 in [0, 1] per field, a function from scaled coordinates to
    field values).
    """
    try:  # an optional extra: only the CMA-ES searches need it
        import cma
    except ImportError:
        raise cfg.ConfigError(f"{command} needs the cma package: "
                              "pip install 'mjbound[search]'") from None
    names = list(box)
    lo = np.array([box[n][0] for n in names])
    hi = np.array([box[n][1] for n in names])
    x0 = np.array([float(getattr(getattr(base, n.split(".")[0]), n.split(".")[1])) for n in names])
    x0 = np.clip((x0 - lo) / (hi - lo), 0.0, 1.0)
    es = cma.CMAEvolutionStrategy(x0, sigma, {"popsize": samples, "seed": seed + 1,
                                              "bounds": [0.0, 1.0], "verbose": -9})

    def to_values(u) -> dict[str, float]:
        return {n: float(v) for n, v in zip(names, lo + np.asarray(u) * (hi - lo))}

    return es, x0, to_values


def cma_search(base: cfg.RunConfig, *, samples: int = 16, rounds: int = 20, seed: int = 0,
               workers: int = 0, sigma: float = 0.15, target_speed: float = TARGET_SPEED,
               space: str = "full", progress: Callable[[float], None] | None = None) -> dict:
    """CMA-ES over a space (SPACES[space], scaled to [0, 1] per field) from base's values.

    samples is the population size, rounds the number of generations, target_speed
    the mean speed the score aims at. Same return value as `search`.
    """
    _check_targets(space, target_speed)
    es, x0, to_values = _cma_start(base, SPACES[space], sigma=sigma, samples=samples,
                                   seed=seed, command="--method cma")
    history, evaluated, survived = [], 1, 0
    ctx = mp.get_context("spawn")
    with ctx.Pool(workers or os.cpu_count() or 1, initializer=ignore_interrupts) as pool:
        # The start is scored first, so the result is never worse than it.
        best = pool.apply(_evaluate, ((base, to_values(x0), target_speed),))
        best = (best[1], best[0], best[2])
        survived += best[2]["status"] == "ok"
        for r in range(rounds):
            asked = es.ask()
            scores = []
            jobs = [(base, to_values(u), target_speed) for u in asked]
            for values, s, summary in pool.imap(_evaluate, jobs):
                evaluated += 1
                survived += summary["status"] == "ok"
                scores.append(s if np.isfinite(s) else 1e3)
                if s < best[0]:
                    best = (s, values, summary)
                if progress is not None:
                    progress(evaluated / (samples * rounds))
            es.tell(asked, scores)
            history.append(best[0])
    report = _report(base, best, evaluated, survived, history, seed, "cma")
    report.update(target_speed=target_speed, space=space)
    return report


def _write_json(path: str | Path, data) -> Path:
    """Write JSON to path through a temporary sibling, so no half-written file stays."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.partial")
    tmp.write_text(json.dumps(data, indent=2) + "\n")
    tmp.replace(path)
    return path


def write_best_config(report: dict, path: str | Path) -> Path:
    """A search's best config as a file for `mjbound run --config`."""
    return _write_json(path, report["best_config"])


def write_calibration(report: dict, path: str | Path) -> Path:
    """A calibration's best config plus the calibration itself, for `--config`."""
    return _write_json(path, {"config": report["best_config"],
                              "calibration": {k: v for k, v in report.items()
                                              if k != "best_config"}})
