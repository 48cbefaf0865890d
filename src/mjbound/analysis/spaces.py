"""The searched fields of the gait searches and their boxes (plain data: the CLI reads
the space names without loading the simulation)."""

#: The searched fields and their boxes (rad, m, Hz, m/s, rad/s).
SPACE = {
    "gait.back_touchdown_angle": (-0.1, 0.35),
    "gait.front_touchdown_angle": (-0.1, 0.35),
    "gait.back_touchdown_knee": (0.0, 1.0),
    "gait.front_touchdown_knee": (0.0, 1.0),
    "gait.back_swing_knee": (0.0, 2.2),
    "gait.front_swing_knee": (0.0, 2.2),
    "gait.touchdown_window": (0.05, 1.0),
    "gait.servo_frequency": (4.0, 40.0),
    "robot.spring_free_length": (0.27, 0.37),
}
#: The smaller space of a gait library entry (control/tracking.py): only the controller's
#: posture moves; the robot (free length) and the servo stay those of the default gait.
LIBRARY_SPACE = {name: SPACE[name] for name in (
    "gait.back_touchdown_angle", "gait.front_touchdown_angle", "gait.back_touchdown_knee",
    "gait.front_touchdown_knee", "gait.back_swing_knee", "gait.front_swing_knee",
    "gait.touchdown_window")}
#: The library space plus the stance torques (which the tracking controller scales).
EFFORT_SPACE = {**LIBRARY_SPACE, "gait.back_hip_torque": (5.0, 60.0),
                "gait.back_knee_torque": (10.0, 120.0), "gait.front_hip_torque": (5.0, 75.0),
                "gait.front_knee_torque": (15.0, 140.0)}
#: The effort space with room for a fast gait's touchdown posture: at 2.5 m/s a
#: 0.19 s stance covers 0.48 m, a leg sweep from about +0.45 rad to the lift-off angle.
WIDE_EFFORT_SPACE = {**EFFORT_SPACE, "gait.back_touchdown_angle": (-0.1, 0.6),
                     "gait.front_touchdown_angle": (-0.1, 0.6),
                     "gait.back_touchdown_knee": (0.0, 1.4),
                     "gait.front_touchdown_knee": (0.0, 1.4)}
SPACES = {"full": SPACE, "library": LIBRARY_SPACE, "effort": EFFORT_SPACE,
          "effort-wide": WIDE_EFFORT_SPACE}
