"""Gait phase detection from the toes' touch sensors, over a batch of simulations.

A raw touch force chatters at touchdown (impact bounces) and fades slowly at lift-off,
so a leg's contact state changes only when the force crosses a hysteresis band
(above `touch_on` to touch down, below `touch_off` to lift off), only once the
crossing has held for its debounce time (the unsprung toe bounces and a lightly
loaded sliding toe chatters for a few milliseconds), and only after the previous
state has lasted its minimum dwell (`min_stance` / `min_flight`).

Phase codes (the `phase` array of a log): 0 flight, 1 back stance (back toe only),
2 front stance (front toe only), 3 double stance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FLIGHT, BACK_STANCE, FRONT_STANCE, DOUBLE_STANCE = 0, 1, 2, 3
PHASE_NAMES = ("flight", "back_stance", "front_stance", "double_stance")


def phase_code(contact: np.ndarray) -> np.ndarray:
    """Phase code from contact booleans.

    Args:
      contact: (..., 2) bool, back then front.

    Returns:
      (...) int8 codes: FLIGHT, BACK_STANCE, FRONT_STANCE or DOUBLE_STANCE.
    """
    return (contact[..., 0].astype(np.int8) + 2 * contact[..., 1].astype(np.int8))


@dataclass
class PhaseDetector:
    """Hysteresis-and-dwell contact filter, one per leg and simulation.

    Attributes (all arrays lead with the batch axis, nsim):
      touch_on, touch_off: (nsim, 1) N, thresholds.
      min_stance, min_flight: (nsim, 1) s, minimum dwell in each state.
      touchdown_debounce, liftoff_debounce: (nsim, 1) s, how long a crossing must hold
        to count.
      contact: (nsim, 2) bool, the filtered contact state.
      t_change: (nsim, 2) s, time of the last accepted change.
      t_pending: (nsim, 2) s, since when the current crossing has held (inf: none).
      touchdowns, liftoffs: (nsim, 2) bool, events accepted at the last update.
      cycles: (nsim,) int, back touchdowns seen so far minus one (completed cycles).
    """

    touch_on: np.ndarray
    touch_off: np.ndarray
    min_stance: np.ndarray
    min_flight: np.ndarray
    touchdown_debounce: np.ndarray
    liftoff_debounce: np.ndarray
    contact: np.ndarray
    t_change: np.ndarray
    t_pending: np.ndarray
    touchdowns: np.ndarray
    liftoffs: np.ndarray
    cycles: np.ndarray

    @classmethod
    def create(cls, touch_on, touch_off, min_stance, min_flight, touchdown_debounce,
               liftoff_debounce, *,
               initial_contact: np.ndarray) -> "PhaseDetector":
        """Args are (nsim,) arrays; initial_contact is (nsim, 2) bool."""
        col = lambda a: np.asarray(a, dtype=float).reshape(-1, 1)  # noqa: E731
        nsim = initial_contact.shape[0]
        return cls(col(touch_on), col(touch_off), col(min_stance), col(min_flight),
                   col(touchdown_debounce), col(liftoff_debounce), initial_contact.astype(bool).copy(),
                   np.full((nsim, 2), -np.inf), np.full((nsim, 2), np.inf),
                   np.zeros((nsim, 2), bool),
                   np.zeros((nsim, 2), bool), np.full(nsim, -1, dtype=np.int64))

    def update(self, time: np.ndarray, touch: np.ndarray) -> np.ndarray:
        """Advance the filter by one sample.

        Args:
          time: (nsim,) s.
          touch: (nsim, 2) N, touch-sensor forces, back then front.

        Returns:
          (nsim, 2) bool, the filtered contact state (also `self.contact`).
        """
        now = time[:, None]
        contact = self.contact
        crossing = np.where(contact, touch < self.touch_off, touch > self.touch_on)
        pending = self.t_pending
        np.putmask(pending, ~crossing, np.inf)
        np.minimum(pending, now, out=pending, where=crossing)
        debounce = np.where(contact, self.liftoff_debounce, self.touchdown_debounce)
        dwell = np.where(contact, self.min_stance, self.min_flight)
        changed = crossing & (now - pending >= debounce) & (now - self.t_change >= dwell)
        self.touchdowns = changed & ~contact
        self.liftoffs = changed & contact
        contact ^= changed
        # copyto broadcasts each simulation's time; putmask would cycle through the
        # values and give a leg another simulation's time once the clocks differ
        np.copyto(self.t_change, now, where=changed)
        np.putmask(pending, changed, np.inf)
        self.cycles += self.touchdowns[:, 0]
        return self.contact


def contact_events(time: np.ndarray, contact: np.ndarray) -> dict[str, list[np.ndarray]]:
    """Touchdown and lift-off times per leg from a logged (filtered) contact array.

    Args:
      time: (n,) s.
      contact: (n, 2) bool.

    Returns:
      {"touchdown": [back_times, front_times], "liftoff": [...]}, each an array of s.
    """
    rising = contact[1:] & ~contact[:-1]
    falling = ~contact[1:] & contact[:-1]
    return {"touchdown": [time[1:][rising[:, i]] for i in range(2)],
            "liftoff": [time[1:][falling[:, i]] for i in range(2)]}


def backdate(touch: np.ndarray, contact: np.ndarray, touch_on: float,
             touch_off: float) -> np.ndarray:
    """Contact with each accepted change moved back to where its crossing began.

    The online filter accepts a change only once the crossing has held for its
    debounce time, so its contact lags the force; an accepted lift-off really began at
    the first of the samples below `touch_off` that led to it (likewise touchdowns
    above `touch_on`). Gait timing (stance, double stance, flight) uses this.

    Args:
      touch: (n, 2) N, raw forces; contact: (n, 2) bool, the online filter's output.

    Returns:
      (n, 2) bool.
    """
    out = contact.copy()
    for leg in range(contact.shape[1]):
        c, f = contact[:, leg], touch[:, leg]
        for i in np.flatnonzero(c[1:] != c[:-1]) + 1:
            crossing = (f < touch_off) if c[i - 1] else (f > touch_on)
            j = i
            while j > 1 and crossing[j - 1] and out[j - 1, leg] == c[i - 1]:
                j -= 1
            out[j:i, leg] = c[i]
    return out
