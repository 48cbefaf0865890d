"""The controller interface: what the loop, the recorder, the viewer and the Gym
environment may rely on, over a batch axis of nsim simulations.

Shapes: nsim simulations, nq/nv/nu the model's sizes, legs indexed 0 back, 1 front.

* ``Controller(configs, layout, kp)``: `configs` one RunConfig per simulation,
  `layout` the model's named addresses (`robot.Layout`), `kp` (nsim, 2, 2) N m/rad the
  servo stiffness [leg, (hip, knee)] each simulation's model holds
  (`robot.servo_gains`).
* ``configure(config) -> config`` (class method): set-up a controller needs applied to
  a config before its model is built (identity unless overridden). The one place that
  turns a config into a model (`sim.setup.prepare`) applies it.
* ``reset(time (nsim,), detector) -> ControllerState``: fresh state at a start.
* ``__call__(time, qpos (nsim, nq), qvel (nsim, nv), detector, state) -> (nsim, nu)``:
  actuator commands for one control tick; `state` is updated in place. A controller
  reads state arrays and returns commands; it never steps the simulation, so
  `mujoco.batch` and one MjData drive it alike.
* speed command: ``uses_speed_command`` says whether the controller follows
  `scenario.speed_command`; ``speed_command(time) -> (nsim,)`` m/s (NaN without one);
  ``set_speed_command(speeds (nsim,))`` holds a constant command from now on (the
  viewer's +/- keys, an RL environment).
* ``reset_rows(ids, time, qpos, qvel, detector, state)``: restart the simulations ids
  as `reset` starts them, the others untouched (an RL environment's episodes end at
  different ticks); optional: a controller without it runs only whole batches.

* memory (optional): ``memory_names`` (and ``memory_scales``, their typical sizes)
  name what the controller carries from tick to tick beyond `ControllerState` (filters,
  integrals, estimates); ``memory() -> (nsim, k)`` reads it and
  ``set_memory(ids, values (len(ids), k))`` restores it, so that a run can continue
  from a recorded state (the return map's section) with the memory it had there. The
  recorder logs it (log key `controller_memory`).

What a controller reports per tick, in its `ControllerState` (the recorder logs it):
each leg's mode, the touchdown angle it aims at, and `push_end`, the rules that ended
a push at this tick (bits of `PUSH_ENDS`). The controller records its own events:
nothing re-derives them from the log.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import ClassVar, Sequence

import numpy as np

from ..config import RunConfig
from ..config.commands import batch_command, parse, stack
from ..robot.model import Layout

#: Leg modes: swinging (flight), pushing (stance), and unloading after the push until
#: the toe leaves the ground.
SWING, STANCE, UNLOAD = 0, 1, 2

#: Why a leg's push ended, in the order of the open-loop rules; bit k of a
#: `ControllerState.push_end` entry (log key `push_end`, strides.csv `*_push_end`) is
#: set when rule k ended that stance at that tick.
PUSH_ENDS = ("liftoff_angle", "spring_extended", "other_leg_touchdown", "left_ground",
             "scuff", "overdue")
PUSH_END_BIT = {name: 1 << k for k, name in enumerate(PUSH_ENDS)}


@dataclass
class ControllerState:
    """Mutable per-simulation controller state; arrays lead with nsim.

    mode: (nsim, 2) int8, per leg SWING (0), STANCE (1) or UNLOAD (2).
    t_switch: (nsim, 2) s, when that mode last changed.
    touchdown_angle: (nsim, 2) rad, the touchdown angle the swing servo aims at.
    push_end: (nsim, 2) int64, bit mask of `PUSH_ENDS` rules that ended a push at
      this tick (0: no push ended).
    """

    mode: np.ndarray
    t_switch: np.ndarray
    touchdown_angle: np.ndarray
    push_end: np.ndarray

    @classmethod
    def initial(cls, time: np.ndarray, contact: np.ndarray,
                touchdown_angle: np.ndarray) -> "ControllerState":
        """Legs whose toe touches the ground start in stance, the others in swing."""
        nsim = len(time)
        return cls(mode=np.where(contact, STANCE, SWING).astype(np.int8),
                   t_switch=np.repeat(time[:, None], 2, axis=1),
                   touchdown_angle=np.array(touchdown_angle, dtype=float).reshape(nsim, 2),
                   push_end=np.zeros((nsim, 2), dtype=np.int64))

    def restart_rows(self, ids: np.ndarray, time: np.ndarray, contact: np.ndarray,
                     touchdown_angle: np.ndarray) -> None:
        """Rows ids back to `initial` (time, contact, touchdown_angle: full (nsim, ...)
        arrays, of which rows ids are read); the other rows untouched."""
        fresh = ControllerState.initial(time[ids], contact[ids], touchdown_angle[ids])
        self.mode[ids], self.t_switch[ids] = fresh.mode, fresh.t_switch
        self.touchdown_angle[ids], self.push_end[ids] = fresh.touchdown_angle, fresh.push_end


def per_leg(configs: Sequence[RunConfig], back: str, front: str,
            section: str = "gait") -> np.ndarray:
    """(nsim, 2) [back, front] values of a pair of per-leg fields of one config section."""
    return np.array([[getattr(getattr(c, section), back), getattr(getattr(c, section), front)]
                     for c in configs])


def column(configs: Sequence[RunConfig], f) -> np.ndarray:
    """(nsim, 1) float values f(config), one per simulation."""
    return np.array([[f(c)] for c in configs], dtype=float)


class Controller(abc.ABC):
    """Base of every controller; see the module docstring for the contract."""

    #: The registered name (`control.registry`).
    name: ClassVar[str] = ""
    #: Whether the controller follows `scenario.speed_command`.
    uses_speed_command: ClassVar[bool] = False
    #: Whether the controller reads the phase detector's contact (else an unrecorded
    #: loop need not run the filter).
    uses_contact: ClassVar[bool] = True

    #: What the controller carries across ticks beyond ControllerState, by name, and
    #: each entry's typical size (the return map's scale); empty: nothing.
    memory_names: ClassVar[tuple[str, ...]] = ()
    memory_scales: ClassVar[tuple[float, ...]] = ()

    def __init__(self, configs: Sequence[RunConfig], layout: Layout, kp: np.ndarray):
        self.layout = layout
        self.nsim = len(configs)

    @classmethod
    def configure(cls, config: RunConfig) -> RunConfig:
        """The config a run of this controller simulates (default: config itself)."""
        return config

    @abc.abstractmethod
    def reset(self, time: np.ndarray, detector) -> ControllerState:
        """Fresh controller state at a start."""

    def reset_rows(self, ids: np.ndarray, time: np.ndarray, qpos: np.ndarray,
                   qvel: np.ndarray, detector, state: ControllerState) -> None:
        """Restart simulations ids ((k,) int) as `reset` starts them, writing their rows
        of state and of the controller's own arrays; the other simulations carry on.
        time, qpos, qvel and detector are the whole batch's, already at the restart for
        rows ids (the state the next call starts from)."""
        raise TypeError(f"the {self.name or type(self).__name__} controller cannot restart "
                        "part of a batch (it has no reset_rows)")

    @abc.abstractmethod
    def __call__(self, time: np.ndarray, qpos: np.ndarray, qvel: np.ndarray, detector,
                 state: ControllerState) -> np.ndarray:
        """(nsim, nu) actuator commands for one control tick; state updated in place."""

    def memory(self) -> np.ndarray:
        """(nsim, len(memory_names)) what the controller carries across ticks."""
        return np.zeros((self.nsim, 0))

    def set_memory(self, ids: np.ndarray, values: np.ndarray) -> None:
        """Restore rows ids of `memory` (after a reset, before the next tick)."""
        if np.size(values):
            raise TypeError(f"the {self.name} controller has no memory to set")

    def speed_command(self, time: np.ndarray) -> np.ndarray:
        """(nsim,) m/s commanded forward speed at time (NaN: no command)."""
        return np.full(len(time), np.nan)

    def set_speed_command(self, speeds) -> None:
        """Hold a constant forward-speed command (m/s, scalar or (nsim,)) from now on."""
        raise TypeError(f"the {self.name} controller follows no speed command")


class SpeedCommanded:
    """Mixin: a controller that follows each config's `scenario.speed_command`."""

    uses_speed_command: ClassVar[bool] = True

    def _init_command(self, configs: Sequence[RunConfig]) -> None:
        self.command_times, self.command_speeds = stack(
            [parse(c.scenario.speed_command, name="scenario.speed_command") for c in configs])

    def speed_command(self, time: np.ndarray) -> np.ndarray:
        return batch_command(self.command_times, self.command_speeds, time)

    def set_speed_command(self, speeds) -> None:
        # a schedule of one breakpoint at t = 0: the command is `speeds` at every time
        self.command_times[:, 0] = 0.0
        self.command_times[:, 1:] = np.inf
        self.command_speeds[:] = np.broadcast_to(np.asarray(speeds, dtype=float),
                                                 (self.command_speeds.shape[0],))[:, None]
