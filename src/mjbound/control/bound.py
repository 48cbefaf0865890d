"""The bound controller: a regular bound at any speed command (Raibert's three parts,
one stance-end rule, every mode change dated within its tick). Its design and
measurements: docs/bound.md.

Per leg (0 back, 1 front), modes SWING -> STANCE -> SWING:

* touchdown: the filtered contact after `gait.min_flight` of swing, counted only once
  the leg has swung within `bound.touchdown_window` of its touchdown angle (an earlier
  contact is a swing strike, not a stance);
* one rule ends every stance: the leg spring back at its free length and extending
  (`push_end` bit ``spring_extended``), or, a backstop, the stance outlasting
  `bound.stance_limit` of the leg's measured stance times (``overdue``). A toe's
  lift-off, which chatters on and off the floor in late stance, switches no law. The
  paper's law lets four rules compete, and that competition measured as the source of
  its chaotic stride (docs/results.md).

Every mode change is dated within its tick and the late switch's impulse made up on
the next one (`switching`), so the stride map is continuous in the state.

Laws, every torque clipped to `bound.hip_torque_limit` / `bound.knee_torque_limit`
(within the model's actuatorfrcrange) and evaluated at every tick of `CONTROL_PERIOD`,
held between ticks (the model's servos off):

* foot placement, through swing until the leg nears touchdown (Raibert's neutral point):
  phi_td = asin((v_f T_s / 2 + k_v (v_f - v_d)) / r_td), v_f the forward speed
  low-passed, T_s the leg's measured stance time low-passed, r_td the hip-toe length at
  the touchdown knee with the spring free;
* stance hip (attitude and speed): tau = kp theta + kd theta_dot + the leg's sweep
  torque + k_s (v_f - v_d) + k_i e, e the integral of (v - v_d) clipped to
  ±`bound.speed_integral_limit` (a positive hip torque pitches the trunk nose down
  through the reaction; a negative one sweeps the leg back and drives the trunk on);
* stance knee (thrust): a PD to the touchdown flexion, extended by the thrust from the
  spring's first extension to the stance's end (Raibert's thrust from maximum
  compression, latched: a thrust that acts only while the spring extends chatters
  tick by tick, since the thrust itself compresses the spring); the thrust is set at
  touchdown from the hip's ballistic apex H = z + z_dot |z_dot| / 2g,
  thrust = clip(thrust0 + k_H (H_d - H), 0, thrust_limit), which regulates each hop's
  energy;
* swing: hip PD to the touchdown posture (only damping for `bound.retract_time` after
  lift-off, so the folding toe clears the ground), knee PD folded to
  `bound.swing_knee`, extended to the touchdown flexion as the leg nears touchdown.

Start-up: the command v_d the laws follow is the command ramped at
`bound.command_rate` from the forward speed the run starts at, and the gains are those
of `bound.schedule` at it. A run that starts at its command runs its gait from the
first tick; one that starts elsewhere, a standstill too, hops at its start speed and
accelerates (or slows) on the schedule's gaits to the command.
"""

from __future__ import annotations

from typing import ClassVar, Sequence

import numpy as np

from ..config import RunConfig, replace
from ..robot.model import GRAVITY, Layout, leg_offset, leg_reach
from . import bound_schedule, switching
from .base import (
    PUSH_END_BIT,
    STANCE,
    SWING,
    Controller,
    ControllerState,
    SpeedCommanded,
    column,
    per_leg,
)
from .bound_one import OneBound
from .switching import Timed, clip

_SPRING, _OVERDUE = PUSH_END_BIT["spring_extended"], PUSH_END_BIT["overdue"]

#: s: the controller's tick (every second physics step). Its searched gains are tuned
#: to it: the latched sets fall within 5 s at 5 ms.
CONTROL_PERIOD = 0.0005

#: bound field -> (attribute, leg column or None for a per-simulation column)
_ATTR = {"touchdown_knee": ("td_knee", None), "swing_knee": ("swing_knee", None),
         "touchdown_window": ("window", None), "min_swing": ("min_swing", None),
         "retract_time": ("retract", None), "swing_hip_kp": ("sw_kp_h", None),
         "swing_knee_kp": ("sw_kp_k", None), "stance_knee_kp": ("st_kp_k", None),
         "back_thrust": ("thrust0", 0), "front_thrust": ("thrust0", 1),
         "thrust_limit": ("thrust_limit", None), "apex_height": ("apex_height", None),
         "apex_gain": ("apex_gain", None), "speed_gain": ("k_v", None),
         "pitch_kp": ("pitch_kp", None), "pitch_kd": ("pitch_kd", None),
         "back_sweep_torque": ("sweep", 0), "front_sweep_torque": ("sweep", 1),
         "sweep_speed_gain": ("k_s", None), "sweep_integral_gain": ("k_i", None),
         "hip_torque_limit": ("lim_h", None), "knee_torque_limit": ("lim_k", None),
         "speed_integral_limit": ("e_max", None)}

#: What the dated switching keeps from the last tick (`switching`): the quantities
#: whose crossings date events, and the conditions whose changes weigh the laws.
_BEFORE_FLOAT = ("apex", "placed", "sprd", "reach", "extension", "touch")
_BEFORE_BOOL = ("damp", "knee_near", "extending", "near", "contact")


class BoundController(SpeedCommanded, Controller):
    """Raibert-style bound with one stance-end rule, apex thrust and a pitch servo."""

    name = "bound"
    memory_names = ("speed_filtered", "back_stance_time", "front_stance_time",
                    "back_thrust", "front_thrust", "speed_integral", "command_ramped",
                    "back_touchdown_angle", "front_touchdown_angle", "back_thrusting",
                    "front_thrusting")
    memory_scales = (0.1, 0.01, 0.01, 0.01, 0.01, 0.01, 0.1, 0.01, 0.01, 1.0, 1.0)
    #: A batch of one ticks in Python numbers (`bound_one`, the same bits at a fraction
    #: of the array code's cost on two legs); False: the array code (the tests compare).
    scalar_one: ClassVar[bool] = True

    @classmethod
    def configure(cls, config: RunConfig) -> RunConfig:
        """The config at this controller's tick."""
        if config.bound.schedule != "none":
            bound_schedule.load(config.bound.schedule)  # a bad schedule is refused first
        return replace(config, {"solver.control_period": CONTROL_PERIOD})

    def __init__(self, configs: Sequence[RunConfig], layout: Layout, kp: np.ndarray):
        super().__init__(configs, layout, kp)
        self._init_command(configs)
        col = lambda f: column(configs, f)  # noqa: E731
        g = lambda name: col(lambda c: getattr(c.bound, name))  # noqa: E731
        legs = lambda name: per_leg(configs, f"back_{name}", f"front_{name}",  # noqa: E731
                                    section="bound")
        self.td_knee, self.swing_knee = g("touchdown_knee"), g("swing_knee")
        self.window, self.min_swing = g("touchdown_window"), g("min_swing")
        self.retract = g("retract_time")
        self.sw_kp_h, self.sw_kd_h = g("swing_hip_kp"), g("swing_hip_kd")
        self.sw_kp_k, self.sw_kd_k = g("swing_knee_kp"), g("swing_knee_kd")
        self.st_kp_k, self.st_kd_k = g("stance_knee_kp"), g("stance_knee_kd")
        self.thrust0, self.thrust_limit = legs("thrust"), g("thrust_limit")
        self.apex_height, self.apex_gain = g("apex_height"), g("apex_gain")
        self.k_v, self.v_tau = g("speed_gain"), g("speed_filter")[:, 0]
        self.ts0, self.ts_weight = g("stance_time_guess"), g("stance_time_filter")
        self.phi_min, self.phi_max = g("min_touchdown_angle"), g("max_touchdown_angle")
        self.min_stance, self.stance_limit = g("min_stance"), g("stance_limit")
        self.pitch_kp, self.pitch_kd = g("pitch_kp"), g("pitch_kd")
        self.sweep = legs("sweep_torque")
        self.k_s, self.k_i = g("sweep_speed_gain"), g("sweep_integral_gain")
        self.e_max = g("speed_integral_limit")
        # the model's range bounds the controller's own limits, also where a schedule sets them
        self.model_h = col(lambda c: c.robot.hip_torque_limit)
        self.model_k = col(lambda c: c.robot.knee_torque_limit)
        self.lim_h, self.lim_k = g("hip_torque_limit"), g("knee_torque_limit")
        self.min_flight = col(lambda c: c.gait.min_flight)
        self.incline = col(lambda c: c.scenario.incline)
        self.thigh = col(lambda c: c.robot.thigh_length)
        self.shank = col(lambda c: c.robot.shank_length)
        self.free = col(lambda c: c.robot.spring_free_length)
        half = col(lambda c: c.robot.hip_spacing / 2)
        self.hip_arm = np.hstack([-half, half])  # back hip behind the CoM, front ahead
        self._posture()
        # the config's values of the scheduled fields: a restarted row starts from them,
        # as a new run does, whatever command the schedule last set
        self._configured = {attr: getattr(self, attr).copy() for attr, _ in _ATTR.values()}
        self.h0 = layout.trunk_height0
        n = self.nsim
        # a run's incline is fixed: each (schedule, incline) group reads one speed table
        keys = [(c.bound.schedule, float(c.scenario.incline)) for c in configs]
        self._schedules = []
        for name, incline in sorted(set(keys)):
            if name != "none":
                schedule = bound_schedule.load(name)
                self._schedules.append((np.array([i for i, k in enumerate(keys)
                                                  if k == (name, incline)]),
                                        schedule.fields, schedule.speeds,
                                        schedule.on(incline)))
        self.rate = g("command_rate")[:, 0]
        self.v_s = np.full(n, np.nan)  # the ramped command the schedule is read at
        self._applied = np.full(n, np.nan)  # the ramped command the gains were set at
        self._ctrl = np.zeros((n, layout.nu))
        self.v_f = np.full(n, np.nan)
        self.t_last = np.full(n, np.nan)
        self.ts = np.repeat(self.ts0, 2, axis=1)
        self.thrust = self.thrust0.copy()
        self.e = np.zeros(n)
        self._ended = False
        self._state: ControllerState | None = None
        self._before = {name: np.full((n, 2), np.nan) for name in _BEFORE_FLOAT}
        self._before.update({name: np.zeros((n, 2), bool) for name in _BEFORE_BOOL})
        self._off_held = np.ones((n, 2))
        self._near_args, self._near_timed = None, None
        self._ones = np.ones((n, 2))
        self.thrusting = np.zeros((n, 2), bool)  # a latched thrust is on
        self._one = OneBound(self) if n == 1 and self.scalar_one else None

    def _posture(self) -> None:
        self.r_td = leg_reach(self.td_knee, self.thigh, self.free)
        self.td_offset = leg_offset(self.td_knee, self.thigh, self.free)
        if getattr(self, "_one", None) is not None:
            self._one.stale()  # its gains are read again

    def _ramp(self, vd: np.ndarray, v: np.ndarray, dt: np.ndarray) -> None:
        """Follow the command vd at most `bound.command_rate` fast, from the forward
        speed v the run starts at; set the scheduled gains at the ramped command where
        it moved."""
        step = self.rate * dt
        self.v_s = np.where(np.isnan(self.v_s), v, self.v_s + clip(vd - self.v_s, -step, step))
        if not self._schedules or (self.v_s == self._applied).all():
            return
        self._reschedule()

    def _reschedule(self) -> None:
        """Set the scheduled gains at the ramped command v_s and the scenario's incline."""
        self._applied = self.v_s.copy()
        for ids, fields, speeds, values in self._schedules:
            table = bound_schedule.interpolate(speeds, values, self.v_s[ids])
            for j, name in enumerate(fields):
                attr, leg = _ATTR[name]
                getattr(self, attr)[ids, 0 if leg is None else leg] = table[:, j]
        self._posture()

    def reset(self, time: np.ndarray, detector) -> ControllerState:
        self._fresh(np.arange(self.nsim))
        self._ended = False
        self._state = ControllerState.initial(time, detector.contact,
                                              np.full((self.nsim, 2), 0.1))
        return self._state

    def reset_rows(self, ids, time, qpos, qvel, detector, state) -> None:
        self._fresh(ids)
        state.restart_rows(ids, time, detector.contact, np.full((self.nsim, 2), 0.1))

    def memory(self) -> np.ndarray:
        if self._one is not None and self._state is not None:
            # one simulation: a row from Python numbers, the same values as below
            ts, thrust = self.ts[0].tolist(), self.thrust[0].tolist()
            td, on = self._state.touchdown_angle[0].tolist(), self.thrusting[0].tolist()
            return np.array([[float(self.v_f[0]), *ts, *thrust, float(self.e[0]),
                              float(self.v_s[0]), *td, float(on[0]), float(on[1])]])
        m = np.empty((self.nsim, len(self.memory_names)))
        m[:, 0], m[:, 1:3], m[:, 3:5] = self.v_f, self.ts, self.thrust
        m[:, 5], m[:, 6] = self.e, self.v_s
        m[:, 7:9] = self._state.touchdown_angle if self._state is not None else np.nan
        m[:, 9:11] = self.thrusting
        return m

    def set_memory(self, ids, values) -> None:
        values = np.asarray(values, dtype=float)
        self.v_f[ids], self.ts[ids] = values[:, 0], values[:, 1:3]
        self.thrust[ids], self.e[ids], self.v_s[ids] = values[:, 3:5], values[:, 5], values[:, 6]
        self._applied[ids] = np.nan
        self._state.touchdown_angle[ids] = values[:, 7:9]
        self.thrusting[ids] = values[:, 9:11] > 0.5

    def _fresh(self, ids) -> None:
        for attr, values in self._configured.items():
            getattr(self, attr)[ids] = values[ids]
        self._posture()
        # NaN marks a row whose filters start from the state at its next tick
        self.v_f[ids] = np.nan
        self.t_last[ids] = np.nan
        self.ts[ids] = self.ts0[ids]
        self.thrust[ids] = self.thrust0[ids]
        self.e[ids] = 0.0
        self.v_s[ids] = np.nan
        self._applied[ids] = np.nan
        for name in _BEFORE_FLOAT:
            self._before[name][ids] = np.nan
        for name in _BEFORE_BOOL:
            self._before[name][ids] = False
        self._off_held[ids] = 1.0
        self.thrusting[ids] = False
        if self._one is not None:
            self._one.fresh()

    def __call__(self, time, qpos, qvel, detector, state: ControllerState) -> np.ndarray:
        if self._one is not None:
            return self._one(time, qpos, qvel, detector, state)
        L = self.layout
        th = qpos[:, L.pitch:L.pitch + 1]
        thd = qvel[:, L.pitch_dof:L.pitch_dof + 1]
        hip, knee, spr = qpos[:, L.hip], qpos[:, L.knee], qpos[:, L.spring]
        hipd, kneed, sprd = qvel[:, L.hip_dof], qvel[:, L.knee_dof], qvel[:, L.spring_dof]
        lower = self.shank + spr
        phi = th + hip + leg_offset(knee, self.thigh, lower)
        v = qvel[:, L.rootx_dof]
        new = np.isnan(self.v_f)
        if new.any():
            self.v_f[new] = v[new]
        fresh = np.isnan(self.t_last)
        if fresh.any():
            self.t_last[fresh] = time[fresh]
        dt = np.maximum(time - self.t_last, 0.0)
        self.t_last[:] = time
        self.v_f += dt / (self.v_tau + dt) * (v - self.v_f)
        # the laws follow the command as ramped from the run's start (any start, a
        # standstill too, accelerates on its gait) and the schedule's gains with it
        self._ramp(self.speed_command(time), v, dt)
        vd = self.v_s
        e_max = self.e_max[:, 0]
        self.e = clip(self.e + dt * (v - vd), -e_max, e_max)
        # hip heights and vertical speeds in the ground's frame
        z_hip = self.h0 + qpos[:, L.rootz:L.rootz + 1] + self.hip_arm * np.sin(th)
        zd_hip = qvel[:, L.rootz_dof:L.rootz_dof + 1] + self.hip_arm * np.cos(th) * thd

        mode = state.mode
        now = time[:, None]
        dtc = dt[:, None]
        since = now - state.t_switch
        swing, stance = mode == SWING, mode == STANCE
        td_vert = state.touchdown_angle - self.incline  # from the ground normal
        reach = phi - (td_vert - self.window)  # >= 0: the leg is within the window
        extension = lower - self.free
        late, touchdown, end, done = self._events(detector, dtc, since, reach, extension,
                                                  sprd, swing, stance)
        changed = touchdown | end
        # each change dated at its event: `late` is the share of the last tick since then
        t_event = now - late * dtc
        if end.any():
            state.push_end[:] = np.where(done, _SPRING, _OVERDUE) * end
            w, lasted = self.ts_weight, t_event - state.t_switch
            # a stance whose start the run did not see (a start on the gait, its t_switch
            # -inf) measures nothing
            measured = end & np.isfinite(lasted)
            self.ts = np.where(measured, (1 - w) * self.ts + w * lasted, self.ts)
        elif self._ended:
            state.push_end[:] = 0
        self._ended = bool(end.any())
        b = self._before
        # the hip's ballistic apex: read at a touchdown, and kept for dating the next one
        apex = z_hip + zd_hip * np.abs(zd_hip) / (2 * GRAVITY)
        if touchdown.any():
            at = switching.back(apex, b["apex"], late)
            thrust = clip(self.thrust0 + self.apex_gain * (self.apex_height - at),
                          0.0, self.thrust_limit)
            self.thrust = np.where(touchdown, thrust, self.thrust)
        # neutral-point placement, followed through swing, frozen as the leg nears touchdown
        x = self.v_f[:, None] * self.ts / 2 + self.k_v * (self.v_f[:, None] - vd[:, None])
        placed = clip(np.arcsin(clip(x / self.r_td, -0.9, 0.9)), self.phi_min, self.phi_max)
        near_now = (reach >= 0) & (since >= self.min_swing)
        follow = (swing & ~near_now) | end
        # a leg that came near within the tick holds the placement of that moment
        froze = swing & near_now & ~b["near"]
        held = state.touchdown_angle
        if froze.any():
            frozen = switching.back(placed, b["placed"], self._near().held)
            held = np.where(froze, frozen, held)
        state.touchdown_angle[:] = np.where(follow, placed, held)

        old_mode, old_since = mode.copy(), since
        np.putmask(mode, end, SWING)
        np.putmask(mode, touchdown, STANCE)
        np.copyto(state.t_switch, t_event, where=changed)
        # the laws' timers from the dated change
        since = now - state.t_switch
        old_td_vert, td_vert = td_vert, state.touchdown_angle - self.incline
        swing = mode == SWING
        reach = phi - (td_vert - self.window)
        near = (reach >= 0) & (since >= self.min_swing)
        damp = swing & (since < self.retract)
        knee_near = swing & near
        # the thrust: on from the spring's first extension in this stance until its end
        self.thrusting = (mode == STANCE) & ~touchdown & (self.thrusting | (sprd > 0))
        extending = self.thrusting
        # a condition that turned within the tick with no mode change weighs its law by
        # when it turned (switching.weight); a mode change is made up below (a condition
        # that did not turn reads no date: its weight is 1 or 0 alike)
        dated = ~changed
        ones = self._ones
        w_damp = switching.weight(damp, b["damp"], dated * switching.held_since(
            since - self.retract, dtc) if (damp != b["damp"]).any() else ones)
        w_near = switching.weight(knee_near, b["knee_near"], dated * self._near().held
                                  if (knee_near != b["knee_near"]).any() else ones)
        w_ext = switching.weight(extending, b["extending"], dated * switching.crossing(
            sprd, b["sprd"]).held if (extending != b["extending"]).any() else ones)
        tau_h, tau_k = self._law(mode == STANCE, w_damp, w_near, w_ext, th, thd, hip, hipd,
                                 knee, kneed, td_vert, vd)
        if changed.any():
            # the law each changed leg left, at this state, for the share of the last
            # tick it acted past its event
            old_h, old_k = self._law(
                old_mode == STANCE, (old_mode == SWING) & (old_since < self.retract),
                b["knee_near"], extending, th, thd, hip, hipd, knee, kneed, old_td_vert, vd)
            gain = np.where(changed, late, 0.0)
            tau_h = switching.make_up(tau_h, old_h, gain)
            tau_k = switching.make_up(tau_k, old_k, gain)
        b.update(apex=apex, placed=placed, damp=damp, knee_near=knee_near,
                 extending=extending, sprd=sprd, near=near, reach=reach, extension=extension,
                 touch=detector.touch.copy(), contact=detector.contact.copy())
        ctrl = self._ctrl
        lim_h = np.minimum(self.lim_h, self.model_h)
        lim_k = np.minimum(self.lim_k, self.model_k)
        ctrl[:, L.hip_act] = clip(tau_h, -lim_h, lim_h)
        ctrl[:, L.knee_act] = clip(tau_k, -lim_k, lim_k)
        ctrl[:, L.hip_servo] = 0.0
        ctrl[:, L.knee_servo] = 0.0
        return ctrl

    def _events(self, detector, dt, since, reach, extension, sprd, swing, stance):
        """The mode changes of this tick, each dated within it (`switching`): the share
        of the tick since the touchdown or stance end each leg had, and the conditions
        (touchdown, end, done: the spring ended the stance)."""
        b = self._before
        contact = self._contact_timed(detector, dt)
        near_value = (reach >= 0) & (since >= self.min_swing)
        self._near_args, self._near_timed = (reach, b["reach"], since, dt), None
        limit = np.where(self.stance_limit > 0, self.stance_limit * self.ts, np.inf)
        # most ticks change no mode: their conditions' values suffice (no date is read)
        c, dwelt = contact.value, since >= self.min_stance
        touchdown = swing & c & (since >= self.min_flight) & near_value
        done = (extension >= 0) & (sprd > 0) & dwelt
        end = stance & (done | (since >= limit))
        if not (touchdown | end).any():
            return np.zeros_like(reach), touchdown, end, done
        near = self._near()
        in_swing = Timed(swing, switching.held_since(since, dt))
        in_stance = Timed(stance, in_swing.held)
        dwell = switching.timer(since, self.min_stance, dt)
        touchdown = in_swing & contact & switching.timer(since, self.min_flight, dt) & near
        done = (switching.crossing(extension, b["extension"])
                & switching.crossing(sprd, b["sprd"]) & dwell)
        done = Timed(done.value & (sprd > 0), done.held)  # sprd > 0, not >= 0
        # the backstop: a spring kept from its free length (a toe hammering under the
        # thrust) would hold the leg in its stance sweep
        end = in_stance & (done | switching.timer(since, limit, dt))
        late = np.where(touchdown.value, touchdown.held, np.where(end.value, end.held, 0.0))
        return late, touchdown.value, end.value, done.value

    def _near(self) -> Timed:
        """This tick's `near` (the leg within its window, past its shortest swing),
        dated; computed when a date is read."""
        if self._near_timed is None:
            reach, reach_before, since, dt = self._near_args
            self._near_timed = (switching.crossing(reach, reach_before)
                                & switching.timer(since, self.min_swing, dt))
        return self._near_timed

    def _contact_timed(self, detector, dt) -> Timed:
        """The filtered contact, dated: a touchdown by the touch force's crossing of
        touch_on within the tick, a lift-off (accepted a debounce after the force fell
        below touch_off) by that fall's crossing, kept since."""
        b, f, c = self._before, detector.touch, detector.contact
        on, off = detector.touch_on, detector.touch_off
        fell = (b["touch"] >= off) & (f < off)
        if fell.any():
            with np.errstate(divide="ignore", invalid="ignore"):
                self._off_held = np.where(fell, clip((off - f) / (b["touch"] - f), 0, 1),
                                          self._off_held)
        turned_on = c & ~b["contact"]
        turned_off = ~c & b["contact"]
        if not turned_on.any():
            return Timed(c.copy(), np.where(turned_off, self._off_held, 1.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            on_held = clip((f - on) / (f - b["touch"]), 0.0, 1.0)
        on_held[np.isnan(on_held)] = 0.0
        held = np.where(turned_on, on_held, np.where(turned_off, self._off_held, 1.0))
        return Timed(c.copy(), held)

    def _law(self, stance, w_damp, w_near, w_ext, th, thd, hip, hipd, knee, kneed,
             td_vert, vd):
        """Unclipped (hip, knee) torques of each leg's law; the weights select the
        retraction, the knee's touchdown target and the thrust (bool: as they are;
        float: blended, `switching.mix`)."""
        mix = switching.mix
        hip_target = td_vert - th - self.td_offset
        tau_h_swing = mix(w_damp, -self.sw_kd_h * hipd,
                          self.sw_kp_h * (hip_target - hip) - self.sw_kd_h * hipd)
        knee_target = mix(w_near, self.td_knee, self.swing_knee)
        tau_k_swing = self.sw_kp_k * (knee_target - knee) - self.sw_kd_k * kneed
        drive = self.k_s * (self.v_f - vd)[:, None] + self.k_i * self.e[:, None]
        tau_h_stance = self.pitch_kp * th + self.pitch_kd * thd + self.sweep + drive
        knee_stance = self.td_knee - self.thrust * w_ext
        tau_k_stance = self.st_kp_k * (knee_stance - knee) - self.st_kd_k * kneed
        return (np.where(stance, tau_h_stance, tau_h_swing),
                np.where(stance, tau_k_stance, tau_k_swing))

