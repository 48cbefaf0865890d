"""Which strides a result counts, and how many of them miss its band.

A bound's rows are judged on its strides after the transient of a start, a step or a
shove. The report (`scripts/docs/bound_report.py`), the spread, the windup figure and
the gain search all count them by these rules, so a search prices exactly what the
report scores. A picker maps a run's stride records (`metrics.strides`) to the
indices that count.
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

Picker = Callable[[Sequence[dict]], list[int]]

#: ± share of the wanted speed a counted stride keeps to
BAND = 0.05
#: The ramp row's command: from RAMP_FROM m/s at RAMP_RATE m/s² to RAMP_TO m/s, in
#: RAMP_DURATION s; each stride is held to the ramp at its mid-time (`at_mid_time`)
RAMP_FROM, RAMP_TO, RAMP_RATE, RAMP_DURATION = 0.5, 2.5, 0.1, 24.0


def ramp_speed(t: float) -> float:
    """The ramp row's command at time t (s)."""
    return min(RAMP_TO, RAMP_FROM + RAMP_RATE * t)


def at_mid_time(strides: Sequence[dict], idx: Sequence[int],
                speed_at: Callable[[float], float]) -> list[float]:
    """The speed each counted stride is held to: speed_at its mid-time."""
    return [speed_at(0.5 * (strides[i]["t_start"] + strides[i]["t_end"])) for i in idx]


def from_nth(n: int) -> Picker:
    """Every stride from the n-th (1-based) on."""
    return lambda strides: list(range(n - 1, len(strides)))


def after(t: float, n: int) -> Picker:
    """The strides starting at or after time t, from the n-th of them."""
    def pick(strides):
        late = [i for i, x in enumerate(strides) if x["t_start"] >= t]
        return late[n - 1:]
    return pick


def around_step(at: float, first: int = 8, settle: int = 4) -> Picker:
    """A run whose command steps at time `at`: the strides from the first-th that start
    before it, and from the settle-th of those after it (the ones between are its
    transition)."""
    def pick(strides):
        before = [i for i in from_nth(first)(strides) if strides[i]["t_start"] < at]
        return before + after(at, settle)(strides)
    return pick


def skipping(picker: Picker, t: float | None, n: int) -> Picker:
    """picker's strides but the n that start at or after time t (a shove's transient);
    t None: picker's own."""
    if t is None:
        return picker

    def pick(strides):
        skip = set(after(t, 1)(strides)[:n])
        return [i for i in picker(strides) if i not in skip]
    return pick


def outside(strides: Sequence[dict], idx: Sequence[int],
            want: float | Sequence[float] | None = None, band: float = BAND) -> np.ndarray:
    """Per counted stride, True where its mean speed is off the band about `want` (one
    speed, or one per counted stride; default: the stride's logged command), or not a
    number."""
    speed = np.array([strides[i]["mean_speed_mps"] for i in idx], dtype=float)
    if want is None:
        want = [strides[i]["commanded_speed_mps"] for i in idx]
    return ~(np.abs(speed / np.asarray(want, dtype=float) - 1) <= band)
