"""The paper's speed control (eq. 9): foot placement from the speed error."""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ..config import RunConfig
from ..config.commands import batch_command, batch_integral
from ..robot.model import Layout, leg_reach
from .base import ControllerState, SpeedCommanded, column
from .open_loop import OpenLoopController
from .phase import PhaseDetector


class PaperPDController(SpeedCommanded, OpenLoopController):
    """The paper's speed control: eq. 9 sets each leg's next touchdown angle at lift-off.

    sin(phi_td,n+1) = sin(phi_td,n) - (KP / l) (x_d - x_a) - (KD / l) (xdot_d - xdot_a)

    with x_d the integral of the commanded speed, x_a and xdot_a the trunk's position
    and speed along the ground, and l the leg's hip-to-toe length in the touchdown
    posture. The paper writes the corrections with a plus sign and says that a robot
    slower than desired gets a smaller touchdown angle; our angles are positive ahead
    of the hip (braking), so the signs here do what the paper's words say. The sine is
    clipped to the asin domain and the angle to +-speed.max_touchdown_angle.
    """

    name = "paper-pd"

    def __init__(self, configs: Sequence[RunConfig], layout: Layout, kp: np.ndarray):
        super().__init__(configs, layout, kp)
        col = lambda f: column(configs, f)  # noqa: E731
        self.gain_p, self.gain_d = col(lambda c: c.speed.kp), col(lambda c: c.speed.kd)
        self.max_angle = col(lambda c: c.speed.max_touchdown_angle)
        free = col(lambda c: c.robot.spring_free_length)
        self.leg_length = leg_reach(self.touchdown_knee, self.thigh, free)
        self._init_command(configs)
        self._rootx, self._rootx_dof = layout.rootx, layout.rootx_dof
        self._x0 = None

    def reset(self, time: np.ndarray, detector: PhaseDetector) -> ControllerState:
        self._x0 = None
        return super().reset(time, detector)

    def reset_rows(self, ids, time, qpos, qvel, detector, state) -> None:
        super().reset_rows(ids, time, qpos, qvel, detector, state)
        if self._x0 is not None:  # else the next call takes every start, as after reset
            self._x0[ids] = qpos[ids, self._rootx]

    def place_feet(self, time, qpos, qvel, lifted, state) -> None:
        if self._x0 is None:
            self._x0 = qpos[:, self._rootx].copy()
        if not lifted.any():
            return
        x_err = (self._x0 + batch_integral(self.command_times, self.command_speeds, time)
                 - qpos[:, self._rootx])[:, None]
        v_err = (batch_command(self.command_times, self.command_speeds, time)
                 - qvel[:, self._rootx_dof])[:, None]
        sine = (np.sin(state.touchdown_angle)
                - (self.gain_p * x_err + self.gain_d * v_err) / self.leg_length)
        new = np.clip(np.arcsin(np.clip(sine, -1.0, 1.0)), -self.max_angle, self.max_angle)
        np.copyto(state.touchdown_angle, new, where=lifted)
