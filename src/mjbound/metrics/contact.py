"""What the toes did on the ground, from the log's physical contact: swing strikes and
swing clearance.

A swing strike is a ground contact the controller did not take for a touchdown: an
episode of physical contact (`control.phase.hysteresis`) that begins while the
controller has that leg swinging and during which the leg never enters stance (a
toe stubbing the ground right after lift-off, or a scuff before the touchdown
window). Its impulse is the touch force summed over the episode's samples times the
control period. A leg's swing clearance is the highest its toe gets above the
ground during one swing (controller mode swing and no contact).
"""

from __future__ import annotations

import numpy as np

from ..control.base import STANCE, SWING
from ..control.phase import episodes
from ..robot.model import TOE_RADIUS


def strikes(log: dict[str, np.ndarray]) -> list[dict]:
    """Every swing strike, in time order: {"leg" (0 back, 1 front), "t_start", "t_end"
    (s), "impulse_ns" (N s), "peak_n" (N)}.

    A sample's mode is what the controller chose from that sample's state, so a contact
    first seen at sample a began under the mode of sample a - 1. A toe that comes back
    down before the controller ends its stance is a bounce of that stance, not a strike,
    though the controller ends the stance at the very sample that sees it."""
    t, mode, touch = log["time"], log["leg_mode"], log["touch"]
    dt = np.diff(t, append=t[-1]) if t.size else t
    out = []
    for leg in range(2):
        for a, b in zip(*episodes(log["contact"][:, leg])):
            if mode[max(a - 1, 0), leg] != SWING or np.any(mode[a:b, leg] == STANCE):
                continue
            out.append({"leg": leg, "t_start": float(t[a]),
                        "t_end": float(t[b] if b < t.size else t[-1]),
                        "impulse_ns": float(touch[a:b, leg] @ dt[a:b]),
                        "peak_n": float(touch[a:b, leg].max())})
    return sorted(out, key=lambda s: s["t_start"])


def stance_touchdowns(log: dict[str, np.ndarray], leg: int) -> np.ndarray:
    """Sample indices of the leg's touchdowns: for each stance the controller begins,
    where the physical contact that it began on started (a toe that bounces within
    the stance does not touch down again)."""
    mode = log["leg_mode"][:, leg]
    entries = np.flatnonzero((mode[1:] == STANCE) & (mode[:-1] != STANCE)) + 1
    starts, _ = episodes(log["contact"][:, leg])
    if entries.size == 0 or starts.size == 0:
        return np.zeros(0, dtype=np.int64)
    k = np.searchsorted(starts, entries, side="right") - 1
    return np.unique(starts[k[k >= 0]])


def toe_height(log: dict[str, np.ndarray]) -> np.ndarray:
    """(n, 2) m, each toe's lowest point above the ground (negative: penetration)."""
    return log["toe"][:, :, 1] - TOE_RADIUS


def swings(log: dict[str, np.ndarray]) -> list[dict]:
    """Every swing, in time order: {"leg", "t_start", "t_end", "clearance_m"}, the
    clearance the toe's highest point above the ground in that swing."""
    t, mode = log["time"], log["leg_mode"]
    height = toe_height(log)
    out = []
    for leg in range(2):
        flying = (mode[:, leg] == SWING) & ~log["contact"][:, leg]
        for a, b in zip(*episodes(flying)):
            if b - a < 2:  # a lone sample between contacts is no swing
                continue
            out.append({"leg": leg, "t_start": float(t[a]), "t_end": float(t[b - 1]),
                        "clearance_m": float(height[a:b, leg].max())})
    return sorted(out, key=lambda s: s["t_start"])
