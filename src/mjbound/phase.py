"""Gait phase detection from the toes' touch sensors, over a batch of simulations.

A raw touch force chatters at touchdown (impact bounces) and fades slowly at lift-off,
so a leg's contact state changes only when the force crosses a hysteresis band
(above `touch_on` to touch down, below `touch_off` to lift off) and only after the
previous state has lasted its minimum dwell (`min_stance` / `min_flight`).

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
      contact: (nsim, 2) bool, the filtered contact state.
      t_change: (nsim, 2) s, time of the last accepted change.
      touchdowns, liftoffs: (nsim, 2) bool, events accepted at the last update.
      cycles: (nsim,) int, back touchdowns seen so far minus one (completed cycles).
    """

    touch_on: np.ndarray
    touch_off: np.ndarray
    min_stance: np.ndarray
    min_flight: np.ndarray
    contact: np.ndarray
    t_change: np.ndarray
    touchdowns: np.ndarray
    liftoffs: np.ndarray
    cycles: np.ndarray

    @classmethod
    def create(cls, touch_on, touch_off, min_stance, min_flight, *,
               initial_contact: np.ndarray) -> "PhaseDetector":
        """Args are (nsim,) arrays; initial_contact is (nsim, 2) bool."""
        col = lambda a: np.asarray(a, dtype=float).reshape(-1, 1)  # noqa: E731
        nsim = initial_contact.shape[0]
        return cls(col(touch_on), col(touch_off), col(min_stance), col(min_flight),
                   initial_contact.astype(bool).copy(),
                   np.full((nsim, 2), -np.inf), np.zeros((nsim, 2), bool),
                   np.zeros((nsim, 2), bool), np.full(nsim, -1, dtype=np.int64))

    def update(self, time: np.ndarray, touch: np.ndarray) -> np.ndarray:
        """Advance the filter by one sample.

        Args:
          time: (nsim,) s.
          touch: (nsim, 2) N, touch-sensor forces, back then front.

        Returns:
          (nsim, 2) bool, the filtered contact state (also `self.contact`).
        """
        dwell = time[:, None] - self.t_change
        self.touchdowns = ~self.contact & (touch > self.touch_on) & (dwell >= self.min_flight)
        self.liftoffs = self.contact & (touch < self.touch_off) & (dwell >= self.min_stance)
        changed = self.touchdowns | self.liftoffs
        self.contact ^= changed
        np.copyto(self.t_change, time[:, None], where=changed)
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
