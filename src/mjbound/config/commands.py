"""Forward-speed commands: a constant or a piecewise-constant schedule.

Text form (`--speed`, `scenario.speed_command`): ``2.0`` for a constant, or
``2.5@0,1.6@6.2`` for 2.5 m/s from t = 0 and 1.6 m/s from t = 6.2 s (the paper's
schedule). The empty string means no command.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..errors import ConfigError

MAX_SPEED = 10.0  # m/s, the largest command accepted


@dataclass(frozen=True)
class Schedule:
    """Breakpoint times (s, first 0, increasing) and the speed (m/s) from each on."""

    times: tuple[float, ...]
    speeds: tuple[float, ...]

    def at(self, t: np.ndarray) -> np.ndarray:
        """Commanded speed at times t (any shape)."""
        return self._each(batch_command, t)

    def integral(self, t: np.ndarray) -> np.ndarray:
        """Desired distance x_d(t) - x_d(0): the integral of the command from 0 to t."""
        return self._each(batch_integral, t)

    def _each(self, batched, t) -> np.ndarray:
        """Apply a batch_* function with this schedule as every row, one row per time."""
        t = np.asarray(t, dtype=float)
        flat = t.reshape(-1)
        times, speeds = (np.repeat(a, flat.size, axis=0) for a in stack([self]))
        return batched(times, speeds, flat).reshape(t.shape)


def parse(text: str, *, name: str = "--speed") -> Schedule | None:
    """A Schedule from its text form, or None for the empty string."""
    text = text.strip()
    if not text:
        return None
    times, speeds = [], []
    for item in text.split(","):
        value, at, when = item.partition("@")
        try:
            speed = float(value)
            t = float(when) if at else 0.0
        except ValueError:
            raise ConfigError(f"{name} {text!r}: {item.strip()!r} is not SPEED or SPEED@TIME "
                              "(m/s, s)") from None
        if not (np.isfinite(speed) and abs(speed) <= MAX_SPEED):
            raise ConfigError(f"{name} {text!r}: speed {speed!r} is out of range: valid is "
                              f"[-{MAX_SPEED}, {MAX_SPEED}] m/s")
        if not np.isfinite(t) or t < 0:
            raise ConfigError(f"{name} {text!r}: time {t!r} must be a finite time >= 0 s")
        times.append(t)
        speeds.append(speed)
    if times[0] != 0.0:
        raise ConfigError(f"{name} {text!r}: the first command must start at 0 s")
    if any(b <= a for a, b in zip(times, times[1:])):
        raise ConfigError(f"{name} {text!r}: times must increase")
    return Schedule(tuple(times), tuple(speeds))


def stack(schedules: Sequence[Schedule | None]) -> tuple[np.ndarray, np.ndarray]:
    """(times, speeds), each (nsim, K), padded by repeating the last breakpoint far ahead.

    A missing schedule is a zero command.
    """
    width = max((len(s.times) for s in schedules if s is not None), default=1)
    times = np.full((len(schedules), width), np.inf)
    speeds = np.zeros((len(schedules), width))
    times[:, 0] = 0.0
    for i, s in enumerate(schedules):
        if s is None:
            continue
        k = len(s.times)
        times[i, :k], speeds[i, :k] = s.times, s.speeds
        speeds[i, k:] = s.speeds[-1]
    return times, speeds


def batch_command(times: np.ndarray, speeds: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(nsim,) commanded speed at (nsim,) times t from `stack`'s arrays."""
    idx = (times <= t[:, None]).sum(axis=1) - 1
    return speeds[np.arange(len(t)), idx]


def batch_integral(times: np.ndarray, speeds: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(nsim,) desired distance since t = 0 at (nsim,) times t from `stack`'s arrays."""
    ends = np.concatenate([times[:, 1:], np.full((len(t), 1), np.inf)], axis=1)
    with np.errstate(invalid="ignore"):  # padding: inf - inf, a zero-length segment
        spans = np.minimum(np.clip(t[:, None] - times, 0.0, None), ends - times)
    spans = np.nan_to_num(spans, nan=0.0, posinf=0.0)
    return (spans * speeds).sum(axis=1)
