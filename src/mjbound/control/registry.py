"""The registry of controllers: a name, the class that implements it, one line on what
it is.

The config's `scenario.controller` choices, the CLI's `--controller` choices and
`mjbound fields` all come from `NAMES`. A controller is added by one module with a
`Controller` subclass and one line here. Entries name their class by import path, so
that this table (which the config layer reads) loads no controller code.
"""

from __future__ import annotations

import importlib

#: name -> ("module:Class" under mjbound.control, what it is).
CONTROLLERS: dict[str, tuple[str, str]] = {
    "open-loop": ("open_loop:OpenLoopController",
                  "the paper's open loop: constant stance torques, lift-off by angle"),
    "paper-pd": ("paper_pd:PaperPDController",
                 "the paper's eq. 9: touchdown angle from the speed error at each lift-off"),
    "bound": ("bound:BoundController",
              "our stabilising bound, the default of every speed command: one stance-end "
              "rule, switches dated within the tick, latched apex thrust, neutral-point "
              "placement, pitch servo"),
    "tracking": ("tracking:TrackingController",
                 "gait library at the command plus speed, placement and attitude feedback "
                 "(searched on the hard floor: --config docs/analysis/hard_floor.json)"),
    "passive": ("passive:PassiveController", "zero torque on every motor (validation)"),
}

NAMES: tuple[str, ...] = tuple(CONTROLLERS)

_extra: dict[str, type] = {}


def get(name: str) -> type:
    """The controller class registered under name."""
    if name in _extra:
        return _extra[name]
    if name not in CONTROLLERS:
        raise KeyError(f"unknown controller {name!r}: one of {', '.join(names())}")
    module, _, cls = CONTROLLERS[name][0].partition(":")
    return getattr(importlib.import_module(f"{__package__}.{module}"), cls)


def register(cls: type) -> type:
    """Register a controller class under its `name` at run time (research code, tests):
    configs then accept the name as `scenario.controller` in this process, and `Loop`,
    `run` and `run_batch` build it. Handing the class itself as `controller=` registers
    it too. The built-in controllers are the table above."""
    if not getattr(cls, "name", ""):
        raise ValueError(f"{cls.__name__} has no name")
    _extra[cls.name] = cls
    return cls


def names() -> tuple[str, ...]:
    return NAMES + tuple(n for n in _extra if n not in CONTROLLERS)


def describe(name: str) -> str:
    """One line on what the controller named is."""
    if name in CONTROLLERS:
        return CONTROLLERS[name][1]
    return (_extra[name].__doc__ or "").strip().splitlines()[0]
