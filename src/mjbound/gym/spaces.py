"""What the environment's actions and observations are, as plain data: the env builds
its spaces from these tables and docs/gym.md's tables are checked against them."""

from __future__ import annotations

import numpy as np

#: Action components, in order: a motor torque per joint, back leg first.
ACTIONS = ("back_hip", "back_knee", "front_hip", "front_knee")

#: N m, the torque an action of +-1 commands, per `ACTIONS` entry: twice the paper's
#: largest stance torque of each joint kind (hips 50, knees 100), the project's
#: actuator limits.
TORQUE_LIMITS = np.array([50.0, 100.0, 50.0, 100.0])

#: Observation components, in order: (name, unit, low, high, what it is). The Box has
#: these bounds and observations are clipped to them: velocities to the fall guard's
#: divergence limit (100, beyond which an episode terminates), angles to +-pi.
PI = float(np.pi)
OBSERVATIONS = (
    ("trunk_height", "m", 0.0, 5.0, "trunk centre above the ground, along its normal"),
    ("pitch", "rad", -PI, PI, "trunk pitch, nose up positive"),
    ("forward_velocity", "m/s", -100.0, 100.0, "trunk velocity along the ground"),
    ("vertical_velocity", "m/s", -100.0, 100.0, "trunk velocity normal to the ground"),
    ("pitch_rate", "rad/s", -100.0, 100.0, "trunk pitch rate, nose up positive"),
    ("back_hip", "rad", -PI, PI, "back hip angle, positive swings the toe forward"),
    ("back_knee", "rad", -PI, PI, "back knee flexion"),
    ("front_hip", "rad", -PI, PI, "front hip angle"),
    ("front_knee", "rad", -PI, PI, "front knee flexion"),
    ("back_lower_link", "m", 0.0, 1.0, "back lower-link (spring) length"),
    ("front_lower_link", "m", 0.0, 1.0, "front lower-link (spring) length"),
    ("back_hip_rate", "rad/s", -100.0, 100.0, "back hip angular velocity"),
    ("back_knee_rate", "rad/s", -100.0, 100.0, "back knee angular velocity"),
    ("front_hip_rate", "rad/s", -100.0, 100.0, "front hip angular velocity"),
    ("front_knee_rate", "rad/s", -100.0, 100.0, "front knee angular velocity"),
    ("back_lower_link_rate", "m/s", -100.0, 100.0, "back lower-link extension rate"),
    ("front_lower_link_rate", "m/s", -100.0, 100.0, "front lower-link extension rate"),
    ("back_touch", "N", 0.0, 1e5, "back toe's touch-sensor force"),
    ("front_touch", "N", 0.0, 1e5, "front toe's touch-sensor force"),
    ("speed_command", "m/s", 0.0, 10.0, "the episode's forward-speed command"),
    ("slope", "rad", -0.4, 0.4, "ground incline, uphill positive (scenario.incline)"),
)

OBSERVATION_NAMES = tuple(row[0] for row in OBSERVATIONS)

#: m/s, the speed commands an environment accepts (its speed_range lies within).
SPEED_LIMITS = (0.0, 10.0)
OBSERVATION_LOW = np.array([r[2] for r in OBSERVATIONS])
OBSERVATION_HIGH = np.array([r[3] for r in OBSERVATIONS])
