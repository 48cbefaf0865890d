"""Prototype stabilising bound controller for mjbound (Raibert-style, one stance-end rule).

Per leg (0 back, 1 front), modes SWING -> STANCE -> UNLOAD -> SWING:

* STANCE starts at the filtered touchdown (detector.contact, after min_flight, and only
  once the swing leg is within `window` of its touchdown angle; earlier contact = strike).
* STANCE ends by ONE rule: the leg spring back at its free length and extending
  (push_end bit spring_extended), or -- with `stance_rule="clock"` -- after the
  stance time T_s (bit liftoff_angle is reused to mark it).  A toe leaving the ground
  while still in stance is recorded as left_ground.
* UNLOAD (toe still on the ground after the push): knee folds, hip servo as in swing.
* SWING: hip PD to the touchdown angle, knee folded to `swing_knee` until the leg is
  within `window` of the touchdown angle, then to `td_knee`.

Control laws (every torque clipped to hips +-50, knees +-100 N m; the model's servos are
OFF, every PD is evaluated here at each control tick, so the limit is exact):

  foot placement (at lift-off, Raibert):   phi_td = asin((v*Ts/2 + kv*(v - vd)) / r_td)
        v = low-passed trunk forward speed, Ts = low-passed measured stance time of
        that leg, r_td the hip-toe length at td_knee and free spring.
  stance hip (attitude):    tau_h = kp_pitch*(theta - theta_d) + kd_pitch*theta_dot + tau_sweep
        (a positive hip torque pitches the trunk nose down through the reaction)
  stance knee (thrust):     tau_k = kp_k*(k_td - ext*[spring extending] - k) - kd_k*k_dot
        ext = clip(ext0 + kH*(H_d - H_td), 0, ext_max) rad, H_td = z_hip + zdot_hip|zdot_hip|/(2g)
        at touchdown (the ballistic apex of the hip: hop-energy regulation); extending
        the knee in decompression lengthens the leg, Raibert's thrust.
        (the ballistic apex the hip would reach: hop-energy regulation).

Alternation gate (gate=1): a swing leg extends its knee for landing (and a touchdown
counts) only after t_sw_min of swing and gate_delay after the other leg left stance, so
the sequence back stance -> flight -> front stance -> flight is imposed by events
(a cheap stand-in for Park et al.'s clock; a true time clock is NOT implemented).

STATUS (prototype, see REPORT.md): no setting found gives a period-one bound; the
longest survivor (td_knee=0.7, swing_knee=1.6, stance_kp_knee=800, gate=0) runs 20 s
at 0.43 m/s for a 1.0 m/s command, period CV 0.24, with the spring at its travel limit.

Gains are per simulation: `Clocked.PARAMS` is a list of dicts (one per simulation in
the batch, in config order; a single dict is broadcast); missing keys take DEFAULTS.
"""

from __future__ import annotations

import numpy as np

from mjbound.control.base import (
    PUSH_END_BIT,
    STANCE,
    SWING,
    UNLOAD,
    Controller,
    ControllerState,
    SpeedCommanded,
)
from mjbound.robot.model import leg_offset

G = 9.81
_SPRING, _CLOCK, _LEFT = (PUSH_END_BIT["spring_extended"], PUSH_END_BIT["liftoff_angle"],
                          PUSH_END_BIT["left_ground"])

DEFAULTS = dict(
    kv=0.08,            # m/(m/s), Raibert speed gain (foot placement)
    ts0=0.15,           # s, initial stance-time estimate
    ts_filter=0.3,      # low-pass weight of a new stance-time measurement
    v_filter=0.15,      # s, time constant of the forward-speed filter
    phi_min=-0.25, phi_max=0.6,
    td_knee=0.6,        # rad, knee flexion at touchdown / held in stance
    swing_knee=1.9,     # rad, knee fold early in swing
    window=0.25,        # rad, leg-angle window before the knee extends / touchdown counts
    swing_kp_hip=200.0, swing_kd_hip=10.0,     # N m/rad, N m s/rad
    swing_kp_knee=300.0, swing_kd_knee=8.0,
    stance_kp_knee=500.0, stance_kd_knee=10.0,
    kp_pitch=40.0, kd_pitch=2.0, pitch_d=0.0,  # stance hip attitude servo
    tau_sweep=(0.0, 0.0),   # N m, feed-forward stance hip torque (negative sweeps back)
    thrust0=(0.3, 0.3),     # rad, nominal knee extension in decompression (back, front)
    kH=3.0,                 # rad per m of apex-height error
    H_d=(0.62, 0.62),       # m, desired ballistic hip apex (back, front)
    stance_rule="spring",   # "spring" or "clock"
    t_stance=0.15,          # s, stance time of the clock rule
    min_stance=0.04,
    ki=0.0,             # m/m, integral speed gain of foot placement
    gate_delay=0.03,    # s, a swing leg readies for landing only this long after the other
                        #    leg has left stance (enforces back -> flight -> front -> flight)
    gate=1.0,           # 1: alternation gate on, 0: off
    t_sw_min=0.08,      # s, shortest swing before the knee extends for landing
    thrust_max=0.6,
    t_retract=0.0,      # s, after lift-off the hip only damps while the knee folds (toe clears)
)


class Clocked(SpeedCommanded, Controller):
    name = "clocked-proto"
    PARAMS: list | dict = {}

    def __init__(self, configs, layout, kp):
        super().__init__(configs, layout, kp)
        self._init_command(configs)
        n = self.nsim
        plist = self.PARAMS if isinstance(self.PARAMS, list) else [self.PARAMS] * n
        assert len(plist) >= n, "PARAMS shorter than the batch"
        P = [dict(DEFAULTS, **p) for p in plist[:n]]

        def col(k):
            return np.array([[np.broadcast_to(np.asarray(p[k], float), (2,))[j] for j in range(2)]
                             for p in P])  # (n, 2)
        self.P = {k: col(k) for k in DEFAULTS if k != "stance_rule"}
        self.clock_rule = np.array([[p["stance_rule"] == "clock"] * 2 for p in P])
        c0 = configs[0]
        self.l1 = c0.robot.thigh_length
        self.l2 = c0.robot.shank_length
        self.L0 = c0.robot.spring_free_length
        self.half = c0.robot.hip_spacing / 2
        self.h0 = layout.trunk_height0
        self.incline = np.array([[c.scenario.incline] for c in configs])
        self.lim = np.array([50.0, 100.0])
        self._ctrl = np.zeros((n, layout.nu))
        td_k = self.P["td_knee"]
        self.r_td = np.sqrt(self.l1 ** 2 + self.L0 ** 2 + 2 * self.l1 * self.L0 * np.cos(td_k))
        self.td_offset = leg_offset(td_k, self.l1, self.L0)
        self.sign = np.array([-1.0, 1.0])
        self._min_flight = np.array([[c.gait.min_flight] for c in configs])

    # ------------------------------------------------------------------
    def _fresh(self, ids):
        self.v_f[ids] = np.nan
        self.ts[ids] = self.P["ts0"][ids]
        self.thrust[ids] = self.P["thrust0"][ids]
        self.t_last[ids] = np.nan
        self.vint[ids] = 0.0
        self.t_other_off[ids] = -np.inf

    def reset(self, time, detector):
        n = self.nsim
        self.v_f = np.full(n, np.nan)
        self.ts = self.P["ts0"].copy()
        self.thrust = self.P["thrust0"].copy()
        self.t_last = np.full(n, np.nan)
        self.vint = np.zeros(n)
        self.t_other_off = np.full((n, 2), -np.inf)
        self.phi_td = np.full((n, 2), 0.1)
        self._ended = False
        st = ControllerState.initial(time, detector.contact, self.phi_td)
        return st

    def reset_rows(self, ids, time, qpos, qvel, detector, state):
        self._fresh(ids)
        state.restart_rows(ids, time, detector.contact, self.phi_td)

    # ------------------------------------------------------------------
    def __call__(self, time, qpos, qvel, detector, state):
        L = self.layout
        P = self.P
        th = qpos[:, L.pitch:L.pitch + 1]
        thd = qvel[:, L.pitch_dof:L.pitch_dof + 1]
        hip, knee, spr = qpos[:, L.hip], qpos[:, L.knee], qpos[:, L.spring]
        hipd, kneed, sprd = qvel[:, L.hip_dof], qvel[:, L.knee_dof], qvel[:, L.spring_dof]
        lower = self.l2 + spr
        phi = th + hip + np.arctan2(lower * np.sin(knee), self.l1 + lower * np.cos(knee))
        # forward speed along the ground, low-passed
        v = qvel[:, L.rootx_dof]
        if self.t_last[0] != self.t_last[0]:  # first call
            self.v_f[:] = v
            self.t_last[:] = time
        dt = np.maximum(time - self.t_last, 0.0)
        self.t_last[:] = time
        a = dt / (P["v_filter"][:, 0] + dt)
        self.v_f += a * (v - self.v_f)
        vd = self.speed_command(time)
        self.vint = np.clip(self.vint + dt * (v - vd), -2.0, 2.0)
        # hip heights / vertical velocities (ground frame)
        zh = self.h0 + qpos[:, L.rootz:L.rootz + 1] + self.sign * self.half * np.sin(th)
        zhd = qvel[:, L.rootz_dof:L.rootz_dof + 1] + self.sign * self.half * np.cos(th) * thd

        mode = state.mode
        since = time[:, None] - state.t_switch
        contact = detector.contact
        swing = mode == SWING
        other_free = time[:, None] - self.t_other_off[:, ::-1] >= P["gate_delay"]
        other_free |= P["gate"] < 0.5
        ready = (since >= P["t_sw_min"]) & other_free & ((state.mode[:, ::-1] != STANCE) | (P["gate"] < 0.5))
        near = (phi >= state.touchdown_angle - self.incline - P["window"]) & ready
        touchdown = swing & contact & (since >= self._min_flight) & near
        stance = mode == STANCE
        spring_done = (lower >= self.L0) & (sprd > 0)
        clock_done = since >= P["t_stance"]
        done = np.where(self.clock_rule, clock_done, spring_done) & (since >= P["min_stance"])
        left = stance & ~contact & (since >= P["min_stance"])
        end = stance & (done | left)
        unload = mode == UNLOAD
        lifted = unload & ~contact
        # events
        if end.any():
            state.push_end[:] = np.where(left & ~done, _LEFT,
                                         np.where(self.clock_rule, _CLOCK, _SPRING)) * end
        elif self._ended:
            state.push_end[:] = 0
        self._ended = bool(end.any())
        # stance-time estimate and thrust at touchdown
        if end.any():
            w = P["ts_filter"]
            self.ts = np.where(end, (1 - w) * self.ts + w * since, self.ts)
        if touchdown.any():
            H = zh + zhd * np.abs(zhd) / (2 * G)
            new = np.clip(P["thrust0"] + P["kH"] * (P["H_d"] - H), 0.0, P["thrust_max"])
            self.thrust = np.where(touchdown, new, self.thrust)
        # foot placement chosen at lift-off (and tracked through swing)
        if (end | lifted).any() or True:
            x = (self.v_f[:, None] * self.ts / 2
                 + P["kv"] * (self.v_f[:, None] - vd[:, None]) + P["ki"] * self.vint[:, None])
            phi_new = np.arcsin(np.clip(x / self.r_td, -0.9, 0.9))
            phi_new = np.clip(phi_new, P["phi_min"], P["phi_max"])
            # the placement follows the speed through swing, frozen once near touchdown
            upd = (swing & ~near) | end | unload
            state.touchdown_angle[:] = np.where(upd, phi_new, state.touchdown_angle)
        # mode switches
        np.putmask(mode, end & contact, UNLOAD)
        np.putmask(mode, end & ~contact, SWING)
        np.putmask(mode, lifted, SWING)
        np.putmask(mode, touchdown, STANCE)
        np.copyto(state.t_switch, time[:, None], where=touchdown | end | lifted)
        np.copyto(self.t_other_off, time[:, None], where=end)
        stance, swing, unload = mode == STANCE, mode == SWING, mode == UNLOAD

        # ---------- torques
        td_vert = state.touchdown_angle - self.incline  # from the ground normal
        hip_target = td_vert - th - self.td_offset
        near = (phi >= td_vert - P["window"]) & ready
        knee_target = np.where(swing & near, P["td_knee"], P["swing_knee"])
        tau_h_sw = P["swing_kp_hip"] * (hip_target - hip) - P["swing_kd_hip"] * hipd
        retract = swing & (since < P["t_retract"])
        tau_h_sw = np.where(retract, -P["swing_kd_hip"] * hipd, tau_h_sw)
        tau_k_sw = P["swing_kp_knee"] * (knee_target - knee) - P["swing_kd_knee"] * kneed
        tau_h_st = (P["kp_pitch"] * (th - P["pitch_d"]) + P["kd_pitch"] * thd + P["tau_sweep"])
        k_st = P["td_knee"] - self.thrust * (sprd > 0)
        tau_k_st = P["stance_kp_knee"] * (k_st - knee) - P["stance_kd_knee"] * kneed
        tau_h = np.where(stance, tau_h_st, tau_h_sw)
        tau_k = np.where(stance, tau_k_st, tau_k_sw)
        ctrl = self._ctrl
        ctrl[:, L.hip_act] = np.clip(tau_h, -self.lim[0], self.lim[0])
        ctrl[:, L.knee_act] = np.clip(tau_k, -self.lim[1], self.lim[1])
        ctrl[:, L.hip_servo] = 0.0
        ctrl[:, L.knee_servo] = 0.0
        return ctrl
