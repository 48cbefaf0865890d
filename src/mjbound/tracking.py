"""A speed controller that tracks its command: foot placement and stance effort with
feedforward from the command and feedback on the filtered speed error.

Per simulation, every control tick:

* v_f, the trunk's forward speed along the ground, low-passed with time constant
  `tracking.speed_filter` (the gait's speed swings within a stride);
* e, the accumulated speed deficit, the integral of (v_d - v_f), clipped to
  +-`tracking.integral_limit` (anti-windup);

at each lift-off, the leg's next touchdown angle (Raibert-style placement):

    phi_td = phi_0 + a_ff (v_d - v_0) + a_v (v_f - v_d) - a_i e

and in stance the paper's torques scaled (the stance effort that sets the hop):

    s = 1 + t_ff (v_d - v_0) + t_v (v_d - v_f) + t_i e,   hip: -s tau_hip,
    knee: -(1 + k_ff (v_d - v_0)) tau_knee,

with v_0 = `tracking.nominal_speed`, the open-loop gait's speed, where both reduce
to the open-loop controller. On a slope the stance hips add the torque that carries
the weight's component along the ground, and a pitch-rate term damps the trunk's
pitch through the hips' reaction.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from .config import RunConfig
from .controller import STANCE, ControllerState, OpenLoopController
from .model import Layout
from .phase import PhaseDetector
from .speed import batch_command, parse, stack

GRAVITY = 9.81  # m/s^2


class TrackingController(OpenLoopController):
    """Tracks `scenario.speed_command` (the default speed controller)."""

    def __init__(self, configs: Sequence[RunConfig], layout: Layout, kp: np.ndarray):
        super().__init__(configs, layout, kp)
        col = lambda f: np.array([[f(c)] for c in configs], dtype=float)  # noqa: E731
        tr = lambda name: col(lambda c: getattr(c.tracking, name))  # noqa: E731
        self.v0 = tr("nominal_speed")
        self.tau = tr("speed_filter")
        self.a_ff, self.a_v, self.a_i = tr("angle_per_speed"), tr("angle_kv"), tr("angle_ki")
        self.t_ff, self.t_v, self.t_i = tr("torque_per_speed"), tr("torque_kv"), tr("torque_ki")
        self.k_ff = tr("knee_per_speed")
        self.k_pitch = tr("pitch_rate_gain")
        self.e_max = tr("integral_limit")
        self.s_max = tr("torque_scale_limits")
        self.max_angle = col(lambda c: c.speed.max_touchdown_angle)
        self.dt = col(lambda c: c.solver.control_period)
        free = col(lambda c: c.robot.spring_free_length)
        leg = np.sqrt(self.thigh ** 2 + free ** 2
                      + 2 * self.thigh * free * np.cos(self.touchdown_knee))
        mass = col(lambda c: c.robot.body_mass + 2 * c.robot.legs_per_lumped_leg
                   * (c.robot.thigh_mass + c.robot.shank_mass))
        incline = col(lambda c: c.scenario.incline)
        # Uphill, the weight's component along the ground, M g sin(alpha), has to come
        # from the stance hips: a hip torque tau pushes with about tau / l, and with
        # the two legs' stances covering about half the time each, each stance hip adds
        # M g sin(alpha) l (times the compensation share).
        self.slope_torque = (col(lambda c: c.tracking.slope_compensation)
                             * mass * GRAVITY * np.sin(incline) * leg)
        self.command_times, self.command_speeds = stack(
            [parse(c.scenario.speed_command, name="scenario.speed_command") for c in configs])
        self._paper_hip, self._paper_knee = self.hip_torque.copy(), self.knee_torque.copy()
        self._rootx_dof, self._pitch_dof = layout.rootx_dof, layout.pitch_dof
        self.v_f = np.zeros((self.nsim, 1))
        self.deficit = np.zeros((self.nsim, 1))
        self._started = False

    def reset(self, time: np.ndarray, detector: PhaseDetector) -> ControllerState:
        self._started = False
        self.deficit[:] = 0.0
        return super().reset(time, detector)

    def _update_speed(self, time, qvel) -> np.ndarray:
        v = qvel[:, self._rootx_dof][:, None]
        if not self._started:
            self.v_f[:] = v
            self._started = True
        else:
            self.v_f += (self.dt / self.tau) * (v - self.v_f)
        v_d = batch_command(self.command_times, self.command_speeds, time)[:, None]
        self.deficit += self.dt * (v_d - self.v_f)
        np.clip(self.deficit, -self.e_max, self.e_max, out=self.deficit)
        return v_d

    def place_feet(self, time, qpos, qvel, lifted, state) -> None:
        if not lifted.any():
            return
        v_d = self._v_d
        new = (self.touchdown_angle0 + self.a_ff * (v_d - self.v0)
               + self.a_v * (self.v_f - v_d) - self.a_i * self.deficit)
        np.clip(new, -self.max_angle, self.max_angle, out=new)
        np.copyto(state.touchdown_angle, new, where=lifted)

    def __call__(self, time, qpos, qvel, detector, state) -> np.ndarray:
        v_d = self._v_d = self._update_speed(time, qvel)
        scale = np.clip(1 + self.t_ff * (v_d - self.v0) + self.t_v * (v_d - self.v_f)
                        + self.t_i * self.deficit, 1 / self.s_max, self.s_max)
        knee_scale = np.clip(1 + self.k_ff * (v_d - self.v0), 1 / self.s_max, self.s_max)
        self._hip_stance = -(scale * self._paper_hip + self.slope_torque)
        self._knee_stance = -knee_scale * self._paper_knee
        ctrl = super().__call__(time, qpos, qvel, detector, state)
        stance = state.mode == STANCE
        ctrl[:, self._hip_act] += stance * (self.k_pitch * qvel[:, self._pitch_dof][:, None])
        return ctrl
