"""Chatter of a joint command: how often it flips between its two limits from one
control tick to the next while its leg is in stance. A sampled-data loop whose gain is
too high for its tick does this (bang-bang at the tick rate): the toe then hammers the
floor, and the stride map is rough at the scale of a tick."""

from __future__ import annotations

import numpy as np

LEGS = ("back", "front")


def limit_flips(log: dict, joint: str = "knee", limit: float = 100.0) -> int:
    """Ticks at which a stance `joint` command goes from one limit to the other."""
    names = [str(n) for n in log["actuator_names"]]
    flips = 0
    for k, leg in enumerate(LEGS):
        u = log["ctrl"][:, names.index(f"{leg}_{joint}")]
        stance = log["leg_mode"][:, k] == 1
        at = np.abs(u) >= limit - 1e-9
        flips += int(np.sum(at[1:] & at[:-1] & (np.sign(u[1:]) != np.sign(u[:-1]))
                            & stance[1:] & stance[:-1]))
    return flips
