"""Per-stride records: one bounding cycle from one back touchdown to the next.

A touchdown is where the toe's physical contact begins (the log's `contact`) in an
episode the controller takes for a stance; a swing strike does not start a stride,
it is counted in the stride it falls in (`metrics.contact`).
"""

from __future__ import annotations

import numpy as np

from ..control.phase import DOUBLE_STANCE, FLIGHT
from .contact import stance_touchdowns, strikes, swings
from .energetics import STRIDE_KEYS as ENERGY_KEYS


def strides(log: dict[str, np.ndarray], *, strike_list: list[dict] | None = None,
            swing_list: list[dict] | None = None) -> list[dict[str, float]]:
    """One record per bounding cycle, from one back touchdown to the next.

    strike_list, swing_list: `contact.strikes(log)` and `contact.swings(log)`, if
    already computed."""
    t, phase = log["time"], log["phase"]
    if t.size < 2:  # a simulation that stopped at its first tick
        return []
    strike_list = strikes(log) if strike_list is None else strike_list
    swing_list = swings(log) if swing_list is None else swing_list
    back_td, front_td = (t[stance_touchdowns(log, leg)] for leg in range(2))
    rows = []
    dt = np.diff(t, append=t[-1])
    for k in range(len(back_td) - 1):
        t0, t1 = back_td[k], back_td[k + 1]
        i0, i1 = np.searchsorted(t, [t0, t1])
        sl = slice(i0, i1)
        ph = phase[sl]
        fronts = front_td[(front_td >= t0) & (front_td < t1)]
        j_front = np.searchsorted(t, fronts[0]) if fronts.size else None
        rows.append({
            "cycle": k,
            "t_start": float(t0), "t_end": float(t1), "duration_s": float(t1 - t0),
            "distance_m": float(log["com"][i1, 0] - log["com"][i0, 0]),
            "mean_speed_mps": float((log["com"][i1, 0] - log["com"][i0, 0]) / (t1 - t0)),
            "back_touchdown_angle_cmd": float(log["touchdown_angle"][i0, 0]),
            "front_touchdown_angle_cmd": float(log["touchdown_angle"][j_front, 1])
            if j_front is not None else float("nan"),
            "back_touchdown_angle": float(log["leg_angle"][i0, 0]),
            "front_touchdown_angle": float(log["leg_angle"][j_front, 1])
            if j_front is not None else float("nan"),
            "back_stance_s": float(dt[sl][ph == 1].sum()),
            "front_stance_s": float(dt[sl][ph == 2].sum()),
            "double_stance_s": float(dt[sl][ph == DOUBLE_STANCE].sum()),
            "flight_s": float(dt[sl][ph == FLIGHT].sum()),
            "max_abs_pitch_rad": float(np.abs(log["pitch"][sl]).max()),
        })
        rows[-1]["swing_strikes"] = sum(1 for s in strike_list if t0 <= s["t_start"] < t1)
        for leg, name in enumerate(("back", "front")):
            # the clearance of the leg's swings that start within the stride (the
            # lowest of them, if the stride holds several): how close the toe came
            mine = [s["clearance_m"] for s in swing_list
                    if s["leg"] == leg and t0 <= s["t_start"] < t1]
            rows[-1][f"{name}_clearance_m"] = float(min(mine)) if mine else float("nan")
        if "speed_command" in log:
            cmd = float(np.mean(log["speed_command"][sl]))
            rows[-1]["commanded_speed_mps"] = cmd
            rows[-1]["speed_error_mps"] = rows[-1]["mean_speed_mps"] - cmd
    return rows


#: The columns of strides.csv, in order.
STRIDE_COLUMNS = ("cycle", "t_start", "t_end", "duration_s", "distance_m", "mean_speed_mps",
                  "back_touchdown_angle_cmd", "front_touchdown_angle_cmd",
                  "back_touchdown_angle", "front_touchdown_angle", "back_stance_s",
                  "front_stance_s", "double_stance_s", "flight_s", "max_abs_pitch_rad",
                  "commanded_speed_mps", "speed_error_mps", "back_push_end",
                  "front_push_end", "swing_strikes", "back_clearance_m",
                  "front_clearance_m", *ENERGY_KEYS)


def cycle_with_flight(rows: list[dict], k: int) -> int | None:
    """The first cycle from k on (else the last before it) that has a flight phase,
    the cycle a filmstrip of "one bounding cycle" shows; None if no cycle has one."""
    k = min(max(k, 0), len(rows) - 1)
    order = list(range(k, len(rows))) + list(range(k - 1, -1, -1))
    return next((j for j in order if rows[j]["flight_s"] > 0), None)
