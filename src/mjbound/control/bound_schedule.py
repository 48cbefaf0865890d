"""The bound controller's gain schedule: its searched fields found for several
commands, interpolated linearly at the (ramped) command and held beyond the ends
(Wensing & Orin's interpolated gait family).

A schedule file (JSON) holds "points", each a command `speed` (m/s) and the `values`
of bound fields (dotted names) found for it; every point sets the same fields.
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
#: The bound fields a schedule may set: the searched ones, and the torque limits and
#: speed-integral clip each set was searched under (its gains rely on them).
SCHEDULED = SEARCHED + ("hip_torque_limit", "knee_torque_limit", "speed_integral_limit")


def _where(name: str) -> str:
    return "bound.schedule" + ("" if name in PACKAGED else f" {name!r}")


@lru_cache(maxsize=16)
def load(name: str) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    """(fields, speeds (K,), values (K, len(fields))) of a schedule, sorted by speed,
    fields without their "bound." prefix; name: "builtin" or a path to a schedule file."""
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
        values = np.array([[float(p["values"][f]) for f in fields] for p in points])
        if any(sorted(p["values"]) != list(fields) for p in points):
            raise KeyError("every point must set the same fields")
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"{where}: every point needs a speed and the same values "
                          f"({exc!s})") from None
    for f in fields:
        section, _, short = f.partition(".")
        if section != "bound" or short not in SCHEDULED:
            raise ConfigError(f"{where}: {f!r} is not a bound field a schedule can set")
        for v in values[:, fields.index(f)]:
            check("bound", known[short], float(v))
    order = np.argsort(speeds)
    speeds, values = speeds[order], values[order]
    if np.any(np.diff(speeds) <= 0):
        raise ConfigError(f"{where}: two points have the same speed")
    return tuple(f.partition(".")[2] for f in fields), speeds, values


def interpolate(speeds: np.ndarray, values: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(len(v), len(fields)) values at commands v: linear between points, held beyond
    the ends."""
    if len(speeds) == 1:
        return np.repeat(values, len(v), axis=0)
    i = np.clip(np.searchsorted(speeds, v, side="right") - 1, 0, len(speeds) - 2)
    w = np.clip((v - speeds[i]) / (speeds[i + 1] - speeds[i]), 0.0, 1.0)[:, None]
    return values[i] * (1 - w) + values[i + 1] * w


def values_at(name: str, speed: float) -> dict[str, float]:
    """A schedule's fields at one command, as dotted config values ("bound.<field>"):
    what the controller runs at a constant command, to hold with bound.schedule none."""
    fields, speeds, values = load(name)
    row = interpolate(speeds, values, np.array([float(speed)]))[0]
    return {f"bound.{f}": float(x) for f, x in zip(fields, row)}
