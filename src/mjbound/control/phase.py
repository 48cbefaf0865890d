"""Contact and gait phase from the toes' touch sensors.

Two readings of the same forces. The controller sees contact through a filter
(`PhaseDetector`, over a batch of simulations, online): a raw touch force chatters at
touchdown (impact bounces) and fades slowly at lift-off, so the controller's contact
changes only when the force crosses a hysteresis band (above `touch_on` to touch
down, below `touch_off` to lift off), only once the crossing has held for its
debounce time, and only after the previous state has lasted its minimum dwell
(`min_stance` / `min_flight`). The log's contact, phases and strides use physical
contact (`hysteresis`): the same band, sample by sample, with no debounce or dwell,
so a toe that strikes the ground in swing is seen even when the filter rejects it.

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
      touch: (nsim, 2) N, the touch forces of the last update (NaN before one): a
        controller that dates contact changes within a tick reads them.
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
    touch: np.ndarray

    def __post_init__(self) -> None:
        # no crossing pends and no event stands (t_pending all inf, touchdowns and
        # liftoffs all False): a quiet sample has nothing to clear. Writing a fresh
        # detector's rows into these arrays (`Loop.reset_some`) keeps that true.
        self._settled = False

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
                   np.zeros((nsim, 2), bool), np.full(nsim, -1, dtype=np.int64),
                   np.full((nsim, 2), np.nan))

    def update(self, time: np.ndarray, touch: np.ndarray) -> np.ndarray:
        """Advance the filter by one sample.

        Args:
          time: (nsim,) s.
          touch: (nsim, 2) N, touch-sensor forces, back then front.

        Returns:
          (nsim, 2) bool, the filtered contact state (also `self.contact`).
        """
        self.touch[:] = touch
        contact = self.contact
        if self._quiet(touch, contact):
            # the common sample: no force beyond its band, so nothing pends and nothing
            # changes (the general case below would find just that); after one such
            # sample, nothing is left to clear until a crossing
            if not self._settled:
                self.t_pending.fill(np.inf)
                self.touchdowns = np.zeros(contact.shape, bool)
                self.liftoffs = np.zeros(contact.shape, bool)
                self._settled = True
            return contact
        self._settled = False
        now = time[:, None]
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

    def _quiet(self, touch: np.ndarray, contact: np.ndarray) -> bool:
        """No leg's force crosses its band (a leg in contact below touch_off, one off
        it above touch_on): `update`'s crossing nowhere true. One simulation compares
        Python numbers (the same comparisons, false on NaN alike), a batch arrays."""
        if len(touch) == 1:
            on, off = self.touch_on[0, 0], self.touch_off[0, 0]
            for f, c in zip(touch[0].tolist(), contact[0].tolist()):
                if (f < off) if c else (f > on):
                    return False
            return True
        return not np.where(contact, touch < self.touch_off, touch > self.touch_on).any()


def hysteresis(touch: np.ndarray, touch_on, touch_off) -> np.ndarray:
    """Physical contact from raw touch forces, sample by sample: a toe is on the ground
    from a sample whose force exceeds `touch_on` until one whose force is below
    `touch_off` (no debounce, no dwell: what the ground did, not what a filter
    accepted). A sample between the thresholds keeps the state before it; the first
    sample is in contact if its force exceeds `touch_on`.

    Args:
      touch: (n, legs) N; touch_on, touch_off: N, scalars.

    Returns:
      (n, legs) bool.
    """
    touch = np.asarray(touch, dtype=float)
    n = touch.shape[0]
    decided = (touch > touch_on) | (touch < touch_off)
    # each sample takes the state of the last decided sample at or before it
    index = np.where(decided, np.arange(n)[:, None], -1)
    np.maximum.accumulate(index, axis=0, out=index)
    on = touch > touch_on
    out = np.take_along_axis(on, np.maximum(index, 0), axis=0)
    out[index < 0] = False
    return out


def episodes(flags: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(starts, ends) sample indices of each run of True in a (n,) bool array; a run
    lasts from starts[k] up to but not including ends[k]."""
    f = np.r_[False, np.asarray(flags, bool), False]
    edges = np.flatnonzero(f[1:] != f[:-1])
    return edges[0::2], edges[1::2]
