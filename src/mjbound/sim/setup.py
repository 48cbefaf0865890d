"""The one place a config becomes a model: the controller's own set-up applied
(`Controller.configure`), then the MJCF compiled with the config's parameters."""

from __future__ import annotations

from typing import Callable, Sequence, Union

import mujoco

from .. import config as cfg
from ..config import RunConfig
from ..control import registry
from ..control.base import Controller
from ..errors import ConfigError
from ..robot.model import build_model

#: What `Loop`, `run` and `run_batch` accept as `controller=`: None (the controller the
#: config names), a registered name, a `Controller` subclass, or a factory
#: (configs, layout, kp) -> Controller.
ControllerSpec = Union[None, str, type, Callable[..., Controller]]


def controller_class(configs: Sequence[RunConfig], spec: ControllerSpec = None):
    """The class (or factory) that builds the controller of these configs."""
    if spec is None:
        kinds = {c.scenario.controller for c in configs}
        if len(kinds) != 1:
            raise ValueError(f"one batch runs one controller kind, got {sorted(kinds)}")
        return registry.get(kinds.pop())
    if isinstance(spec, str):
        return registry.get(spec)
    if callable(spec):
        return spec
    raise TypeError(f"controller={spec!r} is not a name, a Controller class or a factory")


def configure(config: RunConfig, spec: ControllerSpec = None) -> RunConfig:
    """The config a run simulates: named for the controller it runs (a registered class
    handed in by `spec`), with that controller's own set-up applied."""
    if isinstance(spec, type) and issubclass(spec, Controller):
        registry.register(spec)
    name = spec if isinstance(spec, str) else getattr(spec, "name", "")
    if name and name != config.scenario.controller:
        config = cfg.replace(config, {"scenario.controller": name})
    cls = controller_class([config], spec)
    check_command(config, cls)
    return cls.configure(config) if hasattr(cls, "configure") else config


def check_command(config: RunConfig, cls) -> None:
    """Refuse a speed controller without a speed command, and a command given to a
    controller that follows none (it would be ignored without a word): ConfigError.
    A factory that does not say (`uses_speed_command`) is not checked."""
    follows = getattr(cls, "uses_speed_command", None)
    if follows is None:
        return
    name, command = config.scenario.controller, config.scenario.speed_command.strip()
    if follows and not command:
        raise ConfigError(f"scenario.controller = {name!r} follows a speed command, but "
                          "scenario.speed_command is empty: give one (--speed 1.6, or a "
                          "schedule such as 2.5@0,1.6@6.2)")
    if not follows and command:
        speed = [n for n in registry.NAMES
                 if getattr(registry.get(n), "uses_speed_command", False)]
        raise ConfigError(f"scenario.speed_command = {command!r} would be ignored: "
                          f"scenario.controller = {name!r} follows no speed command; drop the "
                          f"command (--speed '') or choose a speed controller "
                          f"({', '.join(speed)})")


def prepare(config: RunConfig, spec: ControllerSpec = None) -> tuple[RunConfig, mujoco.MjModel]:
    """(the config as run, its compiled model)."""
    config = configure(config, spec)
    try:
        return config, build_model(config)
    except ConfigError:
        raise
    except ValueError as exc:  # MuJoCo's compiler: a combination the ranges let through
        raise ConfigError("MuJoCo cannot compile the model of this config: "
                          + " ".join(str(exc).split())) from None


def make_controller(configs: Sequence[RunConfig], layout, kp, spec: ControllerSpec = None
                    ) -> Controller:
    """The controller of these configs (or `spec`), built on a model's layout and servo
    gains kp (nsim, 2, 2)."""
    return controller_class(configs, spec)(configs, layout, kp)
