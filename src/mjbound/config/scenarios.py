"""Scenario presets: the config fields a `--scenario` name sets before the command's
own flags (--incline, --duration, --set) are applied."""

from __future__ import annotations

#: m/s: 2.5 until 6.2 s, then 1.6 (the paper's Fig. 6 schedule).
PAPER_SCHEDULE = "2.5@0,1.6@6.2"

SCENARIOS: dict[str, dict[str, object]] = {
    "open-loop": {"scenario.name": "open-loop", "scenario.controller": "open-loop"},
    "speed-control": {"scenario.name": "speed-control", "scenario.controller": "tracking",
                      "scenario.speed_command": PAPER_SCHEDULE, "scenario.duration": 12.0},
    # the bound controller at 1 m/s, from a crouch (knees near their touchdown flexion)
    # 1 cm up, with no pitch rate
    "bound": {"scenario.name": "bound", "scenario.controller": "bound",
              "scenario.speed_command": "1.0", "scenario.initial_speed": 1.0,
              "scenario.initial_knee": 1.1,
              "scenario.initial_height": 0.01, "scenario.initial_pitch_rate": 0.0,
              "scenario.duration": 20.0},
}
#: The bound with its switching dated within the tick and the thrust latched from the
#: spring's first extension (no chatter of the stance knee), on its own schedule; its
#: speed integral clipped just above the 0.10-0.11 m it settles at on the 1.5 m/s
#: orbit, so that a shove cannot wind it up (scripts/docs/bound_windup.py,
#: docs/bound.md).
SCENARIOS["bound-latched"] = {**SCENARIOS["bound"], "scenario.name": "bound-latched",
                              "bound.switching": "blended", "bound.thrust_onset": "latched",
                              "bound.schedule": "latched", "bound.speed_integral_limit": 0.12}
#: The latched bound at the paper's 200 Hz tick: each joint PD's change between ticks
#: carried by the model's servos (`bound.joint_pds`), stiffened to 40 Hz so that they
#: can carry the stance knee's stiffness, each touchdown dated by the toe's height, on
#: its own schedule searched at this tick; its speed feedback compares the speed with
#: the command ramped at 0.5 m/s^2, so that a step does not saturate its hips
#: (docs/bound.md, "A bound at 200 Hz").
SCENARIOS["bound-200hz"] = {**SCENARIOS["bound-latched"], "scenario.name": "bound-200hz",
                            "bound.control_period": 0.005, "bound.joint_pds": "servos",
                            "gait.servo_frequency": 40.0, "bound.touchdown_dating": "toe",
                            "bound.schedule": "200hz", "bound.speed_reference": "ramped",
                            "bound.command_rate": 0.5}
