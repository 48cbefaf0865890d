"""A run's summary: distance, speed, cycles, phase fractions, regularity and tracking
figures, from its log and stride records.

Everything here is post-processing of what the loop recorded, so any run (single or
batch) gives the same figures from the same samples.
"""

from __future__ import annotations

import numpy as np

from ..config import RunConfig
from ..config.commands import parse
from .contact import Contacts, contacts, swings

#: A stride is on its command within this relative error (+-10 %).
TRACKING_TOLERANCE = 0.10
#: A segment has settled only if at least this many strides follow, all on command:
#: otherwise any segment whose last stride happens to be on command would "settle".
MIN_SETTLED_STRIDES = 5
#: The windowed tracking figures average the speed over this many strides (distance
#: over time): what a chaotic bound can hold when single strides cannot (docs/tracking).
SPEED_WINDOW_STRIDES = 4


def _settle(ok: list[bool]) -> int | None:
    """First index from which every later entry is true, with MIN_SETTLED_STRIDES left."""
    for k in range(len(ok) - MIN_SETTLED_STRIDES + 1):
        if all(ok[k:]):
            return k
    return None


def tracking_summary(rows: list[dict], command: str,
                     tolerance: float = TRACKING_TOLERANCE) -> dict:
    """How well the per-stride mean speed tracked a speed command.

    For each constant segment of the command, the strides that start in it are taken
    in order; the segment has settled at the first stride from which every later
    stride of the segment is within `tolerance` of the command, provided at least
    MIN_SETTLED_STRIDES strides are left from there (staying is shown, not assumed).

    The same on the mean speed over SPEED_WINDOW_STRIDES consecutive strides of the
    segment (window k ends at stride k; the first full window is stride W - 1):
    `window_settle_strides`. `on_command_share` is the share of a segment's strides
    from its 5th on within tolerance.

    Returns {"settle_strides": the largest over segments of the strides before
    settling (None if a segment never settles), "speed_rms_error_mps": RMS speed
    error of the settled strides (None if none), "window_settle_strides" (likewise),
    "segments": [{"t_start", "speed_mps", "strides", "settle_strides",
    "rms_error_mps", "window_settle_strides", "on_command_share"}]}.
    """
    schedule = parse(command, name="scenario.speed_command")
    if schedule is None:
        return {"settle_strides": None, "speed_rms_error_mps": None,
                "window_settle_strides": None, "segments": []}
    ends = schedule.times[1:] + (float("inf"),)
    segments, settled_errors = [], []
    w = SPEED_WINDOW_STRIDES
    for t0, t1, v in zip(schedule.times, ends, schedule.speeds):
        seg = [r for r in rows if t0 <= r["t_start"] < t1]
        ok = [abs(r["mean_speed_mps"] - v) <= tolerance * abs(v) for r in seg]
        settle = _settle(ok)
        errors = [r["mean_speed_mps"] - v for r in seg[settle:]] if settle is not None else []
        settled_errors += errors
        span = np.array([r["t_end"] - r["t_start"] for r in seg])
        dist = np.cumsum(np.r_[0.0, span * [r["mean_speed_mps"] for r in seg]])
        time = np.cumsum(np.r_[0.0, span])
        windowed = (dist[w:] - dist[:-w]) / (time[w:] - time[:-w]) if len(seg) >= w else []
        window_settle = _settle([abs(m - v) <= tolerance * abs(v) for m in windowed])
        later = ok[4:]
        segments.append({"t_start": t0, "speed_mps": v, "strides": len(seg),
                         "settle_strides": settle,
                         "rms_error_mps": float(np.sqrt(np.mean(np.square(errors))))
                         if errors else None,
                         "window_settle_strides": None if window_settle is None
                         else window_settle + w - 1,
                         "on_command_share": float(np.mean(later)) if later else None})
    present = [s for s in segments if s["strides"]]

    def worst(key):
        values = [s[key] for s in present]
        return None if (not values or None in values) else max(values)

    return {"settle_strides": worst("settle_strides"),
            "speed_rms_error_mps": float(np.sqrt(np.mean(np.square(settled_errors))))
            if settled_errors else None,
            "window_settle_strides": worst("window_settle_strides"),
            "segments": segments}


def _cv(values: list[float]) -> float | None:
    """Coefficient of variation of a run's late strides (None for fewer than 3): 0 for
    a period-one gait."""
    v = np.asarray(values, dtype=float)
    if v.size < 3 or v.mean() == 0:
        return None
    return float(v.std() / abs(v.mean()))


def summarize(config: RunConfig, log: dict[str, np.ndarray], rows: list[dict], *,
              status: str, reason: str, t_end: float, sim_steps: int,
              wall_time_s: float, push_end_consistency: float | None = None,
              found: Contacts | None = None,
              swing_list: list[dict] | None = None) -> dict:
    """The machine-readable summary of one run (summary.json, `--json`).

    The regularity figures (stride period and speed CV, and `push_end_consistency`,
    from `metrics.push_ends.rule_consistency`) use the strides after the first
    quarter. Phase fractions, strikes and bounces come from every physics step.
    found, swing_list: `contact.contacts(log)`, `contact.swings(log)`."""
    found = contacts(log) if found is None else found
    strike_list = found.strikes
    swing_list = swings(log) if swing_list is None else swing_list
    # the worse leg's median swing clearance: the leg whose toe comes closest
    per_leg = [[s["clearance_m"] for s in swing_list if s["leg"] == leg] for leg in range(2)]
    clearance = min((float(np.median(c)) for c in per_leg if c), default=None)
    t = log["time"]
    duration = float(t[-1] - t[0]) if t.size > 1 else 0.0
    distance = float(log["com"][-1, 0] - log["com"][0, 0]) if t.size else 0.0
    phases = found.phase_times(float(t[0]), float(t[-1])) if t.size > 1 else None
    covered = duration if duration > 0 else 1.0
    cycles = len(rows)
    bound_cycles = sum(1 for r in rows if r["back_stance_s"] > 0 and r["front_stance_s"] > 0)
    span = rows[-1]["t_end"] - rows[0]["t_start"] if rows else 0.0
    tracking = tracking_summary(rows, config.scenario.speed_command)
    late = [r for r in rows if r["t_start"] >= float(t_end) / 4]
    return {
        "status": status,
        "reason": reason,
        "t_end_s": float(t_end),
        "duration_s": duration,
        "distance_m": distance,
        "mean_speed_mps": distance / duration if duration > 0 else 0.0,
        "cycles": cycles,
        "stride_frequency_hz": cycles / span if span > 0 else 0.0,
        "bound_cycle_fraction": bound_cycles / cycles if cycles else 0.0,
        "double_stance_fraction": phases["double_stance"] / covered if phases else 0.0,
        "flight_fraction": phases["flight"] / covered if phases else 0.0,
        "max_abs_pitch_rad": float(np.abs(log["pitch"]).max()) if t.size else 0.0,
        "swing_strikes": len(strike_list),
        "swing_strike_impulse_ns": float(sum(s["impulse_ns"] for s in strike_list)),
        "swing_strike_peak_n": max((s["peak_n"] for s in strike_list), default=0.0),
        "touchdown_bounces": found.bounces(-np.inf, np.inf),
        "median_swing_clearance_m": clearance,
        "stride_period_cv": _cv([r["duration_s"] for r in late]),
        "stride_speed_cv": _cv([r["mean_speed_mps"] for r in late]),
        "push_end_consistency": push_end_consistency,
        "incline_rad": config.scenario.incline,
        "speed_command": config.scenario.speed_command,
        "settle_strides": tracking["settle_strides"],
        "speed_rms_error_mps": tracking["speed_rms_error_mps"],
        "window_settle_strides": tracking["window_settle_strides"],
        "tracking_segments": tracking["segments"],
        "sim_steps": int(sim_steps),
        "wall_time_s": float(wall_time_s),
        "config": config.to_dict(),
    }
