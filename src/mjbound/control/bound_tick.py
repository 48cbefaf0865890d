"""The bound controller's tick, compiled (numba): the laws of `control.bound`, one
simulation at a time, for a batch of any size.

A tick is two calls, for a batch of any size: a call's cost from Python, not its
arithmetic, is most of a 2 kHz tick of one simulation. The transcendentals (sin, cos,
atan2, asin) are libm's, called from the kernels; numpy's loops on this project's
reference machines give libm's bits (2e6 operands of each, compared), but numpy's
SIMD loops on some CPUs (AVX-512) do not, and the gait is chaotic enough to carry a
last bit into every figure: a kernel's libm is the same on every CPU that runs the
same libm. The kernels do the rest in IEEE 754 double arithmetic, operation by
operation in the order the laws are written (no fused multiply-add, no
reassociation: numba's default), so a run is the same bits whether compiled or run
as Python (`kernel.py_func`, whose math module is libm too; the tests compare), and
a batch member the same bits as its single run:

1. `tick_start`: the forward-speed filter, the ramp of the command, and each leg's
   hip-to-toe angle; True when the ramped command moved, so that the schedule's gains
   are set at it before the laws read them (`BoundController._reschedule`);
2. `tick_rest`: `tick_events`, the speed integral, this tick's mode changes dated
   within it (`Dated switching` below), the stance times, the latched thrusts and
   the neutral point's angle; then `tick_laws`, the placement, the modes, the laws and
   the motor commands.

numpy's semantics are kept where Python's differ: `_max`/`_min` return a NaN operand
and, on a tie (0.0 and -0.0), the second; a division by zero gives inf or NaN
(`error_model="numpy"`); a condition in arithmetic counts 0.0 or 1.0.

Dated switching. A controller sampled every h seconds sees an event (a touchdown, a
spring back at its free length) up to one tick late: the stride map jumps wherever a
small change of the state moves an event across a tick. Each condition carries, with
its value, how long it has held, as a fraction of the last tick ("held", 1 for a tick
or more): a crossing within the tick is found by linear interpolation of the quantity
it compares (`_crossing`) or from its timer (`_timer`), a compound condition's from
its parts (`_and`, `_or`). A change is dated at t - held h, and for one tick the new
law acts with new + held (new - old), which to first order in h gives the impulse of
a switch at the event: the map is continuous in the state, a tick's jump O(h^2).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from ..robot.model import GRAVITY
from .base import PUSH_END_BIT, STANCE, SWING

#: The gains a tick reads: columns of the controller's (nsim, NGAIN) gain matrix, each
#: a BoundController attribute viewing its column ((nsim, 1)); then the per-leg pairs
#: ((nsim, 2)) and the per-simulation ones ((nsim,)).
GAINS = ("td_knee", "swing_knee", "window", "min_swing", "retract", "sw_kp_h", "sw_kd_h",
         "sw_kp_k", "sw_kd_k", "st_kp_k", "st_kd_k", "thrust_limit", "apex_height",
         "apex_gain", "k_v", "ts_weight", "phi_min", "phi_max", "min_stance",
         "stance_limit", "pitch_kp", "pitch_kd", "k_s", "k_i", "model_h", "model_k",
         "lim_h", "lim_k", "min_flight", "incline", "thigh", "shank", "free", "r_td",
         "td_offset", "e_max", "sw_ff")
GAINS_PER_LEG = ("thrust0", "sweep", "hip_arm")
GAINS_PER_SIM = ("v_tau", "rate")
(TD_KNEE, SWING_KNEE, WINDOW, MIN_SWING, RETRACT, SW_KP_H, SW_KD_H, SW_KP_K, SW_KD_K,
 ST_KP_K, ST_KD_K, THRUST_LIMIT, APEX_HEIGHT, APEX_GAIN, K_V, TS_WEIGHT, PHI_MIN, PHI_MAX,
 MIN_STANCE, STANCE_LIMIT, PITCH_KP, PITCH_KD, K_S, K_I, MODEL_H, MODEL_K, LIM_H, LIM_K,
 MIN_FLIGHT, INCLINE, THIGH, SHANK, FREE, R_TD, TD_OFFSET, E_MAX, SW_FF) = range(len(GAINS))
THRUST0, SWEEP, HIP_ARM = (len(GAINS) + 2 * k for k in range(3))
V_TAU, RATE = len(GAINS) + 6, len(GAINS) + 7
NGAIN = len(GAINS) + 8

#: What a tick carries to the next, floats: name -> (column, width) of the (nsim,
#: NMEMORY) matrix, each a BoundController attribute viewing its columns; "before_*"
#: are the last tick's values the dated switching compares against.
MEMORY = {"v_f": (0, 1), "t_last": (1, 1), "v_s": (2, 1), "_applied": (3, 1), "e": (4, 1),
          "ts": (5, 2), "thrust": (7, 2), "_off_held": (9, 2), "before_apex": (11, 2),
          "before_placed": (13, 2), "before_sprd": (15, 2), "before_reach": (17, 2),
          "before_extension": (19, 2), "before_touch": (21, 2)}
NMEMORY = 23
#: and flags: the latched thrust, the last tick's conditions, whether a stance ended
#: at the last tick (its push_end is cleared at this one)
FLAGS = {"thrusting": (0, 2), "before_damp": (2, 2), "before_knee_near": (4, 2),
         "before_extending": (6, 2), "before_near": (8, 2), "before_contact": (10, 2),
         "_ended": (12, 1)}
NFLAGS = 13
(V_F, T_LAST, V_S, APPLIED, E, TS, THRUST, OFF_HELD, B_APEX, B_PLACED, B_SPRD, B_REACH,
 B_EXTENSION, B_TOUCH) = (c for c, _ in MEMORY.values())
(THRUSTING, B_DAMP, B_KNEE_NEAR, B_EXTENDING, B_NEAR, B_CONTACT, ENDED) = (
    c for c, _ in FLAGS.values())

#: A tick's own values, passed from one kernel to the next: floats and flags
DT, LATE, T_EVENT, APEX = 0, 1, 3, 5
NSCRATCH = 7
TOUCHDOWN, END, DONE = 0, 2, 4
NSCRATCH_FLAGS = 6

#: The model's columns a tick reads and writes (`index_of`)
(PITCH, ROOTZ, ROOTX_DOF, PITCH_DOF, ROOTZ_DOF, HIP, KNEE, SPRING, HIP_DOF, KNEE_DOF,
 SPRING_DOF, HIP_ACT, KNEE_ACT, HIP_SERVO, KNEE_SERVO) = (0, 1, 2, 3, 4, 5, 7, 9, 11, 13,
                                                           15, 17, 19, 21, 23)
NINDEX = 25

_SPRING, _OVERDUE = PUSH_END_BIT["spring_extended"], PUSH_END_BIT["overdue"]
_TWO_G = 2 * GRAVITY
_STANCE, _SWING = np.int8(STANCE), np.int8(SWING)


def index_of(layout) -> np.ndarray:
    """The layout's columns in `tick_*`'s order (PITCH, ..., KNEE_SERVO)."""
    L = layout
    return np.array([L.pitch, L.rootz, L.rootx_dof, L.pitch_dof, L.rootz_dof, *L.hip,
                     *L.knee, *L.spring, *L.hip_dof, *L.knee_dof, *L.spring_dof,
                     *L.hip_act, *L.knee_act, *L.hip_servo, *L.knee_servo], dtype=np.int64)


_jit = numba.njit(cache=True, error_model="numpy")


# -- numpy's rules, one element ------------------------------------------------------

@_jit
def _max(a, b):
    """np.maximum: a NaN operand wins (a != a: a is NaN); on a tie the second."""
    return a if (a > b or a != a) else b


@_jit
def _min(a, b):
    """np.minimum: a NaN operand wins; on a tie the second."""
    return a if (a < b or a != a) else b


@_jit
def _clip(x, lo, hi):
    return _min(_max(x, lo), hi)


@_jit
def _f(flag):
    """A condition in arithmetic."""
    return 1.0 if flag else 0.0


# -- dated switching: a condition is a (value, held) pair ------------------------------

@_jit
def _and(va, ha, vb, hb):
    """True: since the later part turned true; false: since the earlier turned false."""
    if va and vb:
        return True, _min(ha, hb)
    return False, _max(ha * _f(not va), hb * _f(not vb))


@_jit
def _or(va, ha, vb, hb):
    if va or vb:
        return True, _max(ha * _f(va), hb * _f(vb))
    return False, _min(ha, hb)


@_jit
def _crossing(g, g_before):
    """g >= 0, held since g crossed 0 (linear between the ticks; 1 when it did not)."""
    value = g >= 0
    if value == (g_before >= 0):
        return value, 1.0
    frac = _clip(g / (g - g_before), 0.0, 1.0)
    return value, frac if math.isfinite(frac) else 1.0


@_jit
def _held_since(since, dt):
    """A timer's share of the last tick dt: since / dt within [0, 1]."""
    if not dt > 0:
        return 1.0
    share = since / dt
    if math.isnan(share):
        share = 1.0
    return _clip(share, 0.0, 1.0)


@_jit
def _timer(since, limit, dt):
    """since >= limit, held since it became so."""
    value = since >= limit
    return value, _held_since(since - limit if value else since, dt)


@_jit
def _back(x, x_before, held):
    """x as it was held ago, between the last tick's value and this one's."""
    return x if math.isnan(x_before) else x + held * (x_before - x)


@_jit
def _weight(cond, before, held):
    """A condition's weight in its law: 1 or 0, or a share of the tick it turned in."""
    turned = _f(cond != before)
    return 1.0 + held * turned if cond else -held * turned


@_jit
def _make_up(new, old, late):
    """The law a leg switched to, for the tick after a switch dated late (a share of
    the last tick) before it: the impulse the old law acted past the event, undone."""
    return new + late * (new - old)


@_jit
def _near(reach, reach_before, since, dt, min_swing):
    """The leg within its window (reach >= 0) past its shortest swing, dated."""
    v1, h1 = _crossing(reach, reach_before)
    v2, h2 = _timer(since, min_swing, dt)
    return _and(v1, h1, v2, h2)


# -- the laws ----------------------------------------------------------------------

@_jit
def _law(G, i, j, stance, blend, w_damp, w_near, w_ext, drive, th, thd, hip, hipd, knee,
         kneed, td_vert, thrust):
    """(hip, knee) torque of leg j, unclipped; blend: the weights blend the retraction,
    the knee's touchdown target and the thrust (else a weight selects, 1 or 0)."""
    if stance:
        tau_h = G[i, PITCH_KP] * th + G[i, PITCH_KD] * thd + G[i, SWEEP + j] + drive
        knee_stance = G[i, TD_KNEE] - thrust * w_ext
        return tau_h, G[i, ST_KP_K] * (knee_stance - knee) - G[i, ST_KD_K] * kneed
    hip_target = td_vert - th - G[i, TD_OFFSET]
    damp = -G[i, SW_KD_H] * hipd
    # the target turns with the trunk (hip_target holds -th): damping the error's rate
    # rather than the hip's alone keeps the leg from lagging its placement
    servo = G[i, SW_KP_H] * (hip_target - hip) - G[i, SW_KD_H] * (hipd + G[i, SW_FF] * thd)
    if blend:
        tau_h = w_damp * damp + (1.0 - w_damp) * servo
        knee_target = w_near * G[i, TD_KNEE] + (1.0 - w_near) * G[i, SWING_KNEE]
    else:
        tau_h = damp if w_damp != 0.0 else servo
        knee_target = G[i, TD_KNEE] if w_near != 0.0 else G[i, SWING_KNEE]
    return tau_h, G[i, SW_KP_K] * (knee_target - knee) - G[i, SW_KD_K] * kneed


# -- the kernels --------------------------------------------------------------------

@_jit
def tick_start(time, qpos, qvel, command_times, command_speeds, G, M, S, ix, offset):
    """The speed filter and the command's ramp; each leg's hip-to-toe angle
    (`offset`: atan2(lower sin(knee), thigh + lower cos(knee))). True when a ramped
    command moved."""
    moved = False
    for i in range(len(time)):
        t = time[i]
        v = qvel[i, ix[ROOTX_DOF]]
        for j in range(2):
            lower = G[i, SHANK] + qpos[i, ix[SPRING + j]]
            knee = qpos[i, ix[KNEE + j]]
            offset[i, j] = math.atan2(lower * math.sin(knee),
                                      G[i, THIGH] + lower * math.cos(knee))
        v_f = M[i, V_F]
        if math.isnan(v_f):
            v_f = v
        t_last = M[i, T_LAST]
        if math.isnan(t_last):
            t_last = t
        dt = _max(t - t_last, 0.0)
        v_f = v_f + dt / (G[i, V_TAU] + dt) * (v - v_f)
        M[i, V_F], M[i, T_LAST], S[i, DT] = v_f, t, dt
        k = -1  # the last of the command's breakpoints at or before t
        for x in command_times[i]:
            if x <= t:
                k += 1
        v_s = M[i, V_S]
        if math.isnan(v_s):
            v_s = v
        else:
            step = G[i, RATE] * dt
            v_s = v_s + _clip(command_speeds[i, k] - v_s, -step, step)
        M[i, V_S] = v_s
        if not v_s == M[i, APPLIED]:
            moved = True
    return moved


@_jit
def reschedule(i, speeds, values, cols, G, M):
    """Simulation i's scheduled gains at its ramped command: the schedule's fields
    (columns cols of G) as `bound_schedule.interpolate` gives them, linear between the
    speeds' rows of values and held beyond the ends, and the touchdown posture at them."""
    v = M[i, V_S]
    M[i, APPLIED] = v
    n = len(speeds)
    if n == 1:
        for j in range(len(cols)):
            G[i, cols[j]] = values[0, j]
    else:
        k = -1  # np.searchsorted(speeds, v, side="right") - 1, NaN sorting last
        for x in speeds:
            if x <= v:
                k += 1
        if v != v:
            k = n - 1
        k = min(max(k, 0), n - 2)
        w = _clip((v - speeds[k]) / (speeds[k + 1] - speeds[k]), 0.0, 1.0)
        for j in range(len(cols)):
            G[i, cols[j]] = values[k, j] * (1 - w) + values[k + 1, j] * w
    posture(i, G)


@_jit
def posture(i, G):
    """Simulation i's touchdown posture: `robot.model.leg_reach` and `leg_offset` at its
    touchdown knee with the spring free, into R_TD and TD_OFFSET."""
    knee, thigh, free = G[i, TD_KNEE], G[i, THIGH], G[i, FREE]
    G[i, R_TD] = math.sqrt(thigh * thigh + free * free + 2 * thigh * free * math.cos(knee))
    G[i, TD_OFFSET] = math.atan2(free * math.sin(knee), thigh + free * math.cos(knee))


@_jit
def _contact(M, Fl, i, j, f, c, on):
    """The filtered contact of leg j, dated: on by the touch force's crossing of
    touch_on within the tick, off by its fall below touch_off (`tick_events`)."""
    b_touch, b_contact = M[i, B_TOUCH + j], Fl[i, B_CONTACT + j]
    if c and not b_contact:
        held = _clip((f - on) / (f - b_touch), 0.0, 1.0)
        return c, 0.0 if math.isnan(held) else held
    if not c and b_contact:
        return c, M[i, OFF_HELD + j]
    return c, 1.0


@_jit
def _leg(qpos, qvel, offset, t_switch, touchdown_angle, mode, G, M, ix, i, j, t, th):
    """Leg j's quantities its events test, at this tick before any mode change: time
    in its mode, reach (>= 0: within its window), the spring's extension beyond its free
    length and its rate, swing, stance, and the backstop's stance time."""
    lower = G[i, SHANK] + qpos[i, ix[SPRING + j]]
    phi = th + qpos[i, ix[HIP + j]] + offset[i, j]
    reach = phi - ((touchdown_angle[i, j] - G[i, INCLINE]) - G[i, WINDOW])
    limit = G[i, STANCE_LIMIT] * M[i, TS + j] if G[i, STANCE_LIMIT] > 0 else np.inf
    return (t - t_switch[i, j], reach, lower - G[i, FREE], qvel[i, ix[SPRING_DOF + j]],
            mode[i, j] == _SWING, mode[i, j] == _STANCE, limit)


@_jit
def tick_rest(time, qpos, qvel, offset, touch, contact, touch_on, touch_off, mode,
              t_switch, touchdown_angle, push_end, G, M, Fl, S, Sf, ix, h0, placement,
              ctrl, memory):
    """The tick after `tick_start` (and the schedule's gains set at its command):
    `tick_events`, then `tick_laws` with the neutral point's touchdown angle."""
    tick_events(time, qpos, qvel, offset, touch, contact, touch_on, touch_off, mode,
                t_switch, touchdown_angle, push_end, G, M, Fl, S, Sf, ix, h0, placement)
    tick_laws(time, qpos, qvel, offset, placement, touch, contact, mode, t_switch,
              touchdown_angle, G, M, Fl, S, Sf, ix, ctrl, memory)


@_jit
def tick_events(time, qpos, qvel, offset, touch, contact, touch_on, touch_off, mode,
                t_switch, touchdown_angle, push_end, G, M, Fl, S, Sf, ix, h0, placement):
    """The speed integral, the mode changes dated within the tick, the stance times,
    the thrusts latched at touchdown and the neutral point's angle (`placement`)."""
    for i in range(len(time)):
        t, dt = time[i], S[i, DT]
        th, thd = qpos[i, ix[PITCH]], qvel[i, ix[PITCH_DOF]]
        sin_th, cos_th = math.sin(th), math.cos(th)
        v, rootz, rootzd = qvel[i, ix[ROOTX_DOF]], qpos[i, ix[ROOTZ]], qvel[i, ix[ROOTZ_DOF]]
        vd = M[i, V_S]
        e_max = G[i, E_MAX]
        M[i, E] = _clip(M[i, E] + dt * (v - vd), -e_max, e_max)
        # the filtered contact's fall below touch_off, dated, kept for its lift-off
        off = touch_off[i, 0]
        for j in range(2):
            f, b_touch = touch[i, j], M[i, B_TOUCH + j]
            if b_touch >= off and f < off:  # b_touch >= off > f: a positive divisor
                M[i, OFF_HELD + j] = _clip((off - f) / (b_touch - f), 0.0, 1.0)
        any_event = False
        for j in range(2):
            since, reach, extension, sprd, swing, stance, limit = _leg(
                qpos, qvel, offset, t_switch, touchdown_angle, mode, G, M, ix, i, j, t, th)
            # the hip's ballistic apex in the ground's frame, read at a touchdown
            z_hip = h0 + rootz + G[i, HIP_ARM + j] * sin_th
            zd_hip = rootzd + G[i, HIP_ARM + j] * cos_th * thd
            S[i, APEX + j] = z_hip + zd_hip * abs(zd_hip) / _TWO_G
            done = extension >= 0 and sprd > 0 and since >= G[i, MIN_STANCE]
            touchdown = (swing and contact[i, j] and since >= G[i, MIN_FLIGHT] and reach >= 0
                         and since >= G[i, MIN_SWING])
            end = stance and (done or since >= limit)
            Sf[i, TOUCHDOWN + j], Sf[i, END + j], Sf[i, DONE + j] = touchdown, end, done
            S[i, LATE + j] = 0.0
            any_event = any_event or touchdown or end
        if any_event:
            # a tick that changes a mode dates both legs' conditions
            for j in range(2):
                since, reach, extension, sprd, swing, stance, limit = _leg(
                    qpos, qvel, offset, t_switch, touchdown_angle, mode, G, M, ix, i, j, t, th)
                in_held = _held_since(since, dt)
                nv, nh = _near(reach, M[i, B_REACH + j], since, dt, G[i, MIN_SWING])
                cv, ch = _contact(M, Fl, i, j, touch[i, j], contact[i, j], touch_on[i, 0])
                tv, th_ = _and(swing, in_held, cv, ch)
                fv, fh = _timer(since, G[i, MIN_FLIGHT], dt)
                tv, th_ = _and(tv, th_, fv, fh)
                tv, th_ = _and(tv, th_, nv, nh)
                ev, eh = _crossing(extension, M[i, B_EXTENSION + j])
                sv, sh = _crossing(sprd, M[i, B_SPRD + j])
                dv, dh = _and(ev, eh, sv, sh)
                wv, wh = _timer(since, G[i, MIN_STANCE], dt)
                dv, dh = _and(dv, dh, wv, wh)
                dv = dv and sprd > 0  # sprd > 0, not >= 0
                ov, oh = _timer(since, limit, dt)
                ov, oh = _or(dv, dh, ov, oh)
                nv2, nh2 = _and(stance, in_held, ov, oh)
                S[i, LATE + j] = th_ if tv else nh2 if nv2 else 0.0
                Sf[i, TOUCHDOWN + j], Sf[i, END + j], Sf[i, DONE + j] = tv, nv2, dv
        any_end = Sf[i, END] or Sf[i, END + 1]
        if any_end:
            w = G[i, TS_WEIGHT]
            for j in range(2):
                end = Sf[i, END + j]
                push_end[i, j] = (_SPRING if Sf[i, DONE + j] else _OVERDUE) * (1 if end else 0)
                t_event = t - S[i, LATE + j] * dt
                lasted = t_event - t_switch[i, j]
                if end and math.isfinite(lasted):
                    M[i, TS + j] = (1 - w) * M[i, TS + j] + w * lasted
        elif Fl[i, ENDED]:
            push_end[i, 0] = 0
            push_end[i, 1] = 0
        Fl[i, ENDED] = any_end
        for j in range(2):
            S[i, T_EVENT + j] = t - S[i, LATE + j] * dt
            if Sf[i, TOUCHDOWN + j]:
                at = _back(S[i, APEX + j], M[i, B_APEX + j], S[i, LATE + j])
                M[i, THRUST + j] = _clip(G[i, THRUST0 + j] + G[i, APEX_GAIN]
                                         * (G[i, APEX_HEIGHT] - at), 0.0, G[i, THRUST_LIMIT])
        # the neutral point
        v_f = M[i, V_F]
        lead = G[i, K_V] * (v_f - vd)
        for j in range(2):
            placement[i, j] = math.asin(_clip((v_f * M[i, TS + j] / 2 + lead) / G[i, R_TD],
                                              -0.9, 0.9))


@_jit
def tick_laws(time, qpos, qvel, offset, asin, touch, contact, mode, t_switch,
              touchdown_angle, G, M, Fl, S, Sf, ix, ctrl, memory):
    """The placement (followed through swing, frozen as the leg nears touchdown), the
    modes from the dated changes, each leg's law and the motor commands; `memory`'s
    rows, BoundController.memory_names."""
    for i in range(len(time)):
        t, dt = time[i], S[i, DT]
        th, thd = qpos[i, ix[PITCH]], qvel[i, ix[PITCH_DOF]]
        vd = M[i, V_S]
        changed0 = Sf[i, TOUCHDOWN] or Sf[i, END]
        changed1 = Sf[i, TOUCHDOWN + 1] or Sf[i, END + 1]
        any_changed = changed0 or changed1
        old_mode = (mode[i, 0], mode[i, 1])
        old_since = (t - t_switch[i, 0], t - t_switch[i, 1])
        old_td_vert = (touchdown_angle[i, 0] - G[i, INCLINE],
                       touchdown_angle[i, 1] - G[i, INCLINE])
        phi = (th + qpos[i, ix[HIP]] + offset[i, 0], th + qpos[i, ix[HIP + 1]] + offset[i, 1])
        near_held = (0.0, 0.0)
        placed = (_clip(asin[i, 0], G[i, PHI_MIN], G[i, PHI_MAX]),
                  _clip(asin[i, 1], G[i, PHI_MIN], G[i, PHI_MAX]))
        for j in range(2):
            reach = phi[j] - (old_td_vert[j] - G[i, WINDOW])
            nv, nh = _near(reach, M[i, B_REACH + j], old_since[j], dt, G[i, MIN_SWING])
            if j == 0:
                near_held = (nh, near_held[1])
            else:
                near_held = (near_held[0], nh)
            swing = old_mode[j] == _SWING
            near_now = reach >= 0 and old_since[j] >= G[i, MIN_SWING]
            if (swing and not near_now) or Sf[i, END + j]:  # follow
                touchdown_angle[i, j] = placed[j]
            elif swing and near_now and not Fl[i, B_NEAR + j]:  # froze within the tick
                touchdown_angle[i, j] = _back(placed[j], M[i, B_PLACED + j], nh)
        if any_changed:
            for j in range(2):
                if Sf[i, TOUCHDOWN + j]:  # a touchdown wins (a leg has one or the other)
                    mode[i, j] = _STANCE
                elif Sf[i, END + j]:
                    mode[i, j] = _SWING
                if Sf[i, TOUCHDOWN + j] or Sf[i, END + j]:
                    t_switch[i, j] = S[i, T_EVENT + j]
        # the laws' timers from the dated change; the thrust on from the spring's first
        # extension in this stance until its end
        since = (t - t_switch[i, 0], t - t_switch[i, 1])
        td_vert = (touchdown_angle[i, 0] - G[i, INCLINE], touchdown_angle[i, 1] - G[i, INCLINE])
        damp, knee_near, extending, near_b, reach_b = (
            [False, False], [False, False], [False, False], [False, False], [0.0, 0.0])
        for j in range(2):
            swing = mode[i, j] == _SWING
            stance = mode[i, j] == _STANCE
            reach_b[j] = phi[j] - (td_vert[j] - G[i, WINDOW])
            near_b[j] = reach_b[j] >= 0 and since[j] >= G[i, MIN_SWING]
            damp[j] = swing and since[j] < G[i, RETRACT]
            knee_near[j] = swing and near_b[j]
            extending[j] = (stance and not Sf[i, TOUCHDOWN + j]
                            and (Fl[i, THRUSTING + j] or qvel[i, ix[SPRING_DOF + j]] > 0))
        # a condition that turned within the tick with no mode change weighs its law by
        # when it turned; a mode change is made up below
        dated = (_f(not changed0), _f(not changed1))
        held_damp = [1.0, 1.0]
        held_near = [1.0, 1.0]
        held_ext = [1.0, 1.0]
        if damp[0] != Fl[i, B_DAMP] or damp[1] != Fl[i, B_DAMP + 1]:
            for j in range(2):
                held_damp[j] = dated[j] * _held_since(since[j] - G[i, RETRACT], dt)
        if knee_near[0] != Fl[i, B_KNEE_NEAR] or knee_near[1] != Fl[i, B_KNEE_NEAR + 1]:
            held_near[0], held_near[1] = dated[0] * near_held[0], dated[1] * near_held[1]
        if extending[0] != Fl[i, B_EXTENDING] or extending[1] != Fl[i, B_EXTENDING + 1]:
            for j in range(2):
                held_ext[j] = dated[j] * _crossing(qvel[i, ix[SPRING_DOF + j]],
                                                   M[i, B_SPRD + j])[1]
        drive = G[i, K_S] * (M[i, V_F] - vd) + G[i, K_I] * M[i, E]
        h = _min(G[i, LIM_H], G[i, MODEL_H])
        k = _min(G[i, LIM_K], G[i, MODEL_K])
        for j in range(2):
            hip, knee = qpos[i, ix[HIP + j]], qpos[i, ix[KNEE + j]]
            hipd, kneed = qvel[i, ix[HIP_DOF + j]], qvel[i, ix[KNEE_DOF + j]]
            thrust = M[i, THRUST + j]
            tau_h, tau_k = _law(
                G, i, j, mode[i, j] == _STANCE, True,
                _weight(damp[j], Fl[i, B_DAMP + j], held_damp[j]),
                _weight(knee_near[j], Fl[i, B_KNEE_NEAR + j], held_near[j]),
                _weight(extending[j], Fl[i, B_EXTENDING + j], held_ext[j]),
                drive, th, thd, hip, hipd, knee, kneed, td_vert[j], thrust)
            if any_changed:
                # the law the leg left, at this state, for the share of the last tick it
                # acted past its event (0 for a leg that did not change)
                old_h, old_k = _law(
                    G, i, j, old_mode[j] == _STANCE, False,
                    _f(old_mode[j] == _SWING and old_since[j] < G[i, RETRACT]),
                    _f(Fl[i, B_KNEE_NEAR + j]), _f(extending[j]), drive, th, thd, hip,
                    hipd, knee, kneed, old_td_vert[j], thrust)
                changed = changed0 if j == 0 else changed1
                gain = S[i, LATE + j] if changed else 0.0
                tau_h = _make_up(tau_h, old_h, gain)
                tau_k = _make_up(tau_k, old_k, gain)
            ctrl[i, ix[HIP_ACT + j]] = _clip(tau_h, -h, h)
            ctrl[i, ix[KNEE_ACT + j]] = _clip(tau_k, -k, k)
            ctrl[i, ix[HIP_SERVO + j]] = 0.0
            ctrl[i, ix[KNEE_SERVO + j]] = 0.0
        # this tick's values, which the next one compares against
        for j in range(2):
            Fl[i, THRUSTING + j] = extending[j]
            Fl[i, B_DAMP + j], Fl[i, B_KNEE_NEAR + j] = damp[j], knee_near[j]
            Fl[i, B_EXTENDING + j], Fl[i, B_NEAR + j] = extending[j], near_b[j]
            Fl[i, B_CONTACT + j] = contact[i, j]
            M[i, B_APEX + j], M[i, B_PLACED + j] = S[i, APEX + j], placed[j]
            M[i, B_SPRD + j] = qvel[i, ix[SPRING_DOF + j]]
            M[i, B_REACH + j] = reach_b[j]
            M[i, B_EXTENSION + j] = G[i, SHANK] + qpos[i, ix[SPRING + j]] - G[i, FREE]
            M[i, B_TOUCH + j] = touch[i, j]
        memory[i, 0] = M[i, V_F]
        memory[i, 1], memory[i, 2] = M[i, TS], M[i, TS + 1]
        memory[i, 3], memory[i, 4] = M[i, THRUST], M[i, THRUST + 1]
        memory[i, 5], memory[i, 6] = M[i, E], M[i, V_S]
        memory[i, 7], memory[i, 8] = touchdown_angle[i, 0], touchdown_angle[i, 1]
        memory[i, 9], memory[i, 10] = _f(Fl[i, THRUSTING]), _f(Fl[i, THRUSTING + 1])
