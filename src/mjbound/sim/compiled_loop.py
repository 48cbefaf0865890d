"""The bound controller's ticks of one recorded simulation, compiled whole (numba):
guard, contact filter, the controller's kernels, the recorder's sample and the
physics steps between ticks (`mj_step` through `mujoco_c`), many ticks a call.

A tick of one simulation at 2 kHz costs Python more than its physics (every call
from Python a few microseconds, about thirty of them a tick); here one call runs
every tick up to the next progress report. It runs the same functions in the same
order as `Loop.tick` on the same arrays, so the log is the same bits (tested), and it
returns to Python for what Python does: a stop (the guard's reason, in words) and a
shove. A ramped command that moved sets its schedule (`bound_tick.reschedule`, as
`BoundController._reschedule` does). A batch on `mujoco.batch`, an unrecorded loop (the
viewer, the Gymnasium env) or another controller ticks in Python.
"""

from __future__ import annotations

import os

import mujoco
import numba
import numpy as np

from ..control import base, phase_tick
from ..control import bound_tick as bt
from ..control.bound import BoundController
from ..control.phase_tick import update as detector_update
from ..robot import model as robot_model
from ..robot.model import INTEGRATION_STATE
from ..robot.mujoco_c import functions
from . import loop_tick
from .loop_tick import guard_codes, record

#: what `run_ticks` returns with the tick it stopped at
DONE, STOPPED, SHOVE = 0, 1, 2
_TIME = int(mujoco.mjtState.mjSTATE_TIME)
_INTEGRATION = int(INTEGRATION_STATE)


@numba.njit(cache=True, nogil=True)
def run_ticks(k, k_stop, nticks, substeps, step, get_state, set_state, m, d, time, clock,
              state_now, push_time, pushed, qpos, qvel, ctrl, sensordata, lo, hi, warnings,
              watched, warned, before, active, guard_cols, limits, codes, params, times,
              flags, cycles, command_times, command_speeds, speeds, values, cols, G, M, F,
              S, Sf, index, offset, h0, placement, own_ctrl, memory, mode, t_switch,
              touchdown_angle, push_end, n, rec_state, rec_memory, rec_touch, rec_contact,
              rec_mode, rec_touchdown_angle, rec_push_end, rec_touch_steps, steps):
    """Ticks k .. k_stop - 1 (the last of a run, k == nticks, records and does not
    step); returns (DONE, k_stop), or (STOPPED, k) with the guard's codes in codes, or
    (SHOVE, k) at the start of the tick whose shove is due (`Loop.shove`, then called
    again). A ramped command that moved sets the schedule (speeds, values, cols; empty
    for none) at it, as `BoundController._reschedule` does."""
    touch = sensordata[:, lo:hi]
    while k < k_stop:
        get_state(m, d, clock.ctypes.data, _TIME)
        time[0] = clock[0]
        if not pushed[0] and time[0] >= push_time - 1e-9:
            return SHOVE, k
        hit = False
        for w in watched:
            if warnings[w] != 0:
                hit = True
        warned[0] = hit
        if guard_codes(qpos, qvel, warned, active, guard_cols, limits, codes):
            return STOPPED, k
        detector_update(time, touch, params, times, flags, cycles)
        if (bt.tick_start(time, qpos, qvel, command_times, command_speeds, G, M, S, index,
                          offset) and len(speeds)):
            bt.reschedule(0, speeds, values, cols, G, M)
        bt.tick_rest(time, qpos, qvel, offset, times[:, 4:6], flags[:, 0:2], params[:, 0:1],
                     params[:, 1:2], mode, t_switch, touchdown_angle, push_end, G, M, F, S,
                     Sf, index, h0, placement, own_ctrl, memory)
        ctrl[0] = own_ctrl[0]
        get_state(m, d, state_now.ctypes.data, _INTEGRATION)
        record(k, active, n, rec_state, state_now, rec_memory, memory, rec_touch, touch,
               rec_contact, flags[:, 0:2], rec_mode, mode, rec_touchdown_angle,
               touchdown_angle, rec_push_end, push_end)
        if k < nticks:
            start = state_now[0]
            row = rec_touch_steps[k, 0]
            before[:] = warnings
            for j in range(substeps):
                step(m, d)
                row[j] = touch[0]
            if not np.array_equal(warnings, before):
                # as `SingleBackend.step_sensing`: the tick again from its start,
                # stopping at the step whose warning counters rise
                set_state(m, d, start.ctypes.data, _INTEGRATION)
                warnings[:] = before
                for j in range(substeps):
                    step(m, d)
                    row[j] = touch[0]
                    if not np.array_equal(warnings, before):
                        for rest in range(j + 1, substeps):
                            row[rest] = row[j]
                        break
            steps[0] += substeps
        k += 1
    return DONE, k


def _stamp_with_callees(kernel, modules) -> None:
    """numba's cache stamps a kernel with its own source file only, so an edited
    kernel it calls from another file would run stale from the cache: the stamp gains
    the callees' files (their mtime and size), or, where numba keeps it elsewhere, the
    kernel is compiled afresh in each process."""
    try:
        cache_file = kernel._cache._cache_file
        files = tuple((m.__file__, os.stat(m.__file__).st_mtime, os.stat(m.__file__).st_size)
                      for m in modules)
        cache_file._source_stamp = (cache_file._source_stamp, files)
    except (AttributeError, OSError):
        from numba.core.caching import NullCache  # numba's own no-cache

        kernel._cache = NullCache()


# the kernels it calls, and the modules whose constants they compile in
_stamp_with_callees(run_ticks, (bt, phase_tick, loop_tick, base, robot_model))


def runs_compiled(loop) -> bool:
    """Whether `loop` can tick here: one recorded simulation of the bound controller
    whose touch sensors are adjacent columns, and MuJoCo's C functions found."""
    return (loop._single and loop.rec is not None and isinstance(loop._touch_cols, slice)
            and type(loop.controller) is BoundController and functions() is not None)


def advance(loop, count: int) -> bool:
    """`Loop.advance` compiled: up to count ticks; False once the simulation stopped."""
    c_fn, backend, ctl, det, st, rec = (functions(), loop.backend, loop.controller,
                                        loop.detector, loop.state, loop.rec)
    data = backend.data
    k_stop = min(loop.k + count, loop.nticks + 1)
    clock, state_now = np.zeros(1), np.zeros_like(rec.state[0])
    speeds, values, cols = ctl.schedule_of(0)
    # no shove: a time never reached (the loop's `pushed` says whether one came)
    push_time = float(loop._push_time[0]) if loop._has_push else np.inf
    touch = loop._touch_cols
    while loop.k < k_stop:
        event, loop.k = run_ticks(
            loop.k, k_stop, loop.nticks, loop.substeps, c_fn.mj_step,
            c_fn.mj_getState, c_fn.mj_setState, loop.model._address, data._address,
            backend._time, clock, state_now, push_time, loop.pushed, backend.qpos,
            backend.qvel, backend.ctrl, backend.sensordata, touch.start, touch.stop,
            backend._warnings, backend._watched, backend._warned,
            np.zeros_like(backend._warnings), loop.active, loop.guard._cols,
            loop.guard._limits, loop.guard.last, det._params, det._times, det._flags,
            det.cycles, ctl.command_times, ctl.command_speeds, speeds, values, cols,
            ctl._G, ctl._M, ctl._F, ctl._S, ctl._Sf, ctl._index, ctl._offset, ctl.h0,
            ctl._placement, ctl._ctrl, ctl._memory, st.mode, st.t_switch,
            st.touchdown_angle, st.push_end, rec.n, rec.state, rec.memory, rec.touch,
            rec.contact, rec.mode, rec.touchdown_angle, rec.push_end, rec.touch_steps,
            loop.steps)
        ctl._memory_stale = False
        backend._start_read = False
        if event == STOPPED:
            loop._stop(backend.time, backend.qpos, backend.qvel, backend._warned,
                       loop.guard.last)
            return False
        if event == SHOVE:
            loop.shove(backend.time)
    return True
