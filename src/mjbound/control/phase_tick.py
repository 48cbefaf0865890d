"""`PhaseDetector.update`, compiled (numba): one simulation and leg at a time, the same
comparisons and the same order as the filter's array form, so the same contact bits.

Imported on a detector's first update: numba's import is a cost the CLI's start and a
run that never filters contact (an unrecorded loop) need not pay.
"""

from __future__ import annotations

import math

import numba


#: columns of the detector's matrices (`PhaseDetector`): its thresholds and dwells, (nsim,
#: 6); its times and last forces, (nsim, 6), two legs each; its flags, (nsim, 6) bool
TOUCH_ON, TOUCH_OFF, MIN_STANCE, MIN_FLIGHT, TOUCHDOWN_DEBOUNCE, LIFTOFF_DEBOUNCE = range(6)
T_CHANGE, T_PENDING, TOUCH = 0, 2, 4
CONTACT, TOUCHDOWNS, LIFTOFFS = 0, 2, 4


@numba.njit(cache=True)
def update(time, touch, params, times, flags, cycles):
    """Advance the detector's matrices by one sample."""
    for i in range(touch.shape[0]):
        now = time[i]
        for j in range(touch.shape[1]):
            f = touch[i, j]
            times[i, TOUCH + j] = f
            c = flags[i, CONTACT + j]
            # a NaN force crosses nothing: both comparisons are false
            crossing = (f < params[i, TOUCH_OFF]) if c else (f > params[i, TOUCH_ON])
            changed = False
            if crossing:
                pending = times[i, T_PENDING + j]
                if not pending <= now:  # np.minimum(pending, now): pending is never NaN
                    pending = now
                debounce = params[i, LIFTOFF_DEBOUNCE] if c else params[i, TOUCHDOWN_DEBOUNCE]
                dwell = params[i, MIN_STANCE] if c else params[i, MIN_FLIGHT]
                changed = now - pending >= debounce and now - times[i, T_CHANGE + j] >= dwell
                times[i, T_PENDING + j] = math.inf if changed else pending
            else:
                times[i, T_PENDING + j] = math.inf
            flags[i, TOUCHDOWNS + j] = changed and not c
            flags[i, LIFTOFFS + j] = changed and c
            if changed:
                flags[i, CONTACT + j] = not c
                times[i, T_CHANGE + j] = now
        if flags[i, TOUCHDOWNS]:
            cycles[i] += 1
