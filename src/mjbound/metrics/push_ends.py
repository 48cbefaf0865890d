"""Which rule ended each push, counted per stride and per run, from the events the
controller itself recorded (log key `push_end`, `control.base.PUSH_ENDS`).

A gait whose stances end by different rules from stride to stride switches between
branches of its return map; only gaits that keep one rule are regular (docs/analysis).
"""

from __future__ import annotations

import numpy as np

from ..control.base import PUSH_ENDS


def push_end_events(log: dict[str, np.ndarray]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per leg (back, front): (times (m,) s, bit masks (m,) int) of each push's end, as
    the controller reported them (bit k of a mask is PUSH_ENDS[k])."""
    ends, t = log["push_end"], log["time"]
    out = []
    for leg in range(2):
        ticks = np.flatnonzero(ends[:, leg])
        out.append((t[ticks], ends[ticks, leg].astype(np.int64)))
    return out


def push_ends(log: dict[str, np.ndarray], *, after: float = 0.0,
              events=None) -> dict[str, dict[str, int]]:
    """Which rule ended each stance of each leg from `after` on, counted per leg (a
    stance that several rules ended counts for each), and "stances", the number of
    stances. events: `push_end_events(log)`, if already computed."""
    if events is None:
        events = push_end_events(log)
    out = {}
    for name, (times, masks) in zip(("back", "front"), events):
        masks = masks[times >= after]
        out[name] = {rule: int(np.count_nonzero(masks & (1 << k)))
                     for k, rule in enumerate(PUSH_ENDS)} | {"stances": int(masks.size)}
    return out


def stride_push_ends(rows: list[dict], events) -> None:
    """Add `back_push_end` and `front_push_end` (bit masks of PUSH_ENDS, OR over the
    stance ends within the stride; 0 if none) to per-stride records, in place."""
    for leg, (times, masks) in zip(("back", "front"), events):
        for row in rows:
            inside = masks[(times >= row["t_start"]) & (times < row["t_end"])]
            row[f"{leg}_push_end"] = int(np.bitwise_or.reduce(inside)) if inside.size else 0


def rule_consistency(ends: dict[str, dict[str, int]]) -> float:
    """The smaller over the legs of the share of stances that the leg's most frequent
    rule ended (1: every stance of both legs ends the same way)."""
    shares = [max(c[r] for r in PUSH_ENDS) / c["stances"] for c in ends.values()
              if c["stances"]]
    return float(min(shares)) if shares else float("nan")
