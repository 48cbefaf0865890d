"""Zero torque on every motor: the robot as a passive mechanism, for validation."""

from __future__ import annotations

import numpy as np

from .open_loop import OpenLoopController


class PassiveController(OpenLoopController):
    """Zero torque on every motor: for validation (energy, drops), not a gait."""

    name = "passive"
    uses_contact = False  # its modes stay as they start: nothing reads the filter

    def __call__(self, time, qpos, qvel, detector, state) -> np.ndarray:
        return np.zeros_like(self._ctrl)
