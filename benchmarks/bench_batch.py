"""Batch throughput, side by side in one run: mjbound's batch engine (controller,
phase detection, logging, reductions) on 2 and 1 threads, bare `mujoco.rollout` of
the same models and step count replaying our runs' recorded controls from their
starts (the same trajectories), and the same configurations one by one through
`mjbound run`'s code path; then the bound controller (2 kHz ticks) in a batch, each
member compiled whole on a thread, against bare rollout of its runs.

    python benchmarks/bench_batch.py [--nsim 64] [--seconds 2] [--pairs 3]
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np
from mujoco import rollout

from mjbound.sim.batch import run_batch
from mjbound.config import RunConfig, replace
from mjbound.control.bound import CONTROL_PERIOD
from mjbound.robot.model import INTEGRATION_STATE, build_model, initial_state
from mjbound.sim.run import run


def configs(nsim: int, seconds: float) -> list[RunConfig]:
    springs = np.linspace(3000.0, 4200.0, nsim)
    return [replace(RunConfig(), {"scenario.duration": seconds, "robot.spring_k": float(k)})
            for k in springs]


def bound_configs(nsim: int, seconds: float) -> list[RunConfig]:
    """The `bound` scenario at commands spread over 0.5-1.5 m/s, each from its speed."""
    from mjbound.config.scenarios import SCENARIOS
    return [replace(RunConfig(), {**SCENARIOS["bound"], "scenario.duration": seconds,
                                  "scenario.speed_command": repr(float(v)),
                                  "scenario.initial_speed": float(v)})
            for v in np.linspace(0.5, 1.5, nsim)]


def bare_rollout(cs: list[RunConfig], nthread: int, runs=None) -> tuple[float, int]:
    """Bare `mujoco.rollout` of the configs' models for their duration, from their
    starts with zero controls; given our runs of them, from each run's first recorded
    state with its recorded controls, each held for its tick's steps (the same
    trajectory: `same_trajectory` counts the runs it ends on)."""
    models = [build_model(c) for c in cs]
    nstep = int(round(cs[0].scenario.duration / cs[0].solver.timestep))
    datas = [mujoco.MjData(models[0]) for _ in range(nthread)]
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    states, warm, controls = [], [], np.zeros((len(cs), 1, models[0].nu))
    for k, (m, c) in enumerate(zip(models, cs)):
        d = mujoco.MjData(m)
        if runs is None:
            d.qpos[:], d.qvel[:] = initial_state(m, c)
        else:
            mujoco.mj_setState(m, d, runs[k].log["state"][0], INTEGRATION_STATE)
        state = np.empty(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, state, spec)
        states.append(state)
        warm.append(d.qacc_warmstart.copy())
    if runs is not None:
        sub = runs[0].config.substeps
        # a run that fell holds its last controls to the end
        controls = np.array([np.repeat(np.pad(r.log["ctrl"][:nstep // sub],
                                              ((0, max(0, nstep // sub - len(r.log["ctrl"]))),
                                               (0, 0)), mode="edge"), sub, axis=0)
                             for r in runs])
    states = np.array(states)
    out = np.empty((len(cs), nstep, states.shape[1]))
    t0 = time.perf_counter()
    rollout.rollout(models, datas, states, controls, nstep=nstep, state=out,
                    initial_warmstart=np.array(warm))
    seconds = time.perf_counter() - t0
    global same_trajectory
    if runs is not None:
        qpos = slice(1, 1 + models[0].nq)
        same_trajectory = sum(np.array_equal(out[k, -1, qpos], r.log["qpos"][-1])
                              for k, r in enumerate(runs))
    return seconds, nstep * len(cs)


same_trajectory = 0


def ours(cs, nthread: int) -> tuple[float, int]:
    t0 = time.perf_counter()
    results = run_batch(cs, nthread=nthread)
    return time.perf_counter() - t0, sum(r.summary["sim_steps"] for r in results)


def one_by_one(cs) -> tuple[float, int]:
    t0 = time.perf_counter()
    steps = sum(run(c).summary["sim_steps"] for c in cs)
    return time.perf_counter() - t0, steps


def report(rows) -> None:
    """One line per (name, seconds, steps) row, its ratio to the first (bare) row's."""
    bare = rows[0][2] / rows[0][1]
    for name, seconds, steps in rows:
        sps = steps / seconds
        print(f"{name:34s} {sps:12,.0f} steps/s  ({seconds:6.2f} s)  ratio to bare "
              f"{sps / bare:5.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nsim", type=int, default=64)
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--pairs", type=int, default=3, help="bound: bare and ours, this many times")
    args = ap.parse_args()
    cs = configs(args.nsim, args.seconds)
    runs = run_batch(cs, nthread=2)  # the controls bare rollout replays
    rows = [("bare mujoco.rollout, 2 threads", *bare_rollout(cs, 2, runs)),
            ("mjbound batch, 2 threads", *ours(cs, 2)),
            ("mjbound batch, 1 thread", *ours(cs, 1)),
            ("mjbound run, one by one", *one_by_one(cs))]
    print(f"{args.nsim} simulations x {args.seconds:g} s of the default gait (spring_k "
          f"3000-4200 N/m), {cs[0].solver.timestep * 1e3:g} ms steps")
    report(rows)
    print(f"{'2 threads / 1 thread':34s} {rows[1][2] / rows[1][1] / (rows[2][2] / rows[2][1]):12.2f}")
    print(f"{'bare on the same trajectory':34s} {same_trajectory:8d} of {len(cs)} runs")
    bound = bound_configs(args.nsim, args.seconds)
    print(f"{args.nsim} simulations x {args.seconds:g} s of the bound controller (commands "
          f"0.5-1.5 m/s), control every {CONTROL_PERIOD * 1e3:g} ms; {args.pairs} pairs "
          "timed in turn (the host's speed drifts between runs)")
    ratios = []
    runs = run_batch(bound, nthread=2)  # the controls bare rollout replays
    for k in range(args.pairs):
        rows = [("bare mujoco.rollout, 2 threads", *bare_rollout(bound, 2, runs)),
                ("mjbound batch, bound, 2 threads", *ours(bound, 2))]
        report(rows)
        ratios.append((rows[1][2] / rows[1][1]) / (rows[0][2] / rows[0][1]))
    print(f"{'median ratio of the pairs':34s} {np.median(ratios):12.2f}   (each: "
          + ", ".join(f"{r:.2f}" for r in ratios) + ")")
    print(f"{'bare on the same trajectory':34s} {same_trajectory:8d} of {len(bound)} runs")

if __name__ == "__main__":
    main()
