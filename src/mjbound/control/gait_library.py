"""The tracking controller's gait library: open-loop gaits found for several speeds,
interpolated at a commanded speed.

A library file (JSON) holds entries, each the gait fields (`FIELDS`) of one open-loop
gait and the mean speed that gait actually runs at (`speed`, measured, not its
search target). `scripts/tools/build_gait_library.py` makes the builtin one,
`gait_library.json` beside this module, by `mjbound search-gait --space effort` for each
target speed; its provenance is recorded in the file.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Sequence

import numpy as np

from .. import config as cfg
from ..config.io import read_json
from ..errors import ConfigError

BUILTIN = Path(__file__).with_name("gait_library.json")

#: The gait fields a library entry sets, per leg (back, front).
PER_LEG = ("touchdown_angle", "touchdown_knee", "swing_knee", "hip_torque", "knee_torque")
FIELDS = tuple(f"gait.{leg}_{name}" for name in PER_LEG for leg in ("back", "front")) + (
    "gait.touchdown_window",)


@lru_cache(maxsize=16)
def _read(name: str) -> dict:
    """A library file's parsed JSON; name: "builtin" or a path."""
    data = read_json(BUILTIN if name == "builtin" else Path(name), _where(name))
    return data if isinstance(data, dict) else {}


def _where(name: str) -> str:
    return "tracking.library" + ("" if name == "builtin" else f" {name!r}")


@lru_cache(maxsize=16)
def load(name: str) -> tuple[np.ndarray, np.ndarray]:
    """(speeds (K,), values (K, len(FIELDS))) of a library, sorted by speed.

    name: "builtin" or a path to a library JSON file.
    """
    data, where = _read(name), _where(name)
    entries = data.get("entries")
    if not entries:
        raise ConfigError(f"{where} has no entries")
    try:
        speeds = np.array([float(e["speed"]) for e in entries])
        values = np.array([[float(e["values"][f]) for f in FIELDS] for e in entries])
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"{where}: every entry needs a speed and values for "
                          f"{', '.join(FIELDS)} ({exc!r} is missing or bad)") from None
    order = np.argsort(speeds)
    speeds, values = speeds[order], values[order]
    if np.any(np.diff(speeds) <= 0):
        raise ConfigError(f"{where}: two entries have the same speed")
    return speeds, values


def resolve(config):
    """The config a run simulates: for the tracking controller with `tracking.base =
    library`, the config with its library's base values (the set-up the library's
    gaits were found on); any other config unchanged."""
    if config.scenario.controller != "tracking" or config.tracking.base != "library":
        return config
    base = _read(config.tracking.library).get("base")
    return cfg.replace(config, base) if isinstance(base, dict) and base else config


def stack(names: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """Per-simulation libraries padded to one width: speeds (nsim, K), values (nsim, K, F)."""
    libs = [load(n) for n in names]
    width = max(len(s) for s, _ in libs)
    speeds = np.zeros((len(libs), width))
    values = np.zeros((len(libs), width, len(FIELDS)))
    for i, (s, v) in enumerate(libs):
        k = len(s)
        speeds[i, :k], values[i, :k] = s, v
        # Padding repeats the last entry a little further on (flat extrapolation).
        speeds[i, k:] = s[-1] + np.arange(1, width - k + 1)
        values[i, k:] = v[-1]
    return speeds, values


def interpolate(speeds: np.ndarray, values: np.ndarray, v: np.ndarray) -> np.ndarray:
    """(nsim, F) gait fields at speeds v (nsim,): piecewise linear, flat outside."""
    n, k = speeds.shape
    if k == 1:
        return values[:, 0].copy()
    idx = np.clip((speeds <= v[:, None]).sum(axis=1) - 1, 0, k - 2)
    rows = np.arange(n)
    s0, s1 = speeds[rows, idx], speeds[rows, idx + 1]
    w = np.clip((v - s0) / (s1 - s0), 0.0, 1.0)[:, None]
    return (1 - w) * values[rows, idx] + w * values[rows, idx + 1]
