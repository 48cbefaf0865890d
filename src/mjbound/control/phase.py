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


_PARAMS, _TIMES, _FLAGS = "_params", "_times", "_flags"
_update = None  # the compiled update (`phase_tick`)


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
        # each attribute a view of one of three matrices (thresholds and dwells, times
        # and forces, flags), which the compiled update takes: three arguments, not
        # thirteen, in a call made every tick
        nsim = len(self.contact)
        for matrix, names, dtype in ((_PARAMS, ("touch_on", "touch_off", "min_stance",
                                                "min_flight", "touchdown_debounce",
                                                "liftoff_debounce"), float),
                                     (_TIMES, ("t_change", "t_pending", "touch"), float),
                                     (_FLAGS, ("contact", "touchdowns", "liftoffs"), bool)):
            width = 1 if matrix == _PARAMS else 2
            packed = np.empty((nsim, width * len(names)), dtype)
            for k, name in enumerate(names):
                view = packed[:, width * k:width * (k + 1)]
                view[:] = getattr(self, name)
                setattr(self, name, view)
            setattr(self, matrix, packed)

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

        Per leg: a force beyond its band (below touch_off in contact, above touch_on
        out of it) is a crossing, pending since the first sample it held; it changes
        the contact once it has held its debounce time and the state its dwell, and
        a sample with no crossing clears the pending one.

        Args:
          time: (nsim,) s.
          touch: (nsim, 2) N, touch-sensor forces, back then front.

        Returns:
          (nsim, 2) bool, the filtered contact state (also `self.contact`).
        """
        global _update
        if _update is None:
            from .phase_tick import update as _update  # numba's import, at first use
        _update(time, touch, self._params, self._times, self._flags, self.cycles)
        return self.contact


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
