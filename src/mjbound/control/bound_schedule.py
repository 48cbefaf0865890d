"""The bound controller's gain schedule: its searched fields found for several
commands, and on inclines, interpolated linearly at the (ramped) command and the
scenario's incline and held beyond the ends (Wensing & Orin's interpolated gait family).

A schedule file (JSON) holds "points", each a command `speed` (m/s), optionally an
`incline` (rad, the ground slope it was found on; 0 when absent) and the `values` of
bound fields (dotted names) found for it; every point sets the same fields. The level
points (incline 0) make the schedule; a point on an incline sets the gains at its own
speed there, and at a speed where that incline has no point of its own it runs the
level gains, so a slope is searched only where the level gains do not serve it.
`scripts/tools/build_bound_schedule.py` writes the builtin one, `bound_schedule.json`
beside this module, from `scripts/tools/search_bound.py` runs; its provenance is in
the file.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..config.fields import check
from ..config.io import read_json
from ..errors import ConfigError

BUILTIN = Path(__file__).with_name("bound_schedule.json")
#: Packaged schedules by name.
PACKAGED = {"builtin": BUILTIN}

#: The searched bound fields (scripts/tools/search_bound.py).
SEARCHED = ("touchdown_knee", "swing_knee", "touchdown_window", "min_swing", "retract_time",
            "swing_hip_kp", "swing_knee_kp", "stance_knee_kp", "back_thrust", "front_thrust",
            "thrust_limit", "apex_height", "apex_gain", "speed_gain", "pitch_kp", "pitch_kd",
            "back_sweep_torque", "front_sweep_torque", "sweep_speed_gain",
            "sweep_integral_gain")
#: The fields each set was searched under, held fixed (its gains rely on them): the
#: torque limits, the speed integral's clip and the swing hip's pitch-rate gain.
HELD = ("hip_torque_limit", "knee_torque_limit", "speed_integral_limit",
        "swing_hip_rate_gain")
#: The bound fields a schedule may set.
SCHEDULED = SEARCHED + HELD


def held_fields(fixed, defaults=None) -> dict[str, float]:
    """The held fields a search ran under, as its schedule point keeps them
    ("bound.<field>" for each of HELD): the search's fixed `bound.<field>=VALUE` items,
    else `defaults` (dotted names), else the config's own default."""
    from ..config import RunConfig  # here: the config package imports the controllers

    held = {**(defaults or {}), **dict(item.split("=", 1) for item in fixed if "=" in item)}
    own = RunConfig().bound
    return {f"bound.{k}": float(held.get(f"bound.{k}", getattr(own, k))) for k in HELD}


def _where(name: str) -> str:
    return "bound.schedule" + ("" if name in PACKAGED else f" {name!r}")


@dataclasses.dataclass(frozen=True)
class Schedule:
    """A loaded schedule: `values[i, k]` the fields at `inclines[i]` and `speeds[k]`
    (the speeds of every point; an incline's missing speeds hold the level gains)."""

    fields: tuple[str, ...]
    speeds: np.ndarray
    inclines: np.ndarray
    values: np.ndarray

    def on(self, incline: float) -> np.ndarray:
        """(len(speeds), len(fields)) table on one incline: linear between the inclines'
        tables, held beyond the ends."""
        if len(self.inclines) == 1:
            return self.values[0]
        i = int(np.clip(np.searchsorted(self.inclines, incline, side="right") - 1, 0,
                        len(self.inclines) - 2))
        w = float(np.clip((incline - self.inclines[i])
                          / (self.inclines[i + 1] - self.inclines[i]), 0.0, 1.0))
        return self.values[i] * (1 - w) + self.values[i + 1] * w

    def at(self, v: np.ndarray, incline: np.ndarray | float = 0.0) -> np.ndarray:
        """(len(v), len(fields)) values at commands v on inclines `incline` (one per
        command, or one for all): linear in both, held beyond the ends."""
        v = np.asarray(v, dtype=float)
        slope = np.broadcast_to(np.asarray(incline, dtype=float), v.shape)
        out = np.empty((len(v), len(self.fields)))
        for s in np.unique(slope):
            rows = slope == s
            out[rows] = interpolate(self.speeds, self.on(float(s)), v[rows])
        return out


@lru_cache(maxsize=16)
def load(name: str) -> Schedule:
    """A schedule, its fields without their "bound." prefix; name: "builtin" or a path
    to a schedule file."""
    from ..config.sections import BoundGains  # here: the config layer imports control

    where = _where(name)
    data = read_json(PACKAGED.get(name, Path(name)), where)
    points = data.get("points") if isinstance(data, dict) else None
    if not points:
        raise ConfigError(f"{where} has no points")
    known = {f.name: f for f in dataclasses.fields(BoundGains)}
    try:
        fields = tuple(sorted(points[0]["values"]))
        speeds = np.array([float(p["speed"]) for p in points])
        slopes = np.array([float(p.get("incline", 0.0)) for p in points])
        values = np.array([[float(p["values"][f]) for f in fields] for p in points])
        if any(sorted(p["values"]) != list(fields) for p in points):
            raise KeyError("every point must set the same fields")
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise ConfigError(f"{where}: every point needs a speed and the same values "
                          f"({exc!s})") from None
    if not (np.isfinite(speeds).all() and np.isfinite(slopes).all()):
        raise ConfigError(f"{where}: a point's speed or incline is not a number")
    for f in fields:
        section, _, short = f.partition(".")
        if section != "bound" or short not in SCHEDULED:
            raise ConfigError(f"{where}: {f!r} is not a bound field a schedule can set")
        for v in values[:, fields.index(f)]:
            check("bound", known[short], float(v))
    if len(set(zip(speeds.tolist(), slopes.tolist()))) < len(points):
        raise ConfigError(f"{where}: two points have the same speed and incline")
    level = slopes == 0.0
    if not level.any():
        raise ConfigError(f"{where}: no level point (incline 0); the level points make "
                          "the schedule")
    order = np.argsort(speeds[level])
    level_speeds, level_values = speeds[level][order], values[level][order]
    grid = np.unique(speeds)
    inclines = np.unique(slopes)
    table = np.empty((len(inclines), len(grid), len(fields)))
    for i, slope in enumerate(inclines):
        table[i] = interpolate(level_speeds, level_values, grid)
        for k, speed in enumerate(grid):
            own = (slopes == slope) & (speeds == speed)
            if own.any():
                table[i, k] = values[own][0]
    return Schedule(tuple(f.partition(".")[2] for f in fields), grid, inclines, table)


def interpolate(speeds: np.ndarray, values: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(len(v), len(fields)) values at commands v: linear between points, held beyond
    the ends."""
    if len(speeds) == 1:
        return np.repeat(values, len(v), axis=0)
    i = np.clip(np.searchsorted(speeds, v, side="right") - 1, 0, len(speeds) - 2)
    w = np.clip((v - speeds[i]) / (speeds[i + 1] - speeds[i]), 0.0, 1.0)[:, None]
    return values[i] * (1 - w) + values[i + 1] * w


def beyond(name: str, speeds) -> tuple[list[float], float, float]:
    """The commands among speeds (m/s) outside the schedule's sets, and the sets'
    lowest and highest speed: there the bound holds the nearest set, where no regular
    bound was shown."""
    grid = load(name).speeds
    lo, hi = float(grid.min()), float(grid.max())
    return sorted({float(v) for v in speeds if not lo <= float(v) <= hi}), lo, hi


def values_at(name: str, speed: float, incline: float = 0.0) -> dict[str, float]:
    """A schedule's fields at one command and incline, as dotted config values
    ("bound.<field>"): what the controller runs at a constant command, to hold with
    bound.schedule none."""
    schedule = load(name)
    row = schedule.at(np.array([float(speed)]), float(incline))[0]
    return {f"bound.{f}": float(x) for f, x in zip(schedule.fields, row)}
