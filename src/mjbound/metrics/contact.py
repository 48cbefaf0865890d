"""What the toes did on the ground, from every physics step: contacts, stances with
their touchdown bounces, swing strikes, phase times and swing clearance.

Every contact of a toe (`contact_steps.contact_episodes`, dated to the physics step)
belongs to a stance or is a swing strike. A stance the controller begins (its leg mode
turning to stance at a tick) began on the contact in progress there or last ended
before it; its touchdown is that contact's start, unless contacts just before it
(starting less than BOUNCE_GAP before it, begun in swing, the leg never in stance
during them) were the toe's first landing: then the first of them. Contacts that
begin while the leg is in stance or unloading belong to that stance too. A stance's
touchdown `bounces` are its contacts before its longest one: the toe landed, left and
landed again before it settled; contacts after the longest are the toe's drag as it
lifts off. Its lift-off is the end of its last contact.

A swing strike is a contact of no stance that begins while the controller has that
leg swinging and during which the leg never enters stance (a toe stubbing the ground
after lift-off, or a scuff well before the touchdown), together with the strike
contacts that follow it less than BOUNCE_GAP apart (a toe dragged along the ground
touches it again and again: one strike, its `contacts` counted). A sample's mode is what the
controller chose at that tick, so a contact beginning between two ticks began under
the earlier tick's mode, and a tick sees the contact of the step before it.

A leg's swing clearance is the highest its toe gets above the ground during one swing
(controller mode swing, the toe out of contact at the sample and in the interval after it).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..control.base import STANCE, SWING
from ..control.phase import episodes
from ..robot.model import TOE_RADIUS
from .contact_steps import contact_episodes

#: s: contacts of a toe that start this close before a stance's contact are its
#: landing (the toe rebounding), not a strike; strike contacts this close together
#: are one strike.
BOUNCE_GAP = 0.02


@dataclass
class Contacts:
    """A log's contacts, per leg (back, front): `episodes` (contact_episodes),
    `stances` and `strikes` (lists of dicts, time order), and the contact intervals of
    both toes at once (`both`)."""

    episodes: list[dict[str, np.ndarray]]
    stances: list[list[dict]]
    strikes: list[dict]
    both: tuple[np.ndarray, np.ndarray]

    def touchdowns(self, leg: int) -> np.ndarray:
        """(m,) s, the touchdown times of the leg's stances."""
        return np.array([s["t_touchdown"] for s in self.stances[leg]], float)

    def phase_times(self, a: float, b: float) -> dict[str, float]:
        """Seconds of each phase within [a, b): "back_stance" (back toe only),
        "front_stance", "double_stance", "flight"."""
        back, front = (_measure(e["start"], e["end"], a, b) for e in self.episodes)
        both = _measure(*self.both, a, b)
        return {"back_stance": back - both, "front_stance": front - both,
                "double_stance": both, "flight": max(b - a - (back + front - both), 0.0)}

    def bounces(self, a: float, b: float) -> int:
        """Touchdown bounces of the stances whose touchdown falls within [a, b)."""
        return sum(s["bounces"] for leg in self.stances for s in leg
                   if a <= s["t_touchdown"] < b)


def _measure(starts: np.ndarray, ends: np.ndarray, a: float, b: float) -> float:
    """Total length of the intervals [starts, ends) within [a, b)."""
    return float(np.clip(np.minimum(ends, b) - np.maximum(starts, a), 0.0, None).sum())


def _intersect(s1, e1, s2, e2) -> tuple[np.ndarray, np.ndarray]:
    """The intersection of two sorted lists of disjoint intervals."""
    i = j = 0
    out_s, out_e = [], []
    while i < len(s1) and j < len(s2):
        lo, hi = max(s1[i], s2[j]), min(e1[i], e2[j])
        if hi > lo:
            out_s.append(lo)
            out_e.append(hi)
        if e1[i] < e2[j]:
            i += 1
        else:
            j += 1
    return np.array(out_s, float), np.array(out_e, float)


def _leg(log: dict[str, np.ndarray], leg: int):
    ep = contact_episodes(log, leg)
    mode = log["leg_mode"][:, leg]
    t = log["time"]
    count = ep["start"].size
    began = mode[ep["k_start"]] if count else np.zeros(0, mode.dtype)
    # ticks k_start + 1 .. k_end saw the contact (each tick reads the step before it)
    stance_ticks = np.flatnonzero(mode == STANCE)
    lo = np.searchsorted(stance_ticks, ep["k_start"] + 1)
    hi = np.searchsorted(stance_ticks, ep["k_end"], side="right")
    saw_stance = hi > lo
    owner = np.full(count, -1, dtype=np.int64)
    entries = np.flatnonzero((mode[1:] == STANCE) & (mode[:-1] != STANCE)) + 1
    swing_ticks = np.flatnonzero(mode == SWING)
    stances = []
    for entry in entries:
        j = int(np.searchsorted(ep["k_start"], entry - 1, side="right")) - 1
        if j < 0 or owner[j] >= 0:
            continue
        s = len(stances)
        owner[j] = s
        first = j
        while (first > 0 and owner[first - 1] < 0 and began[first - 1] == SWING
               and not saw_stance[first - 1]
               and ep["start"][j] - ep["start"][first - 1] < BOUNCE_GAP):
            first -= 1
            owner[first] = s
        k = np.searchsorted(swing_ticks, entry)
        until = swing_ticks[k] if k < swing_ticks.size else t.size
        last = j
        while last + 1 < count and owner[last + 1] < 0 and ep["k_start"][last + 1] < until:
            last += 1
            owner[last] = s
        longest = first + int(np.argmax(ep["end"][first:last + 1] - ep["start"][first:last + 1]))
        stances.append({"leg": leg, "t_touchdown": float(ep["start"][first]),
                        "t_liftoff": float(ep["end"][last]), "bounces": longest - first,
                        "contacts": last - first + 1, "entry": int(entry)})
    strikes: list[dict] = []
    for i in np.flatnonzero((owner < 0) & (began == SWING) & ~saw_stance):
        last = strikes[-1] if strikes else None
        if (last is not None and last["leg"] == leg and last["_last"] == i - 1
                and ep["start"][i] - last["t_end"] < BOUNCE_GAP):
            last.update(t_end=float(ep["end"][i]), _last=i, contacts=last["contacts"] + 1,
                        impulse_ns=last["impulse_ns"] + float(ep["impulse_ns"][i]),
                        peak_n=max(last["peak_n"], float(ep["peak_n"][i])))
            continue
        strikes.append({"leg": leg, "t_start": float(ep["start"][i]),
                        "t_end": float(ep["end"][i]), "impulse_ns": float(ep["impulse_ns"][i]),
                        "peak_n": float(ep["peak_n"][i]), "contacts": 1, "_last": i})
    for strike in strikes:
        del strike["_last"]
    return ep, stances, strikes


def contacts(log: dict[str, np.ndarray]) -> Contacts:
    """Every contact of the log, sorted into stances and swing strikes."""
    legs = [_leg(log, leg) for leg in range(2)]
    eps = [x[0] for x in legs]
    both = _intersect(eps[0]["start"], eps[0]["end"], eps[1]["start"], eps[1]["end"])
    return Contacts(eps, [x[1] for x in legs],
                    sorted(legs[0][2] + legs[1][2], key=lambda s: s["t_start"]), both)


def strikes(log: dict[str, np.ndarray]) -> list[dict]:
    """Every swing strike, in time order: {"leg" (0 back, 1 front), "t_start", "t_end"
    (s, physics-step times), "impulse_ns" (N s), "peak_n" (N), "contacts" (the toe's
    contacts in it)}."""
    return contacts(log).strikes


def stance_touchdowns(log: dict[str, np.ndarray], leg: int) -> np.ndarray:
    """(m,) s, the touchdown times of the leg's stances, dated to the physics step (a
    toe that bounces does not touch down again)."""
    return contacts(log).touchdowns(leg)


def toe_height(log: dict[str, np.ndarray]) -> np.ndarray:
    """(n, 2) m, each toe's lowest point above the ground (negative: penetration)."""
    return log["toe"][:, :, 1] - TOE_RADIUS


def swings(log: dict[str, np.ndarray]) -> list[dict]:
    """Every swing, in time order: {"leg", "t_start", "t_end", "clearance_m"}, the
    clearance the toe's highest point above the ground in that swing."""
    t, mode = log["time"], log["leg_mode"]
    height = toe_height(log)
    touched = log["contact"] | (log["contact_time"] > 0)
    out = []
    for leg in range(2):
        flying = (mode[:, leg] == SWING) & ~touched[:, leg]
        for a, b in zip(*episodes(flying)):
            if b - a < 2:  # a lone sample between contacts is no swing
                continue
            out.append({"leg": leg, "t_start": float(t[a]), "t_end": float(t[b - 1]),
                        "clearance_m": float(height[a:b, leg].max())})
    return sorted(out, key=lambda s: s["t_start"])
