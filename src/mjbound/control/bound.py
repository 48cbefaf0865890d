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
the next one, so the stride map is continuous in the state. The tick is compiled
(`bound_tick`: numba, libm's transcendentals), the same kernels for a single run
and a batch.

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

from typing import Sequence

import numpy as np

from ..config import RunConfig, replace
from ..robot.model import Layout
from . import bound_schedule
from .base import Controller, ControllerState, SpeedCommanded, column, per_leg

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
         "speed_integral_limit": ("e_max", None), "swing_hip_rate_gain": ("sw_ff", None)}



class BoundController(SpeedCommanded, Controller):
    """Raibert-style bound with one stance-end rule, apex thrust and a pitch servo."""

    name = "bound"
    memory_names = ("speed_filtered", "back_stance_time", "front_stance_time",
                    "back_thrust", "front_thrust", "speed_integral", "command_ramped",
                    "back_touchdown_angle", "front_touchdown_angle", "back_thrusting",
                    "front_thrusting")
    memory_scales = (0.1, 0.01, 0.01, 0.01, 0.01, 0.01, 0.1, 0.01, 0.01, 1.0, 1.0)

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
        self.sw_ff = g("swing_hip_rate_gain")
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
        # the touchdown posture's reach and angle: `_posture` sets them (bt.posture)
        self.r_td, self.td_offset = np.zeros_like(self.td_knee), np.zeros_like(self.td_knee)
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
        self._ctrl = np.zeros((n, layout.nu))
        self._compile_layout(n, layout)

    def _compile_layout(self, n: int, layout: Layout) -> None:
        """The compiled tick's arrays (`bound_tick`): the gains in one matrix, what a
        tick carries to the next in two (floats, flags), each attribute a view of its
        columns, so that the schedule, a restart and set_memory write what the kernels
        read; a tick's scratch."""
        from . import bound_tick as bt  # here: importing numba costs the CLI's start

        self._tick = bt
        # each schedule's fields as the gain matrix's columns, for `bt.reschedule`
        self._schedules = [
            (ids, np.ascontiguousarray(speeds, dtype=float),
             np.ascontiguousarray(values, dtype=float),
             np.array([bt.GAINS.index(attr) if leg is None else
                       len(bt.GAINS) + 2 * bt.GAINS_PER_LEG.index(attr) + leg
                       for attr, leg in (_ATTR[f] for f in fields)], dtype=np.int64))
            for ids, fields, speeds, values in self._schedules]
        G = np.empty((n, bt.NGAIN))
        for k, name in enumerate(bt.GAINS):
            G[:, k] = getattr(self, name)[:, 0]
            setattr(self, name, G[:, k:k + 1])
        for k, name in enumerate(bt.GAINS_PER_LEG):
            G[:, len(bt.GAINS) + 2 * k:len(bt.GAINS) + 2 * k + 2] = getattr(self, name)
            setattr(self, name, G[:, len(bt.GAINS) + 2 * k:len(bt.GAINS) + 2 * k + 2])
        for name, col in zip(bt.GAINS_PER_SIM, (bt.V_TAU, bt.RATE)):
            G[:, col] = getattr(self, name)
            setattr(self, name, G[:, col])
        # the config's values of the scheduled fields: a restarted row starts from them,
        # as a new run does, whatever command the schedule last set
        self._configured = {attr: getattr(self, attr).copy() for attr, _ in _ATTR.values()}
        self._G = G
        self._M = np.zeros((n, bt.NMEMORY))
        self._F = np.zeros((n, bt.NFLAGS), bool)
        for matrix, columns in ((self._M, bt.MEMORY), (self._F, bt.FLAGS)):
            for name, (col, width) in columns.items():
                setattr(self, name, matrix[:, col] if width == 1 else matrix[:, col:col + width])
        self._before = {name: getattr(self, name) for name in (*bt.MEMORY, *bt.FLAGS)
                        if name.startswith("before_")}
        self._S = np.zeros((n, bt.NSCRATCH))
        self._Sf = np.zeros((n, bt.NSCRATCH_FLAGS), bool)
        self._offset = np.zeros((n, 2))
        self._placement = np.zeros((n, 2))
        self._index = bt.index_of(layout)
        self._memory = np.zeros((n, len(self.memory_names)))
        self._memory_stale = True  # set_memory or a restart since the last tick
        self._state: ControllerState | None = None
        self._fresh(np.arange(n))

    def _posture(self) -> None:
        """The touchdown posture's reach and hip-to-toe angle, in their columns."""
        for i in range(self.nsim):
            self._tick.posture(i, self._G)

    def _reschedule(self) -> None:
        """Set the scheduled gains at the ramped command v_s and the scenario's incline."""
        self._applied[:] = self.v_s
        for ids, speeds, values, cols in self._schedules:
            for i in ids:
                self._tick.reschedule(int(i), speeds, values, cols, self._G, self._M)

    def schedule_of(self, sim: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Simulation sim's schedule for `bound_tick.reschedule`: its speeds, its table
        on the run's incline and the gain matrix's column of each field (all empty
        without a schedule)."""
        for ids, speeds, values, cols in self._schedules:
            if sim in ids:
                return speeds, values, cols
        return np.zeros(0), np.zeros((0, 0)), np.zeros(0, np.int64)

    def reset(self, time: np.ndarray, detector) -> ControllerState:
        self._fresh(np.arange(self.nsim))
        self._state = ControllerState.initial(time, detector.contact,
                                              np.full((self.nsim, 2), 0.1))
        return self._state

    def reset_rows(self, ids, time, qpos, qvel, detector, state) -> None:
        self._fresh(ids)
        state.restart_rows(ids, time, detector.contact, np.full((self.nsim, 2), 0.1))

    def memory(self) -> np.ndarray:
        if not self._memory_stale:  # as the last tick wrote it
            return self._memory.copy()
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
        self._memory_stale = True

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
        for values in self._before.values():
            values[ids] = np.nan if values.dtype.kind == "f" else False
        self._off_held[ids] = 1.0
        self.thrusting[ids] = False
        self._ended[ids] = False
        self._memory_stale = True

    def __call__(self, time, qpos, qvel, detector, state: ControllerState) -> np.ndarray:
        bt, S, Sf = self._tick, self._S, self._Sf
        G, M, F, offset = self._G, self._M, self._F, self._offset
        if (bt.tick_start(time, qpos, qvel, self.command_times, self.command_speeds, G, M, S,
                          self._index, offset) and self._schedules):
            self._reschedule()
        bt.tick_rest(time, qpos, qvel, offset, detector.touch, detector.contact,
                     detector.touch_on, detector.touch_off, state.mode, state.t_switch,
                     state.touchdown_angle, state.push_end, G, M, F, S, Sf, self._index,
                     self.h0, self._placement, self._ctrl, self._memory)
        self._memory_stale = False
        return self._ctrl
