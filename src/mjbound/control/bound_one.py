"""The bound controller's tick for a batch of one, in Python numbers.

`BoundController` is array code over (nsim, 2) arrays. On a single run each of its
couple of hundred numpy calls costs a microsecond or more on two numbers, most of a
2 kHz tick; Python arithmetic on floats costs some tens of nanoseconds. `OneBound`
is the same tick, leg by leg, bit for bit:

* every +, -, * and / on the same operands in the same order (IEEE 754 double
  arithmetic, which Python floats and numpy's loops share; neither fuses operations);
* numpy's own rules where Python's differ: np.maximum/np.minimum return a NaN operand
  and, on a tie, the second operand (`_max`, `_min`: np.maximum(0.0, -0.0) is -0.0,
  Python's max gives 0.0), division by zero gives inf or NaN, not an exception
  (`_div`), and a bool in arithmetic counts 0.0 or 1.0 (Python's bool * float does);
* every transcendental function (sin, cos, arctan2, arcsin) still computed by numpy,
  on arrays of the shape and layout the array code passes it: libm and numpy's SIMD
  loops may differ in the last bit;
* the same branches: where the array code skips work unless some leg needs it
  (`if x.any()`), this code skips it for both legs or for neither, since the skipped
  work is not always a no-op on the other leg (new + 0.0 * (new - old) turns -0.0
  into 0.0).

Each method names the array code it mirrors; a change to the laws goes to both, and
tests/test_bound.py runs both on the same starts and compares every logged bit. The
arrays the rest of the package reads (the controller's filters and state, the
`ControllerState`) stay the truth: they are read at each tick's start and written at
its end, so `reset_rows`, `set_memory` and `set_speed_command` act as on the array
code. Only the last tick's values the switching compares against (`_before`) are kept
here, as Python numbers.
"""

from __future__ import annotations

import math
from operator import itemgetter

import numpy as np

from ..robot.model import GRAVITY
from .base import PUSH_END_BIT, STANCE, SWING

_SPRING, _OVERDUE = PUSH_END_BIT["spring_extended"], PUSH_END_BIT["overdue"]
_INF = math.inf
_NAN = math.nan
_TWO_G = 2 * GRAVITY
LEGS = (0, 1)
_NO_LATE = (0.0, 0.0)  # no mode change: no share of the tick
_HELD = (1.0, 1.0)  # `ones`: the weight of a condition that did not turn reads no date

#: the gains a tick reads, by attribute of BoundController; (nsim, 1) columns but for
#: the per-leg ones (_PER_LEG), read as floats whenever the schedule or a restart
#: rewrote them (`BoundController._posture`)
_GAINS = ("td_knee", "swing_knee", "window", "min_swing", "retract", "sw_kp_h", "sw_kd_h",
          "sw_kp_k", "sw_kd_k", "st_kp_k", "st_kd_k", "thrust_limit", "apex_height",
          "apex_gain", "k_v", "ts_weight", "phi_min", "phi_max", "min_stance",
          "stance_limit", "pitch_kp", "pitch_kd", "k_s", "k_i", "model_h", "model_k",
          "lim_h", "lim_k", "min_flight", "incline", "thigh", "shank", "free", "r_td",
          "td_offset", "e_max")
_PER_LEG = ("thrust0", "sweep", "hip_arm")
_PER_SIM = ("v_tau", "rate")


def _max(a: float, b: float) -> float:
    """np.maximum(a, b): a NaN operand wins (a != a: a is NaN, the cheapest test); on a
    tie (0.0 and -0.0) the second."""
    return a if (a > b or a != a) else b


def _min(a: float, b: float) -> float:
    """np.minimum(a, b): a NaN operand wins; on a tie the second."""
    return a if (a < b or a != a) else b


def _clip(x: float, lo: float, hi: float) -> float:
    """switching.clip."""
    return _min(_max(x, lo), hi)


def _div(a: float, b: float) -> float:
    """a / b as numpy divides under np.errstate(divide="ignore", invalid="ignore")."""
    try:
        return a / b
    except ZeroDivisionError:
        with np.errstate(divide="ignore", invalid="ignore"):
            return float(np.float64(a) / np.float64(b))


# -- switching, one element: a Timed is a (value, held) pair -------------------------

def _and(a: tuple, b: tuple) -> tuple:
    """switching.Timed.__and__."""
    va, ha = a
    vb, hb = b
    if va and vb:
        return True, _min(ha, hb)
    return False, _max(ha * (not va), hb * (not vb))


def _or(a: tuple, b: tuple) -> tuple:
    """switching.Timed.__or__."""
    va, ha = a
    vb, hb = b
    if va or vb:
        return True, _max(ha * va, hb * vb)
    return False, _min(ha, hb)


def _crossing(g: float, g_before: float) -> tuple:
    """switching.crossing."""
    value = g >= 0
    if value == (g_before >= 0):  # not flipped: held 1 whatever the fraction
        return value, 1.0
    frac = _clip(_div(g, g - g_before), 0.0, 1.0)
    return value, frac if math.isfinite(frac) else 1.0


def _held_since(since: float, dt: float) -> float:
    """switching.held_since."""
    if not dt > 0:
        return 1.0
    share = since / dt
    if math.isnan(share):
        share = 1.0
    return _clip(share, 0.0, 1.0)


def _timer(since: float, limit: float, dt: float) -> tuple:
    """switching.timer."""
    value = since >= limit
    return value, _held_since(since - limit if value else since, dt)


def _back(x: float, x_before: float, held: float) -> float:
    """switching.back."""
    return x if math.isnan(x_before) else x + held * (x_before - x)


def _weight(cond: bool, before: bool, held: float) -> float:
    """switching.weight."""
    turned = cond != before
    return 1.0 + held * turned if cond else -held * turned


def _mix(w, a: float, b: float) -> float:
    """switching.mix: a bool selects, a float blends."""
    if w is True or w is False:
        return a if w else b
    return w * a + (1.0 - w) * b


def _rows(a: np.ndarray) -> list:
    """Row 0 of an (1, ...) array as Python numbers."""
    return a[0].tolist()


class OneBound:
    """`BoundController.__call__` for nsim == 1 (see the module docstring)."""

    def __init__(self, controller):
        self.c = controller
        self.gains: tuple | None = None  # None: read them again (`stale`)
        L = controller.layout
        # each leg's joint positions and rates from a row, in one call
        self._joints = itemgetter(*L.hip, *L.knee, *L.spring)
        self._rates = itemgetter(*L.hip_dof, *L.knee_dof, *L.spring_dof)
        self.fresh()

    def stale(self) -> None:
        """The controller's gains changed (schedule, restart): read them next tick."""
        self.gains = None

    def fresh(self) -> None:
        """`BoundController._fresh` of the last tick's values (`_before`, `_off_held`)."""
        nan2 = [_NAN, _NAN]
        self.b_apex, self.b_placed, self.b_sprd = nan2[:], nan2[:], nan2[:]
        self.b_reach, self.b_extension, self.b_touch = nan2[:], nan2[:], nan2[:]
        no2 = [False, False]
        self.b_damp, self.b_knee_near, self.b_extending = no2[:], no2[:], no2[:]
        self.b_near, self.b_contact = no2[:], no2[:]
        self.off_held = [1.0, 1.0]

    def _gains(self) -> tuple:
        c = self.c
        if self.gains is None:
            self.gains = (tuple(float(getattr(c, name)[0, 0]) for name in _GAINS)
                          + tuple(tuple(_rows(getattr(c, name))) for name in _PER_LEG)
                          + tuple(float(getattr(c, name)[0]) for name in _PER_SIM))
        return self.gains

    # -- the tick ---------------------------------------------------------------------

    def __call__(self, time, qpos, qvel, detector, state) -> np.ndarray:
        c, L = self.c, self.c.layout
        t = float(time[0])
        q, w = _rows(qpos), _rows(qvel)
        th_col = qpos[:, L.pitch:L.pitch + 1]  # as the array code slices it
        th, thd, v, rootz, rootzd = q[L.pitch], w[L.pitch_dof], w[L.rootx_dof], \
            q[L.rootz], w[L.rootz_dof]
        hip0, hip1, knee0, knee1, spr0, spr1 = self._joints(q)
        hipd0, hipd1, kneed0, kneed1, sprd0, sprd1 = self._rates(w)
        hip, knee, hipd, kneed = (hip0, hip1), (knee0, knee1), (hipd0, hipd1), (kneed0, kneed1)
        sprd = [sprd0, sprd1]
        (td_knee, swing_knee, window, min_swing, retract, sw_kp_h, sw_kd_h, sw_kp_k,
         sw_kd_k, st_kp_k, st_kd_k, thrust_limit, apex_height, apex_gain, k_v, ts_weight,
         phi_min, phi_max, min_stance, stance_limit, pitch_kp, pitch_kd, k_s, k_i,
         model_h, model_k, lim_h, lim_k, min_flight, incline, thigh, shank, free, r_td,
         td_offset, e_max, thrust0, sweep, hip_arm, v_tau, rate) = self._gains()
        lower = (shank + spr0, shank + spr1)
        # leg_offset(knee, thigh, lower): its sin, cos and arctan2 in numpy
        knee_cols = qpos[:, L.knee]
        sin_k, cos_k = _rows(np.sin(knee_cols)), _rows(np.cos(knee_cols))
        offset = _rows(np.arctan2(
            np.array([[lower[0] * sin_k[0], lower[1] * sin_k[1]]]),
            np.array([[thigh + lower[0] * cos_k[0], thigh + lower[1] * cos_k[1]]])))
        v_f = float(c.v_f[0])
        if math.isnan(v_f):
            v_f = v
        t_last = float(c.t_last[0])
        if math.isnan(t_last):
            t_last = t
        dt = _max(t - t_last, 0.0)
        v_f = v_f + _div(dt, v_tau + dt) * (v - v_f)
        c.v_f[0], c.t_last[0] = v_f, t
        vd = self._ramp(t, v, dt, rate)
        if self.gains is None:  # the schedule moved: this tick's laws use its gains
            (td_knee, swing_knee, window, min_swing, retract, sw_kp_h, sw_kd_h, sw_kp_k,
             sw_kd_k, st_kp_k, st_kd_k, thrust_limit, apex_height, apex_gain, k_v,
             ts_weight, phi_min, phi_max, min_stance, stance_limit, pitch_kp, pitch_kd,
             k_s, k_i, model_h, model_k, lim_h, lim_k, min_flight, incline, thigh, shank,
             free, r_td, td_offset, e_max, thrust0, sweep, hip_arm, v_tau,
             rate) = self._gains()
        e = _clip(float(c.e[0]) + dt * (v - vd), -e_max, e_max)
        c.e[0] = e
        sin_th = float(np.sin(th_col)[0, 0])
        cos_th = float(np.cos(th_col)[0, 0])

        mode = _rows(state.mode)
        t_switch = _rows(state.t_switch)
        tda = _rows(state.touchdown_angle)
        ts = _rows(c.ts)
        phi, since, swing, stance, td_vert, reach, extension, apex = ([], [], [], [], [], [],
                                                                     [], [])
        for j in LEGS:
            phi.append(th + hip[j] + offset[j])
            since.append(t - t_switch[j])
            swing.append(mode[j] == SWING)
            stance.append(mode[j] == STANCE)
            td_vert.append(tda[j] - incline)
            reach.append(phi[j] - (td_vert[j] - window))
            extension.append(lower[j] - free)
            # the hip's ballistic apex, in the ground's frame: read at a touchdown, and
            # kept for dating the next one
            z_hip = c.h0 + rootz + hip_arm[j] * sin_th
            zd_hip = rootzd + hip_arm[j] * cos_th * thd
            apex.append(z_hip + zd_hip * abs(zd_hip) / _TWO_G)
        self._near_args, self._near_timed = (reach, since, dt, min_swing), None
        late, touchdown, end, done = self._events(
            detector, dt, since, reach, extension, sprd, swing, stance, ts, min_swing,
            min_stance, min_flight, stance_limit)
        changed = (touchdown[0] or end[0], touchdown[1] or end[1])
        # each change dated at its event: `late` is the share of the last tick since then
        t_event = (t - late[0] * dt, t - late[1] * dt)
        any_end = end[0] or end[1]
        if any_end:
            state.push_end[0] = [(_SPRING if done[j] else _OVERDUE) * end[j] for j in LEGS]
            for j in LEGS:
                lasted = t_event[j] - t_switch[j]
                if end[j] and math.isfinite(lasted):
                    ts[j] = (1 - ts_weight) * ts[j] + ts_weight * lasted
            c.ts[0] = ts
        elif c._ended:
            state.push_end[0] = 0
        c._ended = any_end
        thrust = _rows(c.thrust)
        if touchdown[0] or touchdown[1]:
            for j in LEGS:
                if touchdown[j]:
                    at = _back(apex[j], self.b_apex[j], late[j])
                    thrust[j] = _clip(thrust0[j] + apex_gain * (apex_height - at), 0.0,
                                      thrust_limit)
            c.thrust[0] = thrust
        # neutral-point placement (np.arcsin on the (1, 2) array the array code has)
        lead = k_v * (v_f - vd)
        ratio = np.array([[_clip(_div(v_f * ts[0] / 2 + lead, r_td), -0.9, 0.9),
                           _clip(_div(v_f * ts[1] / 2 + lead, r_td), -0.9, 0.9)]])
        placed = [_clip(a, phi_min, phi_max) for a in _rows(np.arcsin(ratio))]
        near = None
        for j in LEGS:
            near_now = reach[j] >= 0 and since[j] >= min_swing
            if (swing[j] and not near_now) or end[j]:  # follow
                tda[j] = placed[j]
            elif swing[j] and near_now and not self.b_near[j]:  # froze within the tick
                near = near or self._near()
                tda[j] = _back(placed[j], self.b_placed[j], near[j][1])
        state.touchdown_angle[0] = tda

        old_mode, old_since, old_td_vert = mode, since, td_vert
        if changed[0] or changed[1]:
            # np.putmask end then touchdown: a touchdown wins (a leg has one or the other)
            mode = [STANCE if touchdown[j] else SWING if end[j] else mode[j] for j in LEGS]
            t_switch = [t_event[j] if changed[j] else t_switch[j] for j in LEGS]
            state.mode[0] = mode
            state.t_switch[0] = t_switch
        # the laws' timers from the dated change, the thrust on from the spring's first
        # extension in this stance until its end
        thrusting = _rows(c.thrusting)
        since, td_vert, stance, reach, near_b, damp, knee_near, extending = (
            [], [], [], [], [], [], [], [])
        for j in LEGS:
            since.append(t - t_switch[j])
            td_vert.append(tda[j] - incline)
            swing_j = mode[j] == SWING
            stance.append(mode[j] == STANCE)
            reach.append(phi[j] - (td_vert[j] - window))
            near_b.append(reach[j] >= 0 and since[j] >= min_swing)
            damp.append(swing_j and since[j] < retract)
            knee_near.append(swing_j and near_b[j])
            extending.append(stance[j] and not touchdown[j] and (thrusting[j] or sprd[j] > 0))
        c.thrusting[0] = extending
        # a condition that turned within the tick with no mode change weighs its law by
        # when it turned; a mode change is made up below
        b_damp, b_knee_near, b_extending = self.b_damp, self.b_knee_near, self.b_extending
        dated0, dated1 = not changed[0], not changed[1]
        held_damp = held_near = held_ext = _HELD
        if damp != b_damp:
            held_damp = (dated0 * _held_since(since[0] - retract, dt),
                      dated1 * _held_since(since[1] - retract, dt))
        if knee_near != b_knee_near:
            near = near or self._near()
            held_near = (dated0 * near[0][1], dated1 * near[1][1])
        if extending != b_extending:
            held_ext = (dated0 * _crossing(sprd[0], self.b_sprd[0])[1],
                     dated1 * _crossing(sprd[1], self.b_sprd[1])[1])
        law = self._law
        gains = (td_knee, swing_knee, sw_kp_h, sw_kd_h, sw_kp_k, sw_kd_k, st_kp_k, st_kd_k,
                 pitch_kp, pitch_kd, td_offset, k_s * (v_f - vd) + k_i * e)
        ctrl = c._ctrl
        row = ctrl[0]
        h, k = _min(lim_h, model_h), _min(lim_k, model_k)
        any_changed = changed[0] or changed[1]
        for j in LEGS:
            tau_h, tau_k = law(gains, stance[j], _weight(damp[j], b_damp[j], held_damp[j]),
                               _weight(knee_near[j], b_knee_near[j], held_near[j]),
                               _weight(extending[j], b_extending[j], held_ext[j]), th, thd,
                               hip[j], hipd[j], knee[j], kneed[j], td_vert[j], sweep[j],
                               thrust[j])
            if any_changed:
                # the law the leg left, at this state, for the share of the last tick it
                # acted past its event (make_up; 0 for a leg that did not change)
                old_h, old_k = law(gains, old_mode[j] == STANCE,
                                   old_mode[j] == SWING and old_since[j] < retract,
                                   b_knee_near[j], extending[j], th, thd, hip[j], hipd[j],
                                   knee[j], kneed[j], old_td_vert[j], sweep[j], thrust[j])
                gain = late[j] if changed[j] else 0.0
                tau_h = tau_h + gain * (tau_h - old_h)
                tau_k = tau_k + gain * (tau_k - old_k)
            row[L.hip_act[j]] = _clip(tau_h, -h, h)
            row[L.knee_act[j]] = _clip(tau_k, -k, k)
            row[L.hip_servo[j]] = 0.0
            row[L.knee_servo[j]] = 0.0
        # this tick's values, which the next one compares against (`_before`)
        self.b_apex, self.b_placed, self.b_damp = apex, placed, damp
        self.b_knee_near, self.b_extending, self.b_sprd = knee_near, extending, sprd
        self.b_near, self.b_reach, self.b_extension = near_b, reach, extension
        self.b_touch, self.b_contact = self._touch, self._contact
        return ctrl

    def _ramp(self, t: float, v: float, dt: float, rate: float) -> float:
        """`BoundController._ramp` and `speed_command`: the ramped command v_s."""
        c = self.c
        times, speeds = _rows(c.command_times), _rows(c.command_speeds)
        k = -1  # batch_command: the last of the breakpoints at or before t
        for x in times:
            if x <= t:
                k += 1
        command = speeds[k]
        v_s = float(c.v_s[0])
        if math.isnan(v_s):
            v_s = v
        else:
            step = rate * dt
            v_s = v_s + _clip(command - v_s, -step, step)
        c.v_s[0] = v_s
        if c._schedules and not v_s == float(c._applied[0]):
            c._reschedule()  # the array code's, which marks the gains stale
        return v_s

    def _events(self, detector, dt, since, reach, extension, sprd, swing, stance, ts,
                min_swing, min_stance, min_flight, stance_limit):
        """`BoundController._events`."""
        contact = self._read_contact(detector)
        limit, touchdown, end, done = [], [], [], []
        for j in LEGS:
            s = since[j]
            limit.append(stance_limit * ts[j] if stance_limit > 0 else _INF)
            done.append(extension[j] >= 0 and sprd[j] > 0 and s >= min_stance)
            touchdown.append(swing[j] and contact[j] and s >= min_flight and reach[j] >= 0
                             and s >= min_swing)
            end.append(stance[j] and (done[j] or s >= limit[j]))
        # most ticks change no mode: their conditions' values suffice (no date is read)
        if not (touchdown[0] or touchdown[1] or end[0] or end[1]):
            return _NO_LATE, touchdown, end, done
        near = self._near()
        late, touchdown, end, done = [], [], [], []
        for j in LEGS:
            s = since[j]
            in_swing = (swing[j], _held_since(s, dt))
            in_stance = (stance[j], in_swing[1])
            dwell = _timer(s, min_stance, dt)
            td = _and(_and(_and(in_swing, self._contact_timed(j)), _timer(s, min_flight, dt)),
                      near[j])
            dn = _and(_and(_crossing(extension[j], self.b_extension[j]),
                           _crossing(sprd[j], self.b_sprd[j])), dwell)
            dn = (dn[0] and sprd[j] > 0, dn[1])  # sprd > 0, not >= 0
            en = _and(in_stance, _or(dn, _timer(s, limit[j], dt)))
            late.append(td[1] if td[0] else en[1] if en[0] else 0.0)
            touchdown.append(td[0])
            end.append(en[0])
            done.append(dn[0])
        return late, touchdown, end, done

    def _near(self) -> list:
        """`BoundController._near`: each leg's (value, held), computed when read."""
        if self._near_timed is None:
            reach, since, dt, min_swing = self._near_args
            self._near_timed = [_and(_crossing(reach[j], self.b_reach[j]),
                                     _timer(since[j], min_swing, dt)) for j in LEGS]
        return self._near_timed

    def _read_contact(self, detector) -> list:
        """The filtered contact of each leg, and the lift-off dates `_contact_timed`
        reads (kept every tick, as `BoundController._contact_timed` keeps them)."""
        f, c = _rows(detector.touch), _rows(detector.contact)
        self._touch, self._contact = f, c
        self._on = float(detector.touch_on[0, 0])
        off = float(detector.touch_off[0, 0])
        b_touch, off_held = self.b_touch, self.off_held
        for j in LEGS:
            if b_touch[j] >= off and f[j] < off:  # fell
                # b_touch >= off > f: a positive divisor
                off_held[j] = _clip((off - f[j]) / (b_touch[j] - f[j]), 0.0, 1.0)
        return c

    def _contact_timed(self, j: int) -> tuple:
        """`BoundController._contact_timed` of leg j, (value, held), after `_read_contact`."""
        f, c, b_touch, b_contact = self._touch[j], self._contact[j], self.b_touch[j], \
            self.b_contact[j]
        if c and not b_contact:  # turned on
            held = _clip(_div(f - self._on, f - b_touch), 0.0, 1.0)
            return c, 0.0 if math.isnan(held) else held
        if not c and b_contact:  # turned off
            return c, self.off_held[j]
        return c, 1.0

    @staticmethod
    def _law(gains, stance, w_damp, w_near, w_ext, th, thd, hip, hipd, knee, kneed,
             td_vert, sweep, thrust) -> tuple:
        """`BoundController._law` of one leg: (hip, knee) torque, unclipped."""
        (td_knee, swing_knee, sw_kp_h, sw_kd_h, sw_kp_k, sw_kd_k, st_kp_k, st_kd_k,
         pitch_kp, pitch_kd, td_offset, drive) = gains
        if stance:
            tau_h = pitch_kp * th + pitch_kd * thd + sweep + drive
            knee_stance = td_knee - thrust * w_ext
            return tau_h, st_kp_k * (knee_stance - knee) - st_kd_k * kneed
        hip_target = td_vert - th - td_offset
        tau_h = _mix(w_damp, -sw_kd_h * hipd,
                     sw_kp_h * (hip_target - hip) - sw_kd_h * hipd)
        knee_target = _mix(w_near, td_knee, swing_knee)
        return tau_h, sw_kp_k * (knee_target - knee) - sw_kd_k * kneed
