"""Physics steps per second: mjbound's loop (controller, phase detector, logging)
against bare mujoco.mj_step on the same compiled model, side by side in one run: the
paper's open loop (200 Hz ticks), the bound controller (the `bound` scenario, 2 kHz
ticks, its PDs in Python, each switch dated within its tick; a single run ticks in
Python numbers, `control.bound_one`), and the paper's open loop at the bound's tick,
2 kHz: its controller a few numpy operations a tick on arrays of one simulation, which
on two legs cost more than the bound's Python numbers.

    python benchmarks/bench_step.py [--seconds 10] [--repeat 3]
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from mjbound.config import RunConfig, load, replace
from mjbound.config.scenarios import SCENARIOS
from mjbound.robot.model import initial_state
from mjbound.sim.loop import SingleBackend, run_loop
from mjbound.sim.setup import prepare


def bare(model: mujoco.MjModel, config: RunConfig, nsteps: int) -> float:
    """Seconds for nsteps of mj_step, in control-period chunks like the loop, no Python work."""
    data = mujoco.MjData(model)
    qpos, qvel = initial_state(model, config)
    data.qpos[:], data.qvel[:] = qpos, qvel
    sub = config.substeps
    t0 = time.perf_counter()
    for _ in range(nsteps // sub):
        mujoco.mj_step(model, data, sub)
    return time.perf_counter() - t0


def ours(model: mujoco.MjModel, config: RunConfig) -> tuple[float, int]:
    t0 = time.perf_counter()
    _, outcome = run_loop([config], SingleBackend(model), model)
    return time.perf_counter() - t0, int(outcome.sim_steps[0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per run")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--config", help="a config file (default: the paper's open-loop gait)")
    args = ap.parse_args()
    base = load(args.config) if args.config else RunConfig()
    cases = (("open loop", replace(base, {"scenario.duration": args.seconds})),
             ("bound controller", replace(RunConfig(), {**SCENARIOS["bound"],
                                                        "scenario.duration": args.seconds})),
             ("open loop at 2 kHz (array code at the bound's tick)", replace(
                 base, {"solver.control_period": 0.0005, "scenario.duration": args.seconds})))
    for label, config in cases:
        config, model = prepare(config)
        rows = []
        for _ in range(args.repeat):
            t_ours, steps = ours(model, config)
            t_bare = bare(model, config, steps)
            rows.append((steps / t_ours, steps / t_bare))
        ours_sps, bare_sps = np.median(np.array(rows), axis=0)
        print(f"{label}: {model.nq} qpos, timestep {model.opt.timestep * 1e3:g} ms, control "
              f"every {config.substeps} steps; {steps} steps ({steps * model.opt.timestep:g} s) "
              f"simulated, median of {args.repeat}")
        print(f"  {'bare mj_step':28s} {bare_sps:12,.0f} steps/s")
        print(f"  {'mjbound run loop':28s} {ours_sps:12,.0f} steps/s")
        print(f"  {'ratio (ours / bare)':28s} {ours_sps / bare_sps:12.2f}")
        print(f"  {'real-time factor (ours)':28s} {ours_sps * model.opt.timestep:12.1f} x")

if __name__ == "__main__":
    main()
