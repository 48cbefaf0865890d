"""Scenario presets: the config fields a `--scenario` name sets before the command's
own flags (--incline, --duration, --set) are applied."""

from __future__ import annotations

#: m/s: 2.5 until 6.2 s, then 1.6 (the paper's Fig. 6 schedule).
PAPER_SCHEDULE = "2.5@0,1.6@6.2"

#: The bound controller's start: a crouch (knees near their touchdown flexion), legs
#: vertical, springs free, toes 1 cm up, with no pitch rate, at the command's first
#: speed (`START_AT_COMMAND`). The controller ramps its command from the speed it
#: finds, so it starts from other speeds too, a standstill among them.
BOUND_START: dict[str, object] = {"scenario.initial_speed": 1.0, "scenario.initial_knee": 1.1,
                                  "scenario.initial_height": 0.01,
                                  "scenario.initial_pitch_rate": 0.0}

#: The scenario of a speed command given with no scenario or controller (`--speed V`).
SPEED_SCENARIO = "bound"

SCENARIOS: dict[str, dict[str, object]] = {
    "open-loop": {"scenario.name": "open-loop", "scenario.controller": "open-loop"},
    # the paper's Fig. 6 schedule, run by the bound controller from its start
    "speed-control": {"scenario.name": "speed-control", "scenario.controller": "bound",
                      "scenario.speed_command": PAPER_SCHEDULE, "scenario.duration": 12.0,
                      **BOUND_START, "scenario.initial_speed": 2.5},
    # the bound controller at 1 m/s
    "bound": {"scenario.name": "bound", "scenario.controller": "bound",
              "scenario.speed_command": "1.0", **BOUND_START, "scenario.duration": 20.0},
}
#: The scenarios whose start runs at the first speed of the command a run is given
#: (`--speed`), unless the run sets scenario.initial_speed itself.
START_AT_COMMAND = ("bound", "speed-control")
