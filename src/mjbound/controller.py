"""The paper's open-loop bounding controller, as array code over a batch axis.

Per leg (index 0 back, 1 front) the controller is in stance or in flight:

* stance starts when the phase detector reports a touchdown and the leg has swung to
  within `touchdown_window` of its touchdown angle; during stance the hip gets the
  paper's constant torque sweeping the leg back (tau1, tau3) and the knee the paper's
  constant torque extending it (tau2, tau4);
* stance ends when the leg angle passes the paper's lift-off angle behind the hip, or
  when the toe leaves the ground, whichever is first;
* in flight a PD servo brings the hip and knee to the touchdown posture: the leg
  angle `touchdown_angle` ahead of the ground normal, the knee flexed by
  `touchdown_knee`.

Leg angle phi: the angle of the hip-to-toe line from the ground normal, positive with
the toe ahead of the hip, so phi = pitch + hip + gamma(knee, lower-link length).

The controller reads state arrays and returns actuator commands; it never steps the
simulation, so `mujoco.batch` and a single MjData drive it alike.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .config import RunConfig
from .model import Layout
from .phase import PhaseDetector


def leg_offset(knee: np.ndarray, thigh: np.ndarray, lower: np.ndarray) -> np.ndarray:
    """Angle gamma of the hip-to-toe line from the thigh, for a knee flexion (rad)."""
    return np.arctan2(lower * np.sin(knee), thigh + lower * np.cos(knee))


def leg_inertias(robot) -> tuple[float, float]:
    """(about the hip, about the knee) kg m^2 of a straight lumped leg, masses as modelled."""
    n = robot.legs_per_lumped_leg
    l1, l2 = robot.thigh_length, robot.shank_length
    knee = n * (robot.shank_inertia + robot.shank_mass * l2 ** 2)
    hip = n * (robot.thigh_inertia + robot.thigh_mass * (l1 / 2) ** 2
               + robot.shank_inertia + robot.shank_mass * (l1 + l2) ** 2)
    return hip, knee


def _per_leg(configs: Sequence[RunConfig], back: str, front: str) -> np.ndarray:
    return np.array([[getattr(c.gait, back), getattr(c.gait, front)] for c in configs])


@dataclass
class ControllerState:
    """Mutable per-simulation controller state; arrays lead with nsim.

    stance: (nsim, 2) bool, the controller's stance mode per leg.
    t_switch: (nsim, 2) s, when that mode last changed.
    touchdown_angle: (nsim, 2) rad, the touchdown angle the flight servo aims at (a
      speed controller rewrites it each flight).
    """

    stance: np.ndarray
    t_switch: np.ndarray
    touchdown_angle: np.ndarray


class OpenLoopController:
    """Constant stance torques, lift-off by angle, servo to a fixed touchdown posture."""

    def __init__(self, configs: Sequence[RunConfig], layout: Layout):
        self.layout = layout
        self.nsim = len(configs)
        self.hip_torque = _per_leg(configs, "back_hip_torque", "front_hip_torque")
        self.knee_torque = _per_leg(configs, "back_knee_torque", "front_knee_torque")
        self.liftoff_angle = _per_leg(configs, "back_liftoff_angle", "front_liftoff_angle")
        self.touchdown_angle0 = _per_leg(configs, "back_touchdown_angle", "front_touchdown_angle")
        self.touchdown_knee = _per_leg(configs, "back_touchdown_knee", "front_touchdown_knee")
        col = lambda f: np.array([[f(c)] for c in configs], dtype=float)  # noqa: E731
        self.thigh = col(lambda c: c.robot.thigh_length)
        self.lower0 = col(lambda c: c.robot.shank_length)
        self.free_lower = col(lambda c: c.robot.spring_free_length)
        self.window = col(lambda c: c.gait.touchdown_window)
        # PD gains from the servo's natural frequency w and damping ratio z on the
        # leg's own inertia J: kp = J w^2, kd = 2 z J w.
        inertia = np.array([leg_inertias(c.robot) for c in configs])  # (nsim, 2): hip, knee
        w = col(lambda c: 2 * np.pi * c.gait.servo_frequency)
        z = col(lambda c: c.gait.servo_damping_ratio)
        self.kp_hip, self.kd_hip = inertia[:, :1] * w ** 2, 2 * z * inertia[:, :1] * w
        self.kp_knee, self.kd_knee = inertia[:, 1:] * w ** 2, 2 * z * inertia[:, 1:] * w
        lim = layout.ctrl_limit
        self.hip_limit = lim[layout.hip_act]  # (2, 2) lo, hi
        self.knee_limit = lim[layout.knee_act]
        self._ctrl = np.zeros((self.nsim, lim.shape[0]))

    def reset(self, time: np.ndarray, detector: PhaseDetector) -> ControllerState:
        return ControllerState(stance=detector.contact.copy(),
                               t_switch=np.repeat(time[:, None], 2, axis=1),
                               touchdown_angle=self.touchdown_angle0.copy())

    def leg_angle(self, qpos: np.ndarray) -> np.ndarray:
        """(nsim, 2) rad, leg angles phi from (nsim, nq) qpos."""
        ly = self.layout
        lower = self.lower0 + qpos[:, ly.spring]
        return qpos[:, ly.pitch, None] + qpos[:, ly.hip] + leg_offset(qpos[:, ly.knee], self.thigh, lower)

    def __call__(self, time: np.ndarray, qpos: np.ndarray, qvel: np.ndarray,
                 detector: PhaseDetector, state: ControllerState) -> np.ndarray:
        """Actuator commands for one control tick.

        Args:
          time: (nsim,) s.
          qpos: (nsim, nq), qvel: (nsim, nv), the current state.
          detector: the phase detector, already updated for this tick.
          state: the controller state, updated in place.

        Returns:
          (nsim, nu) actuator commands (N m), a buffer reused across calls.
        """
        ly = self.layout
        phi = self.leg_angle(qpos)
        since = time[:, None] - state.t_switch
        contact = detector.contact
        touchdown = (~state.stance & contact & (since >= detector.min_flight)
                     & (phi >= state.touchdown_angle - self.window))
        liftoff = state.stance & (~contact | ((since >= detector.min_stance)
                                              & (phi <= -self.liftoff_angle)))
        switched = touchdown | liftoff
        state.stance ^= switched
        np.copyto(state.t_switch, time[:, None], where=switched)

        hip, knee = qpos[:, ly.hip], qpos[:, ly.knee]
        hip_target = (state.touchdown_angle - qpos[:, ly.pitch, None]
                      - leg_offset(self.touchdown_knee, self.thigh, self.free_lower))
        hip_servo = self.kp_hip * (hip_target - hip) - self.kd_hip * qvel[:, ly.hip_dof]
        knee_servo = self.kp_knee * (self.touchdown_knee - knee) - self.kd_knee * qvel[:, ly.knee_dof]
        # Stance: the hip sweeps the leg back (negative), the knee extends (negative).
        hip_cmd = np.where(state.stance, -self.hip_torque, hip_servo)
        knee_cmd = np.where(state.stance, -self.knee_torque, knee_servo)
        ctrl = self._ctrl
        ctrl[:, ly.hip_act] = np.clip(hip_cmd, self.hip_limit[:, 0], self.hip_limit[:, 1])
        ctrl[:, ly.knee_act] = np.clip(knee_cmd, self.knee_limit[:, 0], self.knee_limit[:, 1])
        return ctrl
