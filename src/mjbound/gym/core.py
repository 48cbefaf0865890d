"""The one core under both Gymnasium environments: N bounding robots on one backend,
stepped by one `Loop` tick with one batched controller call.

The single environment is this core with N = 1 on one MjData (`SingleBackend`), the
vector environment the same core with N simulations on a `mujoco.batch.Batch`
(`BatchBackend`): every observation, reward and flag is the same array code over the
batch axis, and MuJoCo's batch is bit-identical to one MjData per simulation, so N
vector members equal N single environments bit for bit.

Per control tick the action (N, 4) in [-1, 1] becomes motor torques (`TORQUE_LIMITS`)
added to a controller's commands: with `action_mode="torque"` the passive controller
(zero torque, servos off), so the action is the motor torque; with `"residual"` a
registered controller (`base_controller`), so zero actions run that controller's gait.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from ..config import ConfigError, RunConfig, apply_overrides, replace
from ..config.scenarios import BOUND_START, SPEED_SCENARIO
from ..control import registry
from ..control.base import Controller
from ..robot.model import initial_state
from ..sim.batch import BatchBackend
from ..sim.loop import Loop, SingleBackend
from ..sim.setup import make_controller, prepare
from .spaces import (
    ACTIONS,
    OBSERVATION_HIGH,
    OBSERVATION_LOW,
    OBSERVATIONS,
    SPEED_LIMITS,
    TORQUE_LIMITS,
)

ACTION_MODES = ("torque", "residual")
#: The controller under `action_mode="residual"` unless `base_controller` names another:
#: the speed commands' controller.
DEFAULT_BASE_CONTROLLER = SPEED_SCENARIO
#: m/s, the range each episode's speed command is drawn from (uniformly).
DEFAULT_SPEED_RANGE = (0.5, 2.5)


def make_config(config: RunConfig | Mapping[str, Any] | None = None, *,
                slope: float | None = None, frame_skip: int | None = None,
                start: Mapping[str, Any] | None = None) -> RunConfig:
    """The run configuration of an environment: a RunConfig, or {dotted field: value}
    applied to the defaults (with `start`, a start's fields, applied first) exactly as
    the command line's ``--set FIELD=VALUE`` (each value written as text, parsed and
    range-checked: a bad one raises ConfigError naming the field); `slope` sets
    scenario.incline, `frame_skip` the control period in physics steps."""
    defaults = replace(RunConfig(), dict(start)) if start else RunConfig()
    if isinstance(config, RunConfig):
        base, items = config, {}
    elif config is None:
        base, items = defaults, {}
    elif isinstance(config, Mapping):
        base, items = defaults, dict(config)
    else:
        raise ConfigError(f"config={config!r} must be a RunConfig or a dict of "
                          "{'section.field': value}")
    if slope is not None:
        items["scenario.incline"] = slope
    out = apply_overrides(base, [f"{k}={v}" for k, v in items.items()])
    if frame_skip is not None and frame_skip != out.substeps:
        if isinstance(frame_skip, bool) or not isinstance(frame_skip, (int, np.integer)) \
                or not 1 <= frame_skip <= 1000:
            raise ConfigError(f"frame_skip = {frame_skip!r} must be a whole number of "
                              "physics steps in [1, 1000]")
        out = replace(out, {"solver.control_period": int(frame_skip) * out.solver.timestep})
    return out


class Actuated(Controller):
    """A base controller's commands plus a torque on each motor (`torque`, (nsim, 4) N m,
    in `ACTIONS` order), which the environment writes before each tick."""

    def __init__(self, base: Controller, layout):
        self.base, self.layout, self.nsim = base, layout, base.nsim
        self.name = base.name
        self.uses_speed_command = base.uses_speed_command
        self.uses_contact = base.uses_contact
        # the passive controller commands zero on every actuator, whatever the state
        self._passive = type(base) is registry.get("passive")
        self.torque = np.zeros((self.nsim, len(ACTIONS)))
        self._ctrl = np.zeros((self.nsim, layout.nu))
        motors = np.array([layout.hip_act[0], layout.knee_act[0], layout.hip_act[1],
                           layout.knee_act[1]])
        contiguous = np.array_equal(motors, np.arange(motors[0], motors[0] + 4))
        self._motors = slice(motors[0], motors[0] + 4) if contiguous else motors

    def reset(self, time, detector):
        return self.base.reset(time, detector)

    def reset_rows(self, ids, time, qpos, qvel, detector, state) -> None:
        self.base.reset_rows(ids, time, qpos, qvel, detector, state)

    def __call__(self, time, qpos, qvel, detector, state) -> np.ndarray:
        ctrl = self._ctrl
        if self._passive:  # zero commands, servos off: the torques are the commands
            ctrl[:, self._motors] = self.torque
            return ctrl
        np.copyto(ctrl, self.base(time, qpos, qvel, detector, state))
        ctrl[:, self._motors] += self.torque
        return ctrl

    def speed_command(self, time):
        return self.base.speed_command(time)

    def set_speed_command(self, speeds) -> None:
        self.base.set_speed_command(speeds)


def _positive(name: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not np.isfinite(value) or value < 0:
        raise ConfigError(f"{name} = {value!r} must be a finite number >= 0")
    return float(value)


class BoundCore:
    """N environments' simulations, observations, rewards and fall flags.

    After `step(actions)` (or `restart(ids, rngs)`) the arrays `obs` (N, 21), `reward`,
    `reward_tracking`, `reward_ctrl`, `forward_velocity`, `speed_command` (N,) and
    `terminated` (N,) bool describe every simulation; they are reused buffers.
    """

    def __init__(self, num: int, *, config: RunConfig | Mapping[str, Any] | None = None,
                 action_mode: str = "torque", base_controller: str = DEFAULT_BASE_CONTROLLER,
                 speed_command: float | None = None,
                 speed_range: Sequence[float] = DEFAULT_SPEED_RANGE,
                 slope: float | None = None, frame_skip: int | None = None,
                 reset_noise_scale: float = 0.05, tracking_weight: float = 1.0,
                 tracking_sigma: float = 0.5, ctrl_cost_weight: float = 0.1,
                 batch: bool = False, nthread: int = 0):
        # Every argument is checked before anything is built.
        if action_mode not in ACTION_MODES:
            raise ConfigError(f"action_mode = {action_mode!r} is not valid: choose one of "
                              f"{', '.join(ACTION_MODES)}")
        if base_controller not in registry.names():
            raise ConfigError(f"base_controller = {base_controller!r} is not valid: choose "
                              f"one of {', '.join(registry.names())}")
        # the bound starts from its own crouch unless the config says otherwise
        start = BOUND_START if action_mode == "residual" and base_controller == "bound" else None
        config = make_config(config, slope=slope, frame_skip=frame_skip, start=start)
        if speed_command is not None:
            speed_command = _positive("speed_command", speed_command)
            speed_range = (speed_command, speed_command)
        try:
            lo, hi = (float(x) for x in speed_range)
        except (TypeError, ValueError):
            raise ConfigError(f"speed_range = {speed_range!r} must be (low, high) m/s") from None
        if not SPEED_LIMITS[0] <= lo <= hi <= SPEED_LIMITS[1]:
            what = ("speed_command" if speed_command is not None else "speed_range")
            raise ConfigError(f"{what} = {speed_command if speed_command is not None else speed_range!r} "
                              f"is out of range: commands lie in [{SPEED_LIMITS[0]:g}, "
                              f"{SPEED_LIMITS[1]:g}] m/s, low <= high")
        self.speed_range = (lo, hi)
        self.fixed_command = speed_command
        self.noise = _positive("reset_noise_scale", reset_noise_scale)
        self.w_track = _positive("tracking_weight", tracking_weight)
        self.sigma = _positive("tracking_sigma", tracking_sigma)
        if self.sigma == 0:
            raise ConfigError("tracking_sigma = 0 must be > 0 m/s")
        self.w_ctrl = _positive("ctrl_cost_weight", ctrl_cost_weight)
        if not batch and num != 1:
            raise ValueError("a core on one MjData runs one simulation")
        self.action_mode = action_mode
        spec = base_controller if action_mode == "residual" else "passive"
        if registry.get(spec).uses_speed_command:
            # each episode sets its own command (set_speed_command); the config's is the
            # range's low end, so that a run of this config follows a command too
            config = replace(config, {"scenario.speed_command": repr(lo)})
        self.config, self.model = config, model = prepare(config, spec)
        self.num = num
        self.backend = (BatchBackend([model] * num, nthread) if batch
                        else SingleBackend(model))
        configs = [self.config] * num

        def factory(cfgs, layout, kp):
            return Actuated(make_controller(cfgs, layout, kp, spec), layout)

        self.loop = Loop(configs, self.backend, model, record=False, controller=factory)
        self.controller: Actuated = self.loop.controller
        if batch and num > 1 and type(self.controller.base).reset_rows is Controller.reset_rows:
            raise ConfigError(f"base_controller = {base_controller!r} cannot restart one "
                              "environment of a batch (its controller has no reset_rows): "
                              "use the single environment")
        self.dt = config.solver.control_period
        ly = self.layout = self.loop.layout
        self.qpos0, self.qvel0 = initial_state(model, self.config)
        self.slope = config.scenario.incline
        self._rootx, self._rootz, self._pitch = ly.rootx, ly.rootz, ly.pitch
        self._noise_q = np.array([ly.pitch])
        self._noise_v = np.array([ly.rootx_dof, ly.rootz_dof, ly.pitch_dof])
        # observation columns (spaces.OBSERVATIONS) from qpos and from qvel
        self._iq = np.array([ly.rootz, ly.pitch, ly.hip[0], ly.knee[0], ly.hip[1], ly.knee[1],
                             ly.spring[0], ly.spring[1]])
        self._cols_q = np.array([0, 1, 5, 6, 7, 8, 9, 10])
        self._iv = np.array([ly.rootx_dof, ly.rootz_dof, ly.pitch_dof, ly.hip_dof[0],
                             ly.knee_dof[0], ly.hip_dof[1], ly.knee_dof[1], ly.spring_dof[0],
                             ly.spring_dof[1]])
        self._cols_v = np.array([2, 3, 4, 11, 12, 13, 14, 15, 16])
        self._offset = np.zeros(len(OBSERVATIONS))
        self._offset[0] = ly.trunk_height0
        self._offset[9:11] = config.robot.shank_length
        self._touch = ly.touch
        self._limits = TORQUE_LIMITS
        n = num
        self.obs = np.zeros((n, len(OBSERVATIONS)))
        self._low, self._high = OBSERVATION_LOW, OBSERVATION_HIGH
        self.obs[:, 20] = self.slope
        self.action = np.zeros((n, len(ACTIONS)))
        self.reward = np.zeros(n)
        self.reward_tracking = np.zeros(n)
        self.reward_ctrl = np.zeros(n)
        self.forward_velocity = np.zeros(n)
        self.speed_command = np.zeros(n)
        self.terminated = np.zeros(n, bool)
        self._x = np.zeros(n)
        self._e, self._a2 = np.zeros(n), np.zeros((n, len(ACTIONS)))

    # -- episodes ---------------------------------------------------------------------

    def restart(self, ids, rngs: Sequence[np.random.Generator]) -> None:
        """Start a new episode in simulations ids, drawing each one's speed command and
        start noise from its own generator rngs[k] (k-th of ids); the others carry on."""
        ids = np.asarray(ids, dtype=np.int64)
        k = len(ids)
        qpos = np.repeat(self.qpos0[None], k, axis=0)
        qvel = np.repeat(self.qvel0[None], k, axis=0)
        lo, hi = self.speed_range
        for j, (i, rng) in enumerate(zip(ids, rngs)):
            self.speed_command[i] = (self.fixed_command if self.fixed_command is not None
                                     else rng.uniform(lo, hi))
            draw = rng.uniform(-self.noise, self.noise, 4)
            qpos[j, self._noise_q] += draw[:1]
            qvel[j, self._noise_v] += draw[1:]
        self.loop.reset_some(ids, qpos, qvel)
        if self.controller.uses_speed_command:
            self.controller.set_speed_command(self.speed_command)
        self._x[ids] = self.backend.qpos[ids, self._rootx]
        self.terminated[ids] = False
        self.reward[ids] = self.reward_tracking[ids] = self.reward_ctrl[ids] = 0.0
        self.forward_velocity[ids] = self.backend.qvel[ids, self._iv[0]]
        self._observe()

    # -- one control tick -------------------------------------------------------------

    def step(self, actions: np.ndarray) -> None:
        """Hold actions (N, 4) in [-1, 1] (clipped) for one control tick."""
        action = self.action
        np.clip(actions, -1.0, 1.0, out=action)
        np.multiply(action, self._limits, out=self.controller.torque)
        # the guard runs once, after the step (below), not again at the next tick
        self.loop.tick(guard=False)
        backend = self.backend
        qpos, qvel = backend.qpos, backend.qvel
        # Speed: the trunk's displacement along the ground over the tick.
        x = qpos[:, self._rootx]
        v = self.forward_velocity
        np.subtract(x, self._x, out=v)
        v /= self.dt
        self._x[:] = x
        e = self._e
        np.subtract(v, self.speed_command, out=e)
        e /= self.sigma
        # a Cauchy kernel, w / (1 + e^2): 1 at the command, half at one sigma off
        np.multiply(e, e, out=e)
        e += 1.0
        np.divide(self.w_track, e, out=self.reward_tracking)
        np.multiply(action, action, out=self._a2)
        self._a2.sum(axis=1, out=self.reward_ctrl)
        self.reward_ctrl *= -self.w_ctrl
        np.add(self.reward_tracking, self.reward_ctrl, out=self.reward)
        codes = self.loop.guard.codes(qpos, qvel, backend.diverged_by_warning())
        np.not_equal(codes, 0, out=self.terminated)
        # an ended episode is stepped no more until it restarts (Loop.reset_some)
        np.logical_and(self.loop.active, ~self.terminated, out=self.loop.active)
        if (codes == 2).any():  # a diverged state: keep the observation finite
            self._observe(finite=True)
        else:
            self._observe()

    def _observe(self, finite: bool = False) -> None:
        backend, obs = self.backend, self.obs
        obs[:, self._cols_q] = backend.qpos[:, self._iq]
        obs[:, self._cols_v] = backend.qvel[:, self._iv]
        obs[:, 17:19] = backend.sensordata[:, self._touch]
        obs[:, 19] = self.speed_command
        obs += self._offset  # trunk height above the ground, lower-link lengths
        if finite:
            np.nan_to_num(obs, copy=False)
        np.clip(obs, self._low, self._high, out=obs)

    def fall_reason(self, i: int) -> str:
        """Why simulation i's episode terminated, in words (the loop's guard)."""
        b = self.backend
        return self.loop.guard.reason(i, b.qpos, b.qvel, b.diverged_by_warning())
