"""From a raw log to the documented log arrays, per-stride records and the summary.

Everything here is post-processing of what the loop recorded, so any run (single or
batch) gives the same figures from the same samples.
"""

from __future__ import annotations

import copy

import mujoco
import numpy as np

from .config import RunConfig
from .model import LEGS, Layout
from .phase import DOUBLE_STANCE, FLIGHT, backdate, contact_events, phase_code

#: The keys of log.npz, with their shapes and units (n samples, one per control tick).
LOG_KEYS = {
    "time": "(n,) s, simulation time of the sample",
    "com": "(n, 2) m, whole-robot centre of mass along and normal to the ground",
    "com_vel": "(n, 2) m/s, its velocity along and normal to the ground",
    "pitch": "(n,) rad, trunk pitch relative to the ground, nose up positive (paper: theta)",
    "back_hip": "(n,) rad, back hip angle, toe forward positive (paper: theta1)",
    "back_knee": "(n,) rad, back knee flexion (paper: theta2)",
    "front_hip": "(n,) rad, front hip angle, toe forward positive (paper: theta3)",
    "front_knee": "(n,) rad, front knee flexion (paper: theta4)",
    "back_spring_length": "(n,) m, back lower-link length l2",
    "front_spring_length": "(n,) m, front lower-link length l2",
    "leg_angle": "(n, 2) rad, hip-to-toe line from the ground normal, toe ahead positive",
    "toe": "(n, 2, 2) m, toe positions (back, front) along and normal to the ground",
    "touch": "(n, 2) N, raw touch-sensor forces (back, front)",
    "contact": "(n, 2) bool, contact (back, front): the online filter's accepted changes, "
               "each back-dated to where its force crossing began",
    "contact_online": "(n, 2) bool, the online filter's contact, as the controller saw it",
    "phase": "(n,) int8, 0 flight, 1 back stance, 2 front stance, 3 double stance",
    "leg_mode": "(n, 2) int8, controller's leg mode: 0 swing, 1 stance (torques on), 2 unload",
    "touchdown_angle": "(n, 2) rad, touchdown angle the flight servo aims at",
    "ctrl": "(n, nu) actuator commands held until the next sample (N m; servo switches 0-1)",
    "speed_command": "(n,) m/s, commanded forward speed (NaN without a command)",
    "actuator_names": "(nu,) str, names of the ctrl columns",
    "qpos": "(n, nq) generalised positions (MuJoCo order)",
    "qvel": "(n, nv) generalised velocities",
    "state": "(n, nstate) MuJoCo's mjSTATE_INTEGRATION state at the sample, controls "
             "included: replays any tick exactly (energetics)",
}


def derive_log(model: mujoco.MjModel, raw: dict[str, np.ndarray], *, touch_on: float,
               touch_off: float) -> dict[str, np.ndarray]:
    """The documented log (LOG_KEYS) from the recorder's raw samples of one simulation.

    touch_on, touch_off: N, the phase detector's thresholds (gait.touch_on/off).
    """
    layout = Layout.of(model)
    data = mujoco.MjData(model)
    n = raw["time"].shape[0]
    trunk = model.body("trunk").id
    toe_sites = [model.site(f"{leg}_toe").id for leg in LEGS]
    thighs = [model.body(f"{leg}_thigh").id for leg in LEGS]
    com = np.zeros((n, 3))
    com_vel = np.zeros((n, 3))
    toe = np.zeros((n, 2, 3))
    hip = np.zeros((n, 2, 3))
    for i in range(n):
        data.qpos[:], data.qvel[:] = raw["qpos"][i], raw["qvel"][i]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_comVel(model, data)
        mujoco.mj_subtreeVel(model, data)
        com[i], com_vel[i] = data.subtree_com[trunk], data.subtree_linvel[trunk]
        toe[i], hip[i] = data.site_xpos[toe_sites], data.xpos[thighs]
    # Express in the slope frame: x along the ground, z along its normal.
    slope = model.body("slope").id
    mujoco.mj_kinematics(model, data)
    rot, origin = data.xmat[slope].reshape(3, 3), data.xpos[slope]
    to_ground = lambda p: ((p - origin) @ rot)[..., [0, 2]]  # noqa: E731
    qpos = raw["qpos"]
    contact = backdate(raw["touch"], raw["contact"], touch_on, touch_off)
    lower0 = -model.site("back_toe").pos[2]  # nominal l2: the toe's offset at zero slide
    out = {
        "time": raw["time"],
        "com": to_ground(com),
        "com_vel": (com_vel @ rot)[:, [0, 2]],
        "pitch": qpos[:, layout.pitch],
        "back_hip": qpos[:, layout.hip[0]], "back_knee": qpos[:, layout.knee[0]],
        "front_hip": qpos[:, layout.hip[1]], "front_knee": qpos[:, layout.knee[1]],
        "back_spring_length": lower0 + qpos[:, layout.spring[0]],
        "front_spring_length": lower0 + qpos[:, layout.spring[1]],
        "toe": to_ground(toe),
        "touch": raw["touch"], "contact": contact, "contact_online": raw["contact"],
        "phase": phase_code(contact),
        "leg_mode": raw["mode"], "touchdown_angle": raw["touchdown_angle"],
        "ctrl": raw["ctrl"],
        "actuator_names": np.array([model.actuator(i).name for i in range(model.nu)]),
        "qpos": qpos, "qvel": raw["qvel"], "state": raw["state"],
    }
    rel = out["toe"] - to_ground(hip)
    out["leg_angle"] = np.arctan2(rel[..., 0], -rel[..., 1])
    return out


def strides(log: dict[str, np.ndarray]) -> list[dict[str, float]]:
    """One record per bounding cycle, from one back touchdown to the next."""
    t, contact, phase = log["time"], log["contact"], log["phase"]
    if t.size < 2:  # a simulation that stopped at its first tick
        return []
    ev = contact_events(t, contact)
    back_td, front_td = ev["touchdown"]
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
        if "speed_command" in log:
            cmd = float(np.mean(log["speed_command"][sl]))
            rows[-1]["commanded_speed_mps"] = cmd
            rows[-1]["speed_error_mps"] = rows[-1]["mean_speed_mps"] - cmd
    return rows


#: A stride is on its command within this relative error (issue 3: +-10 %).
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
    from .speed import parse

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
              wall_time_s: float, push_end_consistency: float | None = None) -> dict:
    """The machine-readable summary of one run (summary.json, `--json`).

    The regularity figures (stride period and speed CV, and `push_end_consistency`,
    from `stride_map.rule_consistency`) use the strides after the first quarter."""
    t = log["time"]
    duration = float(t[-1] - t[0]) if t.size > 1 else 0.0
    distance = float(log["com"][-1, 0] - log["com"][0, 0]) if t.size else 0.0
    dt = np.diff(t, append=t[-1]) if t.size else np.zeros(0)
    covered = dt.sum() if t.size > 1 else 1.0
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
        "double_stance_fraction": float(dt[log["phase"] == DOUBLE_STANCE].sum() / covered),
        "flight_fraction": float(dt[log["phase"] == FLIGHT].sum() / covered),
        "max_abs_pitch_rad": float(np.abs(log["pitch"]).max()) if t.size else 0.0,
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


def energy_parts(model: mujoco.MjModel, qpos: np.ndarray,
                 qvel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """((n,) potential, (n,) kinetic) J of each sample; potential is gravitational plus
    spring energy (MuJoCo's mjENBL_ENERGY)."""
    model = copy.copy(model)
    model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    data = mujoco.MjData(model)
    out = np.zeros((2, qpos.shape[0]))
    for i in range(qpos.shape[0]):
        data.qpos[:], data.qvel[:] = qpos[i], qvel[i]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_crb(model, data)
        mujoco.mj_energyPos(model, data)
        mujoco.mj_energyVel(model, data)
        out[:, i] = data.energy
    return out[0], out[1]


def mechanical_energy(model: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
    """(n,) J: kinetic + gravitational + spring potential energy of each sample."""
    potential, kinetic = energy_parts(model, qpos, qvel)
    return potential + kinetic
