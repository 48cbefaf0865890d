"""A speed controller that tracks its command: a gait library interpolated at the
command (feedforward) and feedback on the filtered speed error.

With the paper's torques the open-loop gait runs at 1.3-1.4 m/s whatever its touchdown
posture (docs/tracking/README.md): forward speed is set by the stance effort, not
by foot placement alone. So the feedforward is a library of open-loop gaits, each
found by search for one speed with its posture and stance torques free
(`mjbound.control.gait_library`), interpolated at a ramped copy of the command, v_ff (it
follows the command at most `tracking.command_rate` fast).

Per simulation, every control tick:

* v_f, the trunk's forward speed along the ground, low-passed with time constant
  `tracking.speed_filter` (the speed swings within a stride);
* e, the accumulated speed deficit, the integral of (v_d - v_f), clipped to
  +-`tracking.integral_limit` (anti-windup);
* the library's gait at v_ff, with the stance torques scaled by

      s = 1 + t_v (v_d - v_f) + t_i e      (clipped to [1/S, S])

  and, on a slope, each stance hip adding the torque that carries its share of the
  weight's component along the ground; a pitch and pitch-rate term (the stance
  hips' reaction on the trunk) levels and damps the trunk;

and at each lift-off, the leg's next touchdown angle (Raibert-style placement):

      phi_td = phi_lib(v_ff) + a_v (v_f - v_d) - a_i e.

Optional (gains 0 by default, docs/tracking/README.md): through each
swing the touchdown angle also follows the trunk's attitude, + k_theta theta +
k_omega theta_dot per leg, and each stance's knee torque is scaled by
1 + k_h (v_td + v_ref), v_td the hip's velocity normal to the ground at touchdown
(hop regulation).

The gains' derivation is in docs/tracking/README.md.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..config import RunConfig
from ..config.commands import batch_command
from ..robot.model import GRAVITY, Layout, leg_offset, leg_reach
from . import gait_library
from .base import STANCE, ControllerState, SpeedCommanded, column, per_leg
from .open_loop import OpenLoopController
from .phase import PhaseDetector


class TrackingController(SpeedCommanded, OpenLoopController):
    """Tracks `scenario.speed_command` (the default speed controller)."""

    name = "tracking"

    @classmethod
    def configure(cls, config: RunConfig) -> RunConfig:
        """With `tracking.base = library`, the config with its library's base values
        (the robot and gait set-up the library's gaits were found on)."""
        return gait_library.resolve(config)

    def __init__(self, configs: Sequence[RunConfig], layout: Layout, kp: np.ndarray):
        super().__init__(configs, layout, kp)
        col = lambda f: column(configs, f)  # noqa: E731
        tr = lambda name: col(lambda c: getattr(c.tracking, name))  # noqa: E731
        self.rate = tr("command_rate")[:, 0]
        self.tau = tr("speed_filter")
        self.a_v, self.a_i = tr("angle_kv"), tr("angle_ki")
        self.t_v, self.t_i = tr("torque_kv"), tr("torque_ki")
        self.k_pitch, self.k_pitch_rate = tr("pitch_gain"), tr("pitch_rate_gain")
        self.e_max = tr("integral_limit")
        legs = lambda name: per_leg(configs, f"back_{name}", f"front_{name}",  # noqa: E731
                                     section="tracking")
        self.thrust_gain, self.landing_speed = legs("thrust_gain"), legs("landing_speed")
        self.td_pitch = legs("touchdown_pitch_gain")
        self.td_pitch_rate = legs("touchdown_pitch_rate_gain")
        half = col(lambda c: c.robot.hip_spacing / 2)
        self._hip_arm = np.hstack([-half, half])  # back hip behind the CoM, front ahead
        self.s_max = tr("torque_scale_limits")
        self.max_angle = col(lambda c: c.speed.max_touchdown_angle)
        self.dt = col(lambda c: c.solver.control_period)
        self._free = col(lambda c: c.robot.spring_free_length)
        mass = col(lambda c: c.robot.body_mass + 2 * c.robot.legs_per_lumped_leg
                   * (c.robot.thigh_mass + c.robot.shank_mass))
        incline = col(lambda c: c.scenario.incline)
        self._slope_force = (col(lambda c: c.tracking.slope_compensation)
                             * mass * GRAVITY * np.sin(incline))
        self.lib_speeds, self.lib_values = gait_library.stack([c.tracking.library
                                                              for c in configs])
        self._init_command(configs)
        self._rootx_dof, self._pitch_dof = layout.rootx_dof, layout.pitch_dof
        self._pitch = layout.pitch
        self.v_f = np.zeros((self.nsim, 1))
        self.v_ff = np.zeros(self.nsim)
        self.deficit = np.zeros((self.nsim, 1))
        self._started = False
        self.thrust = np.ones((self.nsim, 2))  # per-leg knee-torque scale (hop regulation)
        self._rootz_dof = layout.rootz_dof
        self.placed = np.zeros((self.nsim, 2))  # touchdown angles chosen at lift-off
        self._placement_fb = np.zeros((self.nsim, 2))
        self._restarted = None  # rows reset_rows restarted, started afresh at the next call
        self._apply_library(np.full(self.nsim, np.nan))

    def _apply_library(self, v_ff: np.ndarray) -> None:
        """Set the open-loop controller's gait arrays to the library's gait at v_ff."""
        g = (self.lib_values[:, 0] if np.isnan(v_ff).all()
             else gait_library.interpolate(self.lib_speeds, self.lib_values, v_ff))
        self.lib_touchdown_angle = g[:, 0:2]
        self.touchdown_knee = g[:, 2:4]
        self.swing_knee = g[:, 4:6]
        self.lib_hip_torque, self.lib_knee_torque = g[:, 6:8], g[:, 8:10]
        self.window = g[:, 10:11]
        self.touchdown_offset = leg_offset(self.touchdown_knee, self.thigh, self._free)
        self.leg_length = leg_reach(self.touchdown_knee, self.thigh, self._free)

    def reset(self, time: np.ndarray, detector: PhaseDetector) -> ControllerState:
        self._started = False
        self._restarted = None
        self.deficit[:] = 0.0
        self.thrust[:] = 1.0
        return super().reset(time, detector)

    def reset_rows(self, ids, time, qpos, qvel, detector, state) -> None:
        super().reset_rows(ids, time, qpos, qvel, detector, state)
        self.deficit[ids] = 0.0
        self.thrust[ids] = 1.0
        if self._started:  # else the next call starts every row, as after reset
            self._restarted = (ids if self._restarted is None
                               else np.union1d(self._restarted, ids))

    def _update(self, time: np.ndarray, qvel: np.ndarray) -> np.ndarray:
        v = qvel[:, self._rootx_dof][:, None]
        v_d = batch_command(self.command_times, self.command_speeds, time)
        if not self._started:
            self.v_f[:] = v
            # The feedforward starts at the gait that matches the start's own speed.
            self.v_ff[:] = v[:, 0]
            self._started = True
        else:
            self.v_f += (self.dt / self.tau) * (v - self.v_f)
            if self._restarted is not None:  # restarted rows start as at the first call
                rows = self._restarted
                self.v_f[rows] = v[rows]
                self.v_ff[rows] = v[rows, 0]
        step = self.rate * self.dt[:, 0]
        self.v_ff += np.clip(v_d - self.v_ff, -step, step)
        self.deficit += self.dt * (v_d[:, None] - self.v_f)
        np.clip(self.deficit, -self.e_max, self.e_max, out=self.deficit)
        self._apply_library(self.v_ff)
        return v_d[:, None]

    def place_feet(self, time, qpos, qvel, lifted, state) -> None:
        if not lifted.any():
            return
        v_d = self._v_d
        new = (self.lib_touchdown_angle + self.a_v * (self.v_f - v_d)
               - self.a_i * self.deficit)
        np.copyto(self.placed, new, where=lifted)
        self._place(state)

    def _place(self, state: ControllerState) -> None:
        np.clip(self.placed + self._placement_fb, -self.max_angle, self.max_angle,
                out=state.touchdown_angle)

    def __call__(self, time, qpos, qvel, detector, state) -> np.ndarray:
        first, restarted = not self._started, self._restarted
        v_d = self._v_d = self._update(time, qvel)
        if first:  # the first flight aims at the start's library gait
            self.placed[:] = self.lib_touchdown_angle
        elif restarted is not None:
            self.placed[restarted] = self.lib_touchdown_angle[restarted]
            self._restarted = None
        pitch = qpos[:, self._pitch][:, None]
        pitch_rate = qvel[:, self._pitch_dof][:, None]
        # Continuous foot placement on the trunk's attitude: through the swing the
        # touchdown angle follows the pitch and pitch rate, so where the foot lands is
        # a smooth function of the state at touchdown (no event to quantise).
        self._placement_fb = self.td_pitch * pitch + self.td_pitch_rate * pitch_rate
        self._place(state)
        scale = np.clip(1 + self.t_v * (v_d - self.v_f) + self.t_i * self.deficit,
                        1 / self.s_max, self.s_max)
        # Uphill, the weight's component along the ground, M g sin(alpha), must come
        # from the stance hips: a hip torque tau pushes with about tau / l, and the two
        # legs' stances cover about half the time each, so each stance hip adds
        # M g sin(alpha) l (times the compensation share).
        slope = self._slope_force * self.leg_length
        self._hip_stance = -(scale * self.lib_hip_torque + slope)
        # Hop regulation: through each swing the leg's thrust factor follows its hip's
        # velocity normal to the ground, and it is frozen at touchdown: a harder landing
        # than aimed at gets less knee thrust in that stance.
        v_hip = qvel[:, self._rootz_dof][:, None] + self._hip_arm * np.cos(pitch) * pitch_rate
        np.copyto(self.thrust, np.clip(1 + self.thrust_gain * (v_hip + self.landing_speed),
                                       0.25, 2.5), where=state.mode != STANCE)
        self._knee_stance = -scale * self.lib_knee_torque * self.thrust
        ctrl = super().__call__(time, qpos, qvel, detector, state)
        stance = state.mode == STANCE
        # Attitude: a hip torque tau on the leg pushes the trunk with -tau, so positive
        # gains level a nose-up trunk and damp its pitching.
        attitude = self.k_pitch * pitch + self.k_pitch_rate * pitch_rate
        ctrl[:, self._hip_act] += stance * attitude
        return ctrl
