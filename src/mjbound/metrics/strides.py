"""Per-stride records: one bounding cycle from one back touchdown to the next.

A touchdown is where a stance's first contact begins, dated to the physics step
(`metrics.contact`); a swing strike does not start a stride, it is counted in the
stride it falls in, and so are the touchdown bounces of the stances that touch down
in it. Phase times come from every physics step; the other figures from the samples,
the positions and angles interpolated to the touchdowns' times.
"""

from __future__ import annotations

import numpy as np

from .contact import Contacts, contacts, swings
from .energetics import STRIDE_KEYS as ENERGY_KEYS


def strides(log: dict[str, np.ndarray], *, found: Contacts | None = None,
            swing_list: list[dict] | None = None) -> list[dict[str, float]]:
    """One record per bounding cycle, from one back touchdown to the next.

    found, swing_list: `contact.contacts(log)` and `contact.swings(log)`, if already
    computed."""
    t = log["time"]
    if t.size < 2:  # a simulation that stopped at its first tick
        return []
    found = contacts(log) if found is None else found
    swing_list = swings(log) if swing_list is None else swing_list
    back_td, front_td = found.touchdowns(0), found.touchdowns(1)
    at = lambda x, when: float(np.interp(when, t, x))  # noqa: E731
    command = lambda when: int(np.clip(np.searchsorted(t, when, side="right") - 1,  # noqa: E731
                                       0, t.size - 1))
    com = log["com"][:, 0]
    rows = []
    for k in range(len(back_td) - 1):
        t0, t1 = back_td[k], back_td[k + 1]
        i0, i1 = np.searchsorted(t, [t0, t1])
        fronts = front_td[(front_td >= t0) & (front_td < t1)]
        phases = found.phase_times(t0, t1)
        distance = at(com, t1) - at(com, t0)
        rows.append({
            "cycle": k,
            "t_start": float(t0), "t_end": float(t1), "duration_s": float(t1 - t0),
            "distance_m": distance,
            "mean_speed_mps": distance / (t1 - t0),
            "back_touchdown_angle_cmd": float(log["touchdown_angle"][command(t0), 0]),
            "front_touchdown_angle_cmd": float(log["touchdown_angle"][command(fronts[0]), 1])
            if fronts.size else float("nan"),
            "back_touchdown_angle": at(log["leg_angle"][:, 0], t0),
            "front_touchdown_angle": at(log["leg_angle"][:, 1], fronts[0])
            if fronts.size else float("nan"),
            "back_stance_s": phases["back_stance"],
            "front_stance_s": phases["front_stance"],
            "double_stance_s": phases["double_stance"],
            "flight_s": phases["flight"],
            "max_abs_pitch_rad": float(np.abs(log["pitch"][i0:max(i1, i0 + 1)]).max()),
        })
        rows[-1]["swing_strikes"] = sum(1 for s in found.strikes if t0 <= s["t_start"] < t1)
        rows[-1]["touchdown_bounces"] = found.bounces(t0, t1)
        for leg, name in enumerate(("back", "front")):
            # the clearance of the leg's swings that start within the stride (the
            # lowest of them, if the stride holds several): how close the toe came
            mine = [s["clearance_m"] for s in swing_list
                    if s["leg"] == leg and t0 <= s["t_start"] < t1]
            rows[-1][f"{name}_clearance_m"] = float(min(mine)) if mine else float("nan")
        if "speed_command" in log:
            cmd = float(np.mean(log["speed_command"][i0:max(i1, i0 + 1)]))
            rows[-1]["commanded_speed_mps"] = cmd
            rows[-1]["speed_error_mps"] = rows[-1]["mean_speed_mps"] - cmd
    return rows


#: The columns of strides.csv, in order.
STRIDE_COLUMNS = ("cycle", "t_start", "t_end", "duration_s", "distance_m", "mean_speed_mps",
                  "back_touchdown_angle_cmd", "front_touchdown_angle_cmd",
                  "back_touchdown_angle", "front_touchdown_angle", "back_stance_s",
                  "front_stance_s", "double_stance_s", "flight_s", "max_abs_pitch_rad",
                  "commanded_speed_mps", "speed_error_mps", "back_push_end",
                  "front_push_end", "swing_strikes", "touchdown_bounces", "back_clearance_m",
                  "front_clearance_m", *ENERGY_KEYS)


def cycle_with_flight(rows: list[dict], k: int) -> int | None:
    """The first cycle from k on (else the last before it) that has a flight phase,
    the cycle a filmstrip of "one bounding cycle" shows; None if no cycle has one."""
    k = min(max(k, 0), len(rows) - 1)
    order = list(range(k, len(rows))) + list(range(k - 1, -1, -1))
    return next((j for j in order if rows[j]["flight_s"] > 0), None)
