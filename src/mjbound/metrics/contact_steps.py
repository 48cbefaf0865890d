"""The toes' contact at every physics step, kept as a few numbers per sample.

The loop keeps each toe's touch force at every physics step between two samples
(`sim.loop.Recorder.touch_steps`): between two control ticks a toe can touch down,
bounce and leave. A physics step is in contact by the samples' hysteresis
(`control.phase.hysteresis`: above `gait.touch_on` until below `gait.touch_off`),
carried from step to step. `reduce_steps` turns the steps of each sample interval into
the log's STEP_KEYS; `contact_episodes` rebuilds from them every contact of a toe,
dated to the physics step, with its impulse and peak force.

Within one interval the first contact start and the last contact end are dated, and
the number of starts is exact; when an interval holds more than one start and one
end, its other changes are dated to those two times (zero-length gaps or contacts),
and its impulse and peak force belong to the last contact in it.
"""

from __future__ import annotations

import numpy as np

from ..control.phase import hysteresis

#: The log's per-interval contact keys (interval k: from sample k to sample k + 1, its
#: physics steps at time[k] + j * timestep; the last sample's interval is empty).
STEP_KEYS = {
    "contact_start": "(n, 2) s, physics-step time of the first toe contact that begins in "
                     "the interval from this sample to the next (NaN: none)",
    "contact_end": "(n, 2) s, physics-step time of the first step out of contact after the "
                   "last contact that ends in the interval (NaN: none)",
    "contact_starts": "(n, 2) int, contacts that begin in the interval (more than one: the "
                      "toe bounced within it)",
    "contact_time": "(n, 2) s, time in contact in the interval (steps in contact times the "
                    "timestep)",
    "touch_impulse": "(n, 2) N s, touch force summed over the interval's physics steps "
                     "times the timestep",
    "touch_peak": "(n, 2) N, highest touch force at the interval's physics steps",
}


def reduce_steps(touch_steps: np.ndarray, time: np.ndarray, timestep: float,
                 touch_on: float, touch_off: float) -> dict[str, np.ndarray]:
    """STEP_KEYS and "contact" from the touch forces at every physics step.

    Args:
      touch_steps: (n, S, 2) N, row k the forces at time[k] + j * timestep, j < S (the
        last row, after the last sample, is not read).
      time: (n,) s, the samples' times.
      timestep: s, the physics step.
      touch_on, touch_off: N, the hysteresis thresholds.

    Returns:
      STEP_KEYS arrays, each (n, 2), and "contact": (n, 2) bool, each toe's contact at
      the physics step whose force the sample's `touch` holds: the last step before the
      sample (the first sample: its own).
    """
    n, nstep = touch_steps.shape[:2]
    m = max(n - 1, 0)
    out = {"contact_start": np.full((n, 2), np.nan), "contact_end": np.full((n, 2), np.nan),
           "contact_starts": np.zeros((n, 2), np.int64), "contact_time": np.zeros((n, 2)),
           "touch_impulse": np.zeros((n, 2)), "touch_peak": np.zeros((n, 2))}
    if m == 0:
        out["contact"] = np.zeros((n, 2), bool)
        return out
    force = touch_steps[:m]
    on = hysteresis(force.reshape(m * nstep, 2), touch_on, touch_off)
    before = np.r_[np.zeros((1, 2), bool), on[:-1]]
    starts = (on & ~before).reshape(m, nstep, 2)
    ends = (~on & before).reshape(m, nstep, 2)
    on = on.reshape(m, nstep, 2)
    offsets = np.arange(nstep) * timestep
    t_step = time[:m, None] + offsets  # (m, S)
    rows = np.arange(m)[:, None]
    first = starts.argmax(axis=1)
    last = nstep - 1 - ends[:, ::-1].argmax(axis=1)
    out["contact_start"][:m] = np.where(starts.any(axis=1), t_step[rows, first], np.nan)
    out["contact_end"][:m] = np.where(ends.any(axis=1), t_step[rows, last], np.nan)
    out["contact_starts"][:m] = starts.sum(axis=1)
    out["contact_time"][:m] = on.sum(axis=1) * timestep
    out["touch_impulse"][:m] = force.sum(axis=1) * timestep
    out["touch_peak"][:m] = force.max(axis=1)
    out["contact"] = np.r_[on[:1, 0], on[:, -1]]
    return out


def contact_episodes(log: dict[str, np.ndarray], leg: int) -> dict[str, np.ndarray]:
    """Every contact of one toe, in time order, from the log's STEP_KEYS.

    Returns {"start", "end": (m,) s, physics-step times (the end: the first step out
    of contact; the log's last time for a contact still on), "k_start", "k_end": (m,)
    the intervals (sample indices) that hold the start and the end, "impulse_ns",
    "peak_n": (m,) the touch impulse and peak force of the intervals the contact is the
    last one in}.
    """
    t = log["time"]
    n = t.size
    state = log["contact"][:, leg]
    nstart = log["contact_starts"][:, leg]
    first, last = log["contact_start"][:, leg], log["contact_end"][:, leg]
    start, end, k_start, k_end = [], [], [], []
    # contact before interval k's first step: the sample's own (k > 0; nothing precedes
    # the first step, so a toe on the ground at the start touches down there)
    inside_at = state.astype(np.int64)
    inside_at[:1] = 0
    nend = np.zeros(n, np.int64)
    nend[:-1] = nstart[:-1] + inside_at[:-1] - state[1:].astype(np.int64)
    ctime = log["contact_time"][:, leg]
    for k in np.flatnonzero((nstart > 0) | (nend > 0)):
        for when, is_start in _transitions(bool(inside_at[k]), int(nstart[k]), int(nend[k]),
                                           first[k], last[k], ctime[k]):
            if is_start:
                start.append(when)
                k_start.append(k)
            elif len(end) < len(start):
                end.append(when)
                k_end.append(k)
    if len(end) < len(start):
        end.append(float(t[-1]))
        k_end.append(n - 1)
    start, end = np.array(start, float), np.array(end, float)
    k_start, k_end = np.array(k_start, np.int64), np.array(k_end, np.int64)
    impulse, peak = np.zeros(start.size), np.zeros(start.size)
    if start.size:
        k = np.arange(n)
        owner = np.searchsorted(k_start, k, side="right") - 1
        mine = (owner >= 0) & (k_end[np.maximum(owner, 0)] >= k)
        impulse = np.bincount(owner[mine], weights=log["touch_impulse"][mine, leg],
                              minlength=start.size)
        np.maximum.at(peak, owner[mine], log["touch_peak"][mine, leg])
    return {"start": start, "end": end, "k_start": k_start, "k_end": k_end,
            "impulse_ns": impulse, "peak_n": peak}


def _transitions(inside: bool, nstart: int, nend: int, first: float, last: float,
                 contact_time: float) -> list[tuple[float, bool]]:
    """The contact changes of one interval, (time, is a start), in order: the first
    start and the last end as logged; between them, contacts that begin and end in the
    interval share its contact time equally and are spread evenly; any other change
    is dated to the nearer logged one."""
    count = nstart + nend
    kinds = [(p % 2 == 1) if inside else (p % 2 == 0) for p in range(count)]
    if not inside and nstart == nend and nstart > 1:
        each = contact_time / nstart
        step = (last - first - each) / (nstart - 1)
        out = []
        for i in range(nstart):
            on = first + i * step
            out += [(on, True), (on + each if i < nstart - 1 else last, False)]
        return out
    first_start = kinds.index(True) if True in kinds else count
    last_end = max((p for p in range(count) if not kinds[p]), default=-1)
    return [(first if p == first_start else last if p == last_end
             else first if p < first_start else last, kinds[p]) for p in range(count)]
