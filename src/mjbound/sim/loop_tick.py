"""The loop's own work each tick, compiled (numba): the fall and divergence guard and
the recorder's sample. Python's cost per call, not the arithmetic, is what a 2 kHz
tick of one simulation pays for these, and a compiled call costs a few of them.
"""

from __future__ import annotations

import numba


@numba.njit(cache=True)
def guard_codes(qpos, qvel, warned, active, cols, limits, codes):
    """codes[i]: 0 ok, 1 fell (|pitch| above limits[i, 0] or root z below limits[i, 1]),
    2 diverged (a warning, or a |velocity| not at most limits[i, 2], NaN too), 0 for an
    inactive simulation; returns how many are not 0."""
    stopped = 0
    for i in range(qpos.shape[0]):
        code = 0
        if active[i]:
            bad = warned[i]
            for v in qvel[i]:
                if not abs(v) <= limits[i, 2]:
                    bad = True
            if bad:
                code = 2
            elif abs(qpos[i, cols[0]]) > limits[i, 0] or qpos[i, cols[1]] < limits[i, 1]:
                code = 1
        codes[i] = code
        stopped += code != 0
    return stopped


@numba.njit(cache=True)
def record(k, active, n, state, state_now, memory, memory_now, touch, touch_now, contact,
           contact_now, mode, mode_now, touchdown_angle, touchdown_angle_now, push_end,
           push_end_now):
    """Sample k of every simulation into the recorder's (nmax, nsim, ...) arrays; n[i]
    counts the samples of an active simulation."""
    for i in range(active.shape[0]):
        state[k, i] = state_now[i]
        memory[k, i] = memory_now[i]
        touch[k, i] = touch_now[i]
        contact[k, i] = contact_now[i]
        mode[k, i] = mode_now[i]
        touchdown_angle[k, i] = touchdown_angle_now[i]
        push_end[k, i] = push_end_now[i]
        if active[i]:
            n[i] = k + 1
