"""The stepping loop: state to controller to actuators, for one or many simulations.

The loop sees the engine only through a backend that exposes live (nsim, ...) state
arrays, a `step(nstep)` and a `step_sensing(nstep)` that also returns sensor readings
at every physics step; `SingleBackend` wraps one MjData. Each control tick the loop
reads the state, updates the phase detector and the controller, writes `ctrl`,
records a sample, and advances `substeps` physics steps; a recording loop keeps the
toes' touch forces at each of those steps (a toe can touch down, bounce and leave
between two ticks), which the log reduces to a few numbers per tick. A simulation
that diverges or falls stops there with its status; it still yields a log up to that
point.
"""

from __future__ import annotations

import dataclasses
import logging
import operator
import time as _time
from dataclasses import dataclass, field
from typing import Callable, Sequence

import mujoco
import numpy as np

from ..config import RunConfig
from ..control.base import Controller, ControllerState
from ..control.phase import PhaseDetector
from ..robot.model import INTEGRATION_STATE, Layout, initial_state, servo_gains
from .setup import ControllerSpec, make_controller, prepare

log = logging.getLogger(__name__)

OK, FELL, DIVERGED = "ok", "fell", "diverged"
_MAX_SPEED = 100.0  # m/s or rad/s: any generalised velocity beyond this is a blow-up
DIVERGENCE_WARNINGS = np.array([mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQVEL,
                                 mujoco.mjtWarning.mjWARN_BADQPOS], dtype=int)
_divergence_counts = operator.itemgetter(*DIVERGENCE_WARNINGS.tolist())  # from a list
_record = _guard_codes = None  # compiled (`loop_tick`), imported with the first Loop


def _load_kernels() -> None:
    """Import the compiled guard and recorder: numba's import costs about 0.4 s, which
    importing this module (the CLI's start, the docs) need not pay."""
    global _record, _guard_codes
    if _record is None:
        from .loop_tick import guard_codes, record  # numba's import, at first use

        _record, _guard_codes = record, guard_codes


class SingleBackend:
    """One MjData seen as a batch of one: every array is a live (1, ...) view."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        self.data = mujoco.MjData(model)
        self.nsim = 1
        self._time = np.zeros(1)
        self._state = np.zeros((1, mujoco.mj_stateSize(model, INTEGRATION_STATE)))
        self._state_row = self._state[0]
        self._start = np.zeros(self._state.shape[1])  # a tick's start, to step it again
        # live (1, ...) views of the MjData's fixed buffers, made once: a view per
        # access is a measurable share of a 2 kHz tick
        d = self.data
        self._qpos, self._qvel = d.qpos[None], d.qvel[None]
        self._ctrl, self._sensordata = d.ctrl[None], d.sensordata[None]
        self._warnings = d.warning.number
        self._warned = np.zeros(1, bool)
        self._watched = DIVERGENCE_WARNINGS.astype(np.int64)  # for the compiled ticks
        # `integration_state` at a tick's start is also where `step_sensing` would
        # step the tick again from: one mj_getState, not two (the loop changes nothing
        # between them; any backend call that could clears it)
        self._start_read = False

    def reset(self, qpos: np.ndarray, qvel: np.ndarray) -> None:
        self._start_read = False
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = qpos[0]
        self.data.qvel[:] = qvel[0]
        mujoco.mj_forward(self.model, self.data)

    def reset_some(self, ids: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Reset the simulations ids (here [0]) to (len(ids), nq) qpos, qvel."""
        if len(ids):
            self.reset(qpos, qvel)

    @property
    def time(self) -> np.ndarray:
        self._time[0] = self.data.time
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

    def diverged_by_warning(self) -> np.ndarray:
        """(1,) bool, rewritten by the next call."""
        self._warned[0] = self.warned()
        return self._warned

    def warned(self) -> bool:
        """`diverged_by_warning` of the one simulation, a Python bool."""
        return any(_divergence_counts(self._warnings.tolist()))

    def integration_state(self) -> np.ndarray:
        mujoco.mj_getState(self.model, self.data, self._state_row, INTEGRATION_STATE)
        self._start_read = True
        return self._state

    def set_ctrl(self, ctrl: np.ndarray, active: np.ndarray) -> None:
        self._start_read = False
        self._ctrl[:] = ctrl

    def step(self, nstep: int, active: np.ndarray) -> None:
        self._start_read = False
        if active[0]:
            mujoco.mj_step(self.model, self.data, nstep)

    def step_sensing(self, nstep: int, active: np.ndarray, cols, out: np.ndarray) -> None:
        """As `step`, writing the sensor columns cols at each physics step into out
        (1, nstep, ncols): row j holds them at the state before step j (MuJoCo computes
        sensors before it integrates), so the nstep rows are the states t, t + dt, ...
        one timestep apart, the step's own physics untouched."""
        start_read, self._start_read = self._start_read, False
        if not active[0]:
            return
        model, data, row = self.model, self.data, out[0]
        sensordata, warnings = data.sensordata, self._warnings
        start = self._state_row if start_read else self._start
        if not start_read:
            mujoco.mj_getState(model, data, start, INTEGRATION_STATE)
        before = warnings.tolist()
        for j in range(nstep):
            mujoco.mj_step(model, data)
            row[j] = sensordata[cols]
        if warnings.tolist() == before:  # np.array_equal, without its overhead
            return
        # As Batch.rollout, a simulation whose warning counters rise stops at that step,
        # its remaining readings the last one, so that a batch member and its single run
        # end at the same step: the tick again from its start, watching every step
        # (rare, so the common tick pays no check per step).
        mujoco.mj_setState(model, data, start, INTEGRATION_STATE)
        warnings[:] = before
        for j in range(nstep):
            mujoco.mj_step(model, data)
            row[j] = sensordata[cols]
            if not np.array_equal(warnings, before):
                row[j + 1:] = row[j]
                break


#: mjSTATE_INTEGRATION's components before its controls, in the state vector's order
_BEFORE_CTRL = (mujoco.mjtState.mjSTATE_TIME | mujoco.mjtState.mjSTATE_QPOS
                | mujoco.mjtState.mjSTATE_QVEL | mujoco.mjtState.mjSTATE_ACT
                | mujoco.mjtState.mjSTATE_HISTORY | mujoco.mjtState.mjSTATE_WARMSTART)


@dataclass
class Recorder:
    """Preallocated per-tick samples of every simulation. Time, qpos, qvel and the
    controls are read from the recorded mjSTATE_INTEGRATION state (its first entries,
    and its controls from ctrl_at): the sample's own values, kept once."""

    nsim: int
    nmax: int
    nq: int
    nv: int
    nu: int
    nstate: int = 0
    nmemory: int = 0
    substeps: int = 1
    ctrl_at: int = 0
    n: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        shape = (self.nmax, self.nsim)
        self.touch = np.zeros(shape + (2,))
        self.contact = np.zeros(shape + (2,), bool)
        self.mode = np.zeros(shape + (2,), np.int8)
        self.touchdown_angle = np.zeros(shape + (2,))
        self.push_end = np.zeros(shape + (2,), np.int64)
        self.state = np.zeros(shape + (self.nstate,))
        self.memory = np.zeros(shape + (self.nmemory,))
        # the toes' touch forces at every physics step from each sample to the next
        self.touch_steps = np.zeros(shape + (self.substeps, 2))
        self.n = np.zeros(self.nsim, dtype=np.int64)
        self._no_memory = np.zeros((self.nsim, 0))

    @property
    def time(self) -> np.ndarray:
        return self.state[..., 0]

    @property
    def qpos(self) -> np.ndarray:
        return self.state[..., 1:1 + self.nq]

    @property
    def qvel(self) -> np.ndarray:
        return self.state[..., 1 + self.nq:1 + self.nq + self.nv]

    @property
    def ctrl(self) -> np.ndarray:
        return self.state[..., self.ctrl_at:self.ctrl_at + self.nu]

    def record(self, k: int, active: np.ndarray, touch, contact, state: ControllerState,
               integration_state: np.ndarray, memory: np.ndarray | None = None) -> None:
        """Sample k: the state (after this tick's controls are set) and the rest."""
        _record(k, active, self.n, self.state, integration_state, self.memory,
                self._no_memory if memory is None else memory, self.touch, touch,
                self.contact, contact, self.mode, state.mode, self.touchdown_angle,
                state.touchdown_angle, self.push_end, state.push_end)

    def raw(self, sim: int) -> dict[str, np.ndarray]:
        n = self.n[sim]
        return {name: getattr(self, name)[:n, sim] for name in
                ("time", "qpos", "qvel", "ctrl", "touch", "contact", "mode", "touchdown_angle",
                 "push_end", "state", "memory", "touch_steps")}


@dataclass
class Outcome:
    """How each simulation ended: status, why, when, and how many physics steps ran."""

    status: list[str]
    reason: list[str]
    t_end: np.ndarray
    sim_steps: np.ndarray
    wall_time_s: float


class _Guard:
    """Per-simulation fall and divergence limits, checked every control tick."""

    def __init__(self, layout: Layout, configs: Sequence[RunConfig]):
        self.layout = layout
        self.max_pitch = np.array([c.scenario.max_pitch for c in configs])
        self.min_height = np.array([c.scenario.min_height for c in configs])
        self.min_rootz = self.min_height - layout.trunk_height0
        self._cols = np.array([layout.pitch, layout.rootz], dtype=np.int64)
        self._limits = np.column_stack([self.max_pitch, self.min_rootz,
                                        np.full(len(configs), _MAX_SPEED)]).astype(float)
        self._all = np.ones(len(configs), bool)
        self.last = np.zeros(len(configs), dtype=np.int64)

    def codes(self, qpos: np.ndarray, qvel: np.ndarray, warned: np.ndarray,
              active: np.ndarray | None = None) -> np.ndarray:
        """(nsim,) 0 ok, 1 fell, 2 diverged (0 where not active)."""
        codes = np.zeros(len(qpos), dtype=np.int64)
        _guard_codes(qpos, qvel, np.asarray(warned, bool),
                     self._all if active is None else active, self._cols, self._limits, codes)
        return codes

    def stopped(self, qpos: np.ndarray, qvel: np.ndarray, warned: np.ndarray,
                active: np.ndarray) -> int:
        """How many active simulations `codes` stops, the codes left in `self.last`."""
        return _guard_codes(qpos, qvel, warned, active, self._cols, self._limits, self.last)

    def reason(self, i: int, qpos: np.ndarray, qvel: np.ndarray, warned: np.ndarray) -> str:
        """Why simulation i stopped, in words; a value is shown with as many digits
        as it takes to differ from its limit (0.29996 m, not 0.300 m, below 0.3)."""

        def beyond(value: float, limit: float) -> str:
            for digits in range(3, 16):
                text = f"{value:.{digits}f}"
                if float(text) != float(f"{limit:.{digits}f}"):
                    return text
            return repr(value)

        ly = self.layout
        if not (np.isfinite(qpos[i]).all() and np.isfinite(qvel[i]).all()):
            return "non-finite state"
        if warned[i]:
            return "MuJoCo reported an unstable state"
        fastest = float(np.abs(qvel[i]).max())
        if fastest > _MAX_SPEED:
            return f"velocity {beyond(fastest, _MAX_SPEED)} above {_MAX_SPEED:g}"
        pitch = abs(float(qpos[i, ly.pitch]))
        limit = float(self.max_pitch[i])
        if pitch > limit:
            return f"|pitch| {beyond(pitch, limit)} rad above scenario.max_pitch {limit:g}"
        height = float(qpos[i, ly.rootz] + ly.trunk_height0)
        limit = float(self.min_height[i])
        return (f"trunk height {beyond(height, limit)} m below scenario.min_height "
                f"{limit:g}")


class Loop:
    """The control loop, one tick at a time: what `run_loop` runs to the end and the
    live viewer runs at wall-clock pace.

    Each `tick()` checks the guard, updates the phase detector and the controller,
    writes ctrl, records a sample and advances `substeps` physics steps.
    """

    def __init__(self, configs: Sequence[RunConfig], backend,
                 model: mujoco.MjModel | Sequence[mujoco.MjModel], *, record: bool = True,
                 initial: Sequence[tuple[np.ndarray, np.ndarray]] | None = None,
                 controller: ControllerSpec = None):
        """model: the model every simulation runs, or one per simulation (same layout:
        models compiled from the one MJCF with different parameters).
        initial: (qpos, qvel) or (qpos, qvel, leg modes (2,)) per simulation instead of
        each config's start (the return-map analysis starts runs on its section).
        controller: a registered name, a `Controller` subclass, or a callable
        (configs, layout, kp) -> Controller; default the one the configs name."""
        _load_kernels()
        first = configs[0]
        models = [model] * len(configs) if isinstance(model, mujoco.MjModel) else list(model)
        if len(models) != len(configs):
            raise ValueError(f"{len(models)} models for {len(configs)} configs")
        model = models[0]
        clocks = {(c.solver, c.scenario.duration) for c in configs}
        if len(clocks) != 1:
            raise ValueError("one batch runs one clock: every config must share solver "
                             f"options and scenario.duration, got {len(clocks)} different")
        self.configs, self.backend, self.model = list(configs), backend, model
        self.models = models
        self.initial = None if initial is None else list(initial)
        self.layout = layout = Layout.of(model)
        self.substeps = first.substeps
        self.nticks = int(round(first.scenario.duration / first.solver.control_period))
        self.nsim = nsim = len(configs)
        g = lambda name: np.array([getattr(c.gait, name) for c in configs])  # noqa: E731
        self._gait = g
        kp = np.array([servo_gains(m)[0] for m in models])
        self.controller: Controller = make_controller(configs, layout, kp, controller)
        self.guard = _Guard(layout, configs)
        self._single = isinstance(backend, SingleBackend)
        # The contact filter runs for a controller that reads it and for the log (its
        # `contact_online`); an unrecorded loop of one that does not skips it.
        self._detect = record or getattr(self.controller, "uses_contact", True)
        # Pushes: a velocity change of the trunk at the first tick at or after push_time.
        self._push_time = np.array([c.scenario.push_time for c in configs])
        self._push = np.array([[c.scenario.push_speed, c.scenario.push_vertical_speed]
                               for c in configs])
        self._has_push = bool(np.any(self._push != 0))
        lo, hi = layout.touch.min(), layout.touch.max()
        contiguous = hi - lo == 1 and layout.touch[0] == lo
        self._touch_cols = slice(lo, hi + 1) if contiguous else layout.touch  # a view
        nstate = mujoco.mj_stateSize(model, INTEGRATION_STATE)
        self._compiled = None  # the compiled ticks' module, once known to apply
        self.rec = (Recorder(nsim, self.nticks + 1, model.nq, model.nv, model.nu, nstate,
                             len(getattr(self.controller, "memory_names", ())),
                             self.substeps, mujoco.mj_stateSize(model, _BEFORE_CTRL))
                    if record else None)
        self.reset()

    def reset(self) -> None:
        """Back to each config's initial state, controller and detector fresh."""
        backend, layout, g = self.backend, self.layout, self._gait
        qpos0, qvel0 = zip(*(tuple(x[:2] for x in self.initial) if self.initial is not None else
                             (initial_state(m, c) for m, c in zip(self.models, self.configs))))
        backend.reset(np.array(qpos0), np.array(qvel0))
        touch = backend.sensordata[:, layout.touch]
        self.detector = PhaseDetector.create(
            g("touch_on"), g("touch_off"), g("min_stance"), g("min_flight"),
            g("touchdown_debounce"), g("liftoff_debounce"),
            initial_contact=touch > g("touch_on")[:, None])
        self.state = self.controller.reset(backend.time, self.detector)
        if self.initial is not None:
            # A start on a gait's state (the return map's section) continues that gait:
            # the last contact events and mode changes lie far back, so no minimum
            # stance or flight time gates the first touchdown, and a leg mode given
            # with the state (third item) replaces the one guessed from contact.
            # A fourth item restores the controller's memory (filters, integrals and its
            # touchdown angles) as it was there.
            self.state.t_switch[:] = -np.inf
            for k, start in enumerate(self.initial):
                if len(start) > 2 and start[2] is not None:
                    self.state.mode[k] = start[2]
                if len(start) > 3 and start[3] is not None:
                    self.controller.set_memory(np.array([k]), np.asarray(start[3])[None])
        self.status = np.zeros(self.nsim, dtype=np.int64)
        self.reasons = [""] * self.nsim
        self.t_end = np.full(self.nsim, np.nan)
        self.steps = np.zeros(self.nsim, dtype=np.int64)
        self.active = np.ones(self.nsim, bool)
        self.pushed = np.zeros(self.nsim, bool)
        self.k = 0

    def reset_some(self, ids, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Restart the simulations ids from (len(ids), nq) qpos and (len(ids), nv) qvel,
        each with a fresh phase detector and controller state, as `reset` starts a
        simulation; the others carry on untouched (an RL environment's episodes end at
        different ticks). The controller must implement `reset_rows` unless ids is
        every simulation."""
        ids = np.asarray(ids, dtype=np.int64)
        if ids.size == 0:
            return
        backend, layout, g = self.backend, self.layout, self._gait
        backend.reset_some(ids, qpos, qvel)
        touch = backend.sensordata[ids][:, layout.touch]
        on = g("touch_on")[ids]
        fresh = PhaseDetector.create(
            on, g("touch_off")[ids], g("min_stance")[ids], g("min_flight")[ids],
            g("touchdown_debounce")[ids], g("liftoff_debounce")[ids],
            initial_contact=touch > on[:, None])
        for f in dataclasses.fields(fresh):
            getattr(self.detector, f.name)[ids] = getattr(fresh, f.name)
        if ids.size == self.nsim:
            self.state = self.controller.reset(backend.time, self.detector)
        else:
            self.controller.reset_rows(ids, backend.time, backend.qpos, backend.qvel,
                                       self.detector, self.state)
        self.status[ids] = 0
        for i in ids:
            self.reasons[i] = ""
        self.t_end[ids] = np.nan
        self.steps[ids] = 0
        self.active[ids] = True
        self.pushed[ids] = False

    def tick(self, *, step: bool = True, guard: bool = True) -> bool:
        """One control tick; False once no simulation is active (fallen, diverged).

        With step=False the commands are written and recorded but the engine is not
        advanced (the last sample of a run). With guard=False the fall and divergence
        check at the tick's start is the caller's (an RL environment checks right
        after each step and sets `active` itself).
        """
        backend, active = self.backend, self.active
        t = backend.time
        qpos, qvel = backend.qpos, backend.qvel
        if self._has_push:
            self.shove(t)
        if guard:
            warned = backend.diverged_by_warning()
            if self.guard.stopped(qpos, qvel, warned, active):
                if not self._stop(t, qpos, qvel, warned, self.guard.last):
                    return False
                active = self.active
        touch = backend.sensordata[:, self._touch_cols]
        if self._detect:
            self.detector.update(t, touch)
        ctrl = self.controller(t, qpos, qvel, self.detector, self.state)
        backend.set_ctrl(ctrl, active)
        recording = self.rec is not None and self.k <= self.nticks
        if recording:
            self.rec.record(self.k, active, touch, self.detector.contact, self.state,
                            backend.integration_state(),
                            self.controller.memory() if self.rec.nmemory else None)
        if step and recording:
            backend.step_sensing(self.substeps, active, self._touch_cols,
                                 self.rec.touch_steps[self.k])
        elif step:
            backend.step(self.substeps, active)
        if step and self._single:  # np.add's where costs two microseconds on one element
            if active[0]:
                self.steps[0] += self.substeps
        elif step:
            np.add(self.steps, self.substeps, out=self.steps, where=active)
        self.k += 1
        return True

    def shove(self, t: np.ndarray) -> None:
        """The trunk's velocity change of each active simulation whose push_time has
        come (at its first tick at or after it, once)."""
        due = self.active & ~self.pushed & (t >= self._push_time - 1e-9)
        if due.any():
            ly, qvel = self.layout, self.backend.qvel
            qvel[due, ly.rootx_dof] += self._push[due, 0]
            qvel[due, ly.rootz_dof] += self._push[due, 1]
            self.pushed |= due

    def advance(self, count: int) -> bool:
        """Up to count more ticks (the run's last, tick nticks, records and does not
        step); False once no simulation is active. One recorded run of the bound
        controller ticks compiled (`compiled_loop`, the same bits), any other in
        Python."""
        if self._compiled is None:
            from . import compiled_loop  # numba's compile of the whole tick, at first use

            self._compiled = compiled_loop if compiled_loop.runs_compiled(self) else False
        if self._compiled:
            return self._compiled.advance(self, count)
        stop = min(self.k + count, self.nticks + 1)
        while self.k < stop:
            if not self.tick(step=self.k < self.nticks):
                return False
        return True

    def _stop(self, t, qpos, qvel, warned, code) -> bool:
        """Stop the active simulations whose guard code is not 0; False once none is
        active."""
        for i in np.flatnonzero(self.active & (code != 0)):
            self.status[i], self.t_end[i] = code[i], t[i]
            self.reasons[i] = self.guard.reason(i, qpos, qvel, warned)
            log.info("simulation %d stopped at t=%.3f s: %s", i, t[i], self.reasons[i])
        self.active = self.status == 0
        return bool(self.active.any())

    def outcome(self, wall_time_s: float) -> Outcome:
        rec, nsim = self.rec, self.nsim
        t_end = self.t_end
        if rec is not None:
            t_end = np.where(np.isnan(t_end), rec.time[rec.n - 1, np.arange(nsim)], t_end)
        names = (OK, FELL, DIVERGED)
        return Outcome([names[s] for s in self.status], list(self.reasons), t_end,
                       self.steps.copy(), wall_time_s)


def run_loop(configs: Sequence[RunConfig], backend, model: mujoco.MjModel, *,
             progress: Callable[[float], None] | None = None,
             controller: ControllerSpec = None) -> tuple[Recorder, Outcome]:
    """Run every simulation of the backend to its scenario's duration or its end.

    All configs must share the solver options and duration (one clock for the batch).
    """
    loop = Loop(configs, backend, model, controller=controller)
    nticks = loop.nticks
    wall0 = _time.perf_counter()
    every = max(1, nticks // 100)
    while loop.k <= nticks:
        # to the next tick that reports progress (every `every`-th, from tick 0)
        last = min(-(-loop.k // every) * every, nticks)
        if not loop.advance(last - loop.k + 1):
            break
        if progress is not None and last % every == 0:
            progress(last / nticks)
    return loop.rec, loop.outcome(_time.perf_counter() - wall0)


def simulate_one(config: RunConfig, *, progress: Callable[[float], None] | None = None,
                 controller: ControllerSpec = None):
    """Build the model and run one configuration (as `prepare` makes it); returns
    (config, model, raw log, outcome)."""
    config, model = prepare(config, controller)
    rec, outcome = run_loop([config], SingleBackend(model), model, progress=progress,
                            controller=controller)
    return config, model, rec.raw(0), outcome
