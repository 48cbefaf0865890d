"""Physics steps per second: mjbound's loop (controller, phase detector, logging)
against bare mujoco.mj_step on the same compiled model, side by side in one run: the
paper's open loop (200 Hz ticks), the bound controller (the `bound` scenario, 2 kHz
ticks, its laws compiled, `control.bound_tick`), and the paper's open loop at the
bound's tick, 2 kHz: its controller a few numpy operations a tick on arrays of one
simulation.

    python benchmarks/bench_step.py [--seconds 10] [--chunk 0.1]

A host's own speed drifts by tens of percent within seconds, more than the ratio's
own changes: the two are timed in alternating chunks (`--chunk` simulated seconds of
the loop, then the same ticks bare: from the loop's state at the chunk's start, with
its recorded controls, so that both step the same trajectory), and the ratio is the
median of the chunks' ratios, with its quartiles.
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

from mjbound.config import RunConfig, load, replace
from mjbound.config.scenarios import SCENARIOS
from mjbound.robot.model import INTEGRATION_STATE
from mjbound.sim.loop import Loop, SingleBackend
from mjbound.sim.setup import prepare


def interleaved(model: mujoco.MjModel, config: RunConfig, chunk: float) -> np.ndarray:
    """(rounds, 3) per round: seconds per physics step of the loop and of bare mj_step,
    and whether bare stepping ended where the loop did. Each round is a chunk of the
    run (the loop ticking, recording, sensing, as `mjbound run` does: `Loop.advance`),
    then the same ticks bare: from the loop's recorded state at the chunk's start, each
    tick's recorded controls written and `mj_step` called for the tick's steps, on an
    MjData of its own: the same trajectory, the same contacts."""
    loop = Loop([config], SingleBackend(model), model)
    data = mujoco.MjData(model)
    sub = config.substeps
    ticks = max(1, int(round(chunk / config.solver.control_period)))
    rows = []
    for _ in range(loop.nticks // ticks):
        k0 = loop.k
        t0 = time.perf_counter()
        if not loop.advance(ticks):
            return np.array(rows)
        t1 = time.perf_counter()
        rec = loop.rec
        controls = rec.ctrl[k0:k0 + ticks, 0].copy()
        mujoco.mj_setState(model, data, rec.state[k0, 0], INTEGRATION_STATE)
        t2 = time.perf_counter()
        for u in controls:
            data.ctrl[:] = u
            mujoco.mj_step(model, data, sub)
        t3 = time.perf_counter()
        same = np.array_equal(data.qpos, loop.backend.data.qpos)
        rows.append(((t1 - t0) / (ticks * sub), (t3 - t2) / (ticks * sub), same))
    return np.array(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=10.0, help="simulated seconds per case")
    ap.add_argument("--chunk", type=float, default=0.1,
                    help="simulated seconds of each alternating chunk")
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
        interleaved(model, replace(config, {"scenario.duration": 0.05}), 0.01)  # warm up
        rows = interleaved(model, config, args.chunk)
        ratio = rows[:, 1] / rows[:, 0]
        q1, median, q3 = np.percentile(ratio, [25, 50, 75])
        ours_sps, bare_sps = 1 / np.median(rows[:, 0]), 1 / np.median(rows[:, 1])
        print(f"{label}: {model.nq} qpos, timestep {model.opt.timestep * 1e3:g} ms, control "
              f"every {config.substeps} steps; {len(rows)} alternating chunks of "
              f"{args.chunk:g} s")
        print(f"  {'bare mj_step':28s} {bare_sps:12,.0f} steps/s (median chunk)")
        print(f"  {'mjbound run loop':28s} {ours_sps:12,.0f} steps/s (median chunk)")
        print(f"  {'ratio (ours / bare)':28s} {median:12.2f}   quartiles {q1:.2f}-{q3:.2f}")
        print(f"  {'real-time factor (ours)':28s} {ours_sps * model.opt.timestep:12.1f} x")
        print(f"  {'bare on the same trajectory':28s} {int(rows[:, 2].sum()):8d} of {len(rows)} chunks")


if __name__ == "__main__":
    main()
