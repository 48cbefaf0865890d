"""Switching between control laws at the instant an event happens, not at the tick
that sees it.

A controller sampled every h seconds sees an event (a touchdown, a spring back at its
free length) up to one tick late, and acts on it then: the stride map jumps wherever a
small change of the state moves an event across a tick, and Newton's method cannot
converge below the jump. Here each condition carries, with its value, how long it has
held, as a fraction of the last tick (`Timed.held`, 1 for a tick or more): a
condition's crossing within the tick is found by linear interpolation of the quantity
it compares (`crossing`) or from its timer (`timer`), and the time a compound condition
changed follows from its parts (`&`, `|`, `~`). A controller then dates each change at
`t - held * h` and makes up the impulse the late switch lost: for one tick the new law
acts with `new + held * (new - old)` (`make_up`), which to first order in h gives the
impulse of a switch at the event time. The map is continuous in the state; a tick's
jump falls from O(h (new - old)) to O(h^2).
"""

from __future__ import annotations

import numpy as np


class Timed:
    """A condition (bool array) and the fraction of the last tick it has held, capped
    at 1 (float array of the same shape): below 1 only where it changed within it."""

    __slots__ = ("held", "value")

    def __init__(self, value: np.ndarray, held: np.ndarray):
        self.value = value
        self.held = held

    def __and__(self, other: Timed) -> Timed:
        value = self.value & other.value
        # true: since the later part turned true; false: since the earlier part turned false
        first_false = np.maximum(self.held * ~self.value, other.held * ~other.value)
        return Timed(value, np.where(value, np.minimum(self.held, other.held), first_false))

    def __or__(self, other: Timed) -> Timed:
        value = self.value | other.value
        first_true = np.maximum(self.held * self.value, other.held * other.value)
        return Timed(value, np.where(value, first_true, np.minimum(self.held, other.held)))

    def __invert__(self) -> Timed:
        return Timed(~self.value, self.held)


def clip(x: np.ndarray, lo, hi) -> np.ndarray:
    """np.clip(x, lo, hi) for lo <= hi, without its dispatch: on the controllers' few
    numbers a tick, np.clip's overhead is most of its cost."""
    return np.minimum(np.maximum(x, lo), hi)


def crossing(g: np.ndarray, g_before: np.ndarray) -> Timed:
    """g >= 0, dated by linear interpolation of g between the last tick (g_before, NaN:
    none) and this one."""
    value = g >= 0
    flipped = value != (g_before >= 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        frac = clip(g / (g - g_before), 0.0, 1.0)
    return Timed(value, np.where(flipped & np.isfinite(frac), frac, 1.0))


def timer(since: np.ndarray, limit: np.ndarray, dt: np.ndarray) -> Timed:
    """since >= limit, since the time elapsed from a mode change (s), dt (nsim, 1) the
    last tick's length; exact: a timer's crossing is known."""
    value = since >= limit
    # true: held since the limit was passed; false: since the mode change
    return Timed(value, held_since(np.where(value, since - limit, since), dt))


def held_since(since: np.ndarray, dt: np.ndarray) -> np.ndarray:
    """The fraction of the last tick since a mode change `since` s ago (capped at 1)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        share = since / dt
    share[np.isnan(share)] = 1.0
    return np.where(dt > 0, clip(share, 0.0, 1.0), 1.0)


def back(x: np.ndarray, x_before: np.ndarray, held: np.ndarray) -> np.ndarray:
    """x interpolated back to `held` of a tick ago (x_before NaN: x)."""
    return np.where(np.isnan(x_before), x, x + held * (x_before - x))


def weight(cond: np.ndarray, before: np.ndarray, held: np.ndarray) -> np.ndarray:
    """The weight of the law a condition selects, for this tick: 1 (or 0) while it
    holds (or not), 1 + held on the tick it turned true, -held on the tick it turned
    false (the late switch's lost impulse made up)."""
    turned = cond != before
    return np.where(cond, 1.0 + held * turned, -held * turned)


def mix(w: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a where w is True and b where False (bool w), or w a + (1 - w) b (float w)."""
    if w.dtype == bool:
        return np.where(w, a, b)
    return w * a + (1.0 - w) * b


def make_up(new: np.ndarray, old: np.ndarray, held: np.ndarray) -> np.ndarray:
    """The command for the tick after a late switch from law `old` to `new`, held (0
    to 1) of a tick late: the lost impulse made up."""
    return new + held * (new - old)
