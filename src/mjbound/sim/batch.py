"""Many simulations at once on `mujoco.batch.Batch`: the same loop, controller and
reductions as a single run, over an (nsim, ...) backend stepped on native threads.

Each simulation runs on the model its own config builds (`Batch.set_models`), so a
batch member is exactly the `mjbound run` of its config: same model, same initial
state, same controller arithmetic (the controller is array code over the batch
axis), and MuJoCo's batch is bit-identical to one MjData per simulation at any thread
count. A simulation that MuJoCo raises on is marked diverged and stepped no more;
the others carry on.
"""

from __future__ import annotations

import os
import time as _time
from typing import Callable, Sequence

import mujoco
import numpy as np
from mujoco.batch import Batch, SimulationError

from ..config import RunConfig
from ..control.bound import BoundController
from ..robot.model import build_model
from ..robot.mujoco_c import functions
from .loop import DIVERGENCE_WARNINGS, Loop, SingleBackend
from .run import RunResult, reduce_run
from .setup import ControllerSpec, configure, controller_class

#: Simulations whose clocks (duration, solver) or controller kinds differ run in
#: separate batches.
GroupKey = tuple


class BatchBackend:
    """A `mujoco.batch.Batch` seen by the loop: live (nsim, ...) state arrays."""

    def __init__(self, models: Sequence[mujoco.MjModel], nthread: int = 0):
        self.models = list(models)
        self.nsim = len(self.models)
        self.batch = Batch(self.models[0], self.nsim, nthread)
        self.batch.set_models(self.models)
        b = self.batch
        self._time, self._qpos, self._qvel = b.bind("time"), b.bind("qpos"), b.bind("qvel")
        self._ctrl, self._sensordata = b.bind("ctrl"), b.bind("sensordata")
        self.raised = np.zeros(self.nsim, bool)  # MuJoCo raised: stop stepping it
        self._sensed: np.ndarray | None = None  # sensordata at each step of a tick
        self.messages = [""] * self.nsim

    def reset(self, qpos: np.ndarray, qvel: np.ndarray) -> None:
        self.batch.reset(stage=mujoco.mjtStage.mjSTAGE_NONE)
        self._qpos[:] = qpos
        self._qvel[:] = qvel
        self.raised[:] = False
        self.batch.forward()

    def reset_some(self, ids: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Reset the simulations ids to (len(ids), nq) qpos, qvel; the others untouched."""
        if len(ids) == 0:
            return
        self.batch.reset(ids, stage=mujoco.mjtStage.mjSTAGE_NONE)
        self._qpos[ids] = qpos
        self._qvel[ids] = qvel
        self.raised[ids] = False
        for i in ids:
            self.messages[i] = ""
        self.batch.forward(ids)

    @property
    def time(self) -> np.ndarray:
        return self._time

    @property
    def qpos(self) -> np.ndarray:
        return self._qpos

    @property
    def qvel(self) -> np.ndarray:
        return self._qvel

    @property
    def ctrl(self) -> np.ndarray:
        return self._ctrl

    @property
    def sensordata(self) -> np.ndarray:
        return self._sensordata

    def integration_state(self) -> np.ndarray:
        return self.batch.state  # the batch's rows are mjSTATE_INTEGRATION states

    def diverged_by_warning(self) -> np.ndarray:
        return self.batch.warning[:, DIVERGENCE_WARNINGS, 1].any(axis=1) | self.raised

    def set_ctrl(self, ctrl: np.ndarray, active: np.ndarray) -> None:
        np.copyto(self._ctrl, ctrl, where=active[:, None])

    def step(self, nstep: int, active: np.ndarray) -> None:
        ids = np.flatnonzero(active & ~self.raised)
        if ids.size == 0:
            return
        try:
            self.batch.step(ids if ids.size < self.nsim else None, nstep)
        except SimulationError as exc:
            self._raised(exc)

    def step_sensing(self, nstep: int, active: np.ndarray, cols, out: np.ndarray) -> None:
        """As `step`, writing the sensor columns cols at each physics step into out
        (nsim, nstep, ncols), in one native call (`Batch.rollout`): row j at the state
        before step j, as `SingleBackend.step_sensing`."""
        ids = np.flatnonzero(active & ~self.raised)
        if ids.size == 0:
            return
        every = ids.size == self.nsim
        if self._sensed is None or self._sensed.shape[1] != nstep:
            self._sensed = np.zeros((self.nsim, nstep, self._sensordata.shape[1]))
        buf = self._sensed if every else self._sensed[:ids.size]
        try:
            self.batch.rollout(nstep, record=("sensordata",), ids=None if every else ids,
                               out={"sensordata": buf})
        except SimulationError as exc:
            self._raised(exc)
        out[ids] = buf[:, :, cols]

    def _raised(self, exc: SimulationError) -> None:
        for i in exc.ids:
            self.raised[i] = True
            self.messages[i] = self.batch.error(int(i))


def _compiled(group: Sequence[RunConfig], controller: ControllerSpec) -> bool:
    """Whether the group's runs tick compiled (`compiled_loop.runs_compiled` of each
    one's loop): the bound controller's, with MuJoCo's C functions found."""
    return controller_class(group, controller) is BoundController and functions() is not None


def _run_compiled(group, starts, nthread: int, energetics: bool,
                  controller: ControllerSpec,
                  finished: Callable[[int], None]) -> list[RunResult]:
    """Each run of the group as its single run, compiled (`Loop.advance`: the same
    bits as `run`), its model built on its thread, nthread at a time: a compiled run
    holds no GIL while it ticks. Each summary's wall_time_s is the group's, as for a
    batch. finished(count) as the runs end, from this thread."""
    from concurrent.futures import ThreadPoolExecutor, as_completed  # compiled groups only

    def one(j: int):
        model = build_model(group[j])
        loop = Loop([group[j]], SingleBackend(model), model,
                    initial=None if starts is None else [starts[j]], controller=controller)
        t0 = _time.perf_counter()
        loop.advance(loop.nticks + 1)
        outcome = loop.outcome(_time.perf_counter() - t0)
        return reduce_run(group[j], model, loop.rec.raw(0), outcome, 0,
                          energetics=energetics)

    wall0 = _time.perf_counter()
    with ThreadPoolExecutor(max_workers=nthread or os.cpu_count() or 1) as pool:
        futures = [pool.submit(one, j) for j in range(len(group))]
        for count, _ in enumerate(as_completed(futures), 1):
            finished(count)
        results = [f.result() for f in futures]
    wall = _time.perf_counter() - wall0
    for r in results:
        r.summary["wall_time_s"] = wall
    return results


def _group(config: RunConfig) -> GroupKey:
    return (config.solver, config.scenario.duration, config.scenario.controller)


def run_batch(configs: Sequence[RunConfig], *, nthread: int = 0,
              progress: Callable[[float], None] | None = None,
              initial: Sequence[tuple[np.ndarray, np.ndarray]] | None = None,
              energetics: bool = False, controller: ControllerSpec = None) -> list[RunResult]:
    """Run every config; results in input order, each equal to `run(config)` (but for
    wall_time_s, the batch's wall time).

    initial: optional (qpos, qvel), or (qpos, qvel, leg modes), per config, instead of
    its scenario's start (`Loop`).
    controller: as for `Loop`; default the controller each config names.
    """
    configs = [configure(c, controller) for c in configs]
    groups: dict[GroupKey, list[int]] = {}
    for i, c in enumerate(configs):
        groups.setdefault(_group(c), []).append(i)
    results: list[RunResult | None] = [None] * len(configs)
    done_ticks, total_ticks = 0, sum(
        len(ix) * int(round(configs[ix[0]].scenario.duration
                            / configs[ix[0]].solver.control_period)) for ix in groups.values())
    for ix in groups.values():
        group = [configs[i] for i in ix]
        starts = None if initial is None else [initial[i] for i in ix]
        if _compiled(group, controller):
            nticks = int(round(group[0].scenario.duration / group[0].solver.control_period))

            def finished(count: int, before: int = done_ticks, nticks: int = nticks) -> None:
                if progress is not None:
                    progress((before + count * nticks) / total_ticks)

            for i, result in zip(ix, _run_compiled(group, starts, nthread, energetics,
                                                   controller, finished)):
                results[i] = result
            done_ticks += len(ix) * nticks
            continue
        models = [build_model(c) for c in group]
        backend = BatchBackend(models, nthread)
        loop = Loop(group, backend, models, initial=starts, controller=controller)
        wall0 = _time.perf_counter()
        nticks = loop.nticks
        every = max(1, nticks // 100)
        for k in range(nticks + 1):
            if not loop.tick(step=k < nticks):
                break
            if progress is not None and k % every == 0:
                progress((done_ticks + len(ix) * k) / total_ticks)
        done_ticks += len(ix) * nticks
        outcome = loop.outcome(_time.perf_counter() - wall0)
        for j, i in enumerate(ix):
            if backend.raised[j] and backend.messages[j]:
                outcome.reason[j] = f"MuJoCo raised: {backend.messages[j]}"
            results[i] = reduce_run(group[j], models[j], loop.rec.raw(j), outcome, j,
                                    energetics=energetics)
    if progress is not None:
        progress(1.0)
    return results  # type: ignore[return-value]
