"""Scenario presets: the config fields a `--scenario` name sets before the command's
own flags (--incline, --duration, --set) are applied."""

from __future__ import annotations

#: m/s: 2.5 until 6.2 s, then 1.6 (the paper's Fig. 6 schedule).
PAPER_SCHEDULE = "2.5@0,1.6@6.2"

SCENARIOS: dict[str, dict[str, object]] = {
    "open-loop": {"scenario.name": "open-loop", "scenario.controller": "open-loop"},
    "speed-control": {"scenario.name": "speed-control", "scenario.controller": "tracking",
                      "scenario.speed_command": PAPER_SCHEDULE, "scenario.duration": 12.0},
}
