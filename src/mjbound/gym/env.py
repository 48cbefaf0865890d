"""`mjbound/Bound-v0`: the bounding robot as one Gymnasium environment (docs/gym.md).

The environment is the core (`core.BoundCore`) with one simulation on one MjData;
`vector.BoundVectorEnv` is the same core over a `mujoco.batch`.
"""

from __future__ import annotations

import time as _time
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces

from ..errors import GLError, ViewerError
from ..viz.viewer import check_platform
from .core import BoundCore
from .spaces import ACTIONS, OBSERVATION_HIGH, OBSERVATION_LOW

#: The registered id.
ENV_ID = "mjbound/Bound-v0"
#: Control ticks per episode before truncation: 10 s at the default 5 ms tick.
MAX_EPISODE_STEPS = 2000


def observation_space() -> spaces.Box:
    return spaces.Box(OBSERVATION_LOW, OBSERVATION_HIGH, dtype=np.float64)


def action_space() -> spaces.Box:
    return spaces.Box(-1.0, 1.0, (len(ACTIONS),), np.float32)


def check_display() -> None:
    """Raise ViewerError (one line: what to do) where mujoco.viewer cannot open."""
    check_platform()


def has_display() -> bool:
    try:
        check_platform()
    except ViewerError:
        return False
    return True


class Frames:
    """rgb_array frames of the live state through the project's renderer
    (`viz.render.Replayer`) and the model's "track" camera."""

    def __init__(self, model, width: int, height: int):
        # the renderer is imported only when frames are asked for (it needs GL)
        from ..viz import gl
        from ..viz.render import Replayer, VideoOptions

        backend = gl.ensure_imported()  # headless where mujoco's default cannot render
        self._qpos = np.zeros((1, model.nq))
        log = {"time": np.zeros(1), "qpos": self._qpos, "com_vel": np.zeros((1, 2))}
        try:
            self._rep = Replayer(model, log, camera="track", options=VideoOptions(
                width=width, height=height, overlay=False, quality="fast"))
        except Exception as exc:  # no GL context: one line on what to set or install
            raise GLError(f"render_mode='rgb_array' cannot render here with {backend} "
                          f"({exc}); set MUJOCO_GL=egl (or osmesa) before mujoco is "
                          "imported, with EGL installed (Debian/Ubuntu: apt-get install "
                          f"{gl.PACKAGES['egl']})") from None

    def frame(self, qpos: np.ndarray) -> np.ndarray:
        self._qpos[0] = qpos
        return self._rep.frame(0.0)

    def close(self) -> None:
        self._rep.close()


class BoundEnv(gymnasium.Env):
    """The sagittal bounding quadruped: speed tracking of a commanded forward speed.

    Keyword arguments (docs/gym.md): action_mode ("torque" or "residual"),
    base_controller, speed_command or speed_range, slope, config, frame_skip,
    reset_noise_scale, tracking_weight, tracking_sigma, ctrl_cost_weight, render_mode,
    width, height.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 200}

    def __init__(self, render_mode: str | None = None, *, width: int = 480,
                 height: int = 360, **kwargs: Any):
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode={render_mode!r} is not one of "
                             f"{self.metadata['render_modes']}")
        if render_mode == "human":
            check_display()  # before anything is built
        self.core = BoundCore(1, **kwargs)
        self.config, self.model = self.core.config, self.core.model
        # "human" is offered where there is a display (env_checker renders every mode)
        modes = self.metadata["render_modes"]
        self.metadata = {**self.metadata, "render_fps": int(round(1 / self.core.dt)),
                         "render_modes": modes if has_display() else ["rgb_array"]}
        self.observation_space = observation_space()
        self.action_space = action_space()
        self.render_mode = render_mode
        self._size = (width, height)
        self._frames: Frames | None = None
        self._viewer = None
        self._wall = 0.0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        core = self.core
        core.restart([0], [self.np_random])
        if self.render_mode == "human":
            self.render()
        return core.obs[0].copy(), {"speed_command": float(core.speed_command[0])}

    def step(self, action):
        core = self.core
        core.step(action)  # (4,) broadcasts over the batch of one
        terminated = bool(core.terminated[0])
        info = {"reward_tracking": float(core.reward_tracking[0]),
                "reward_ctrl": float(core.reward_ctrl[0]),
                "forward_velocity": float(core.forward_velocity[0]),
                "speed_command": float(core.speed_command[0])}
        if self.render_mode == "human":
            self.render()
        return core.obs[0].copy(), float(core.reward[0]), terminated, False, info

    def render(self):
        if self.render_mode == "rgb_array":
            if self._frames is None:
                self._frames = Frames(self.model, *self._size)
            return self._frames.frame(self.core.backend.data.qpos)
        if self.render_mode == "human":
            return self._show()
        return None

    def _show(self) -> None:
        if self._viewer is None:
            # mujoco.viewer needs a display and GLFW: imported only once one was found
            import mujoco
            import mujoco.viewer

            self._viewer = mujoco.viewer.launch_passive(
                self.model, self.core.backend.data, show_left_ui=False, show_right_ui=False)
            self._viewer.cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
            self._viewer.cam.fixedcamid = self.model.camera("track").id
            self._wall = _time.perf_counter()
        self._viewer.sync()
        # at most real time
        self._wall += self.core.dt
        wait = self._wall - _time.perf_counter()
        if wait > 0:
            _time.sleep(wait)
        else:
            self._wall = _time.perf_counter()

    def close(self) -> None:
        if self._frames is not None:
            self._frames.close()
            self._frames = None
        if self._viewer is not None:
            self._viewer.close()
            self._viewer = None
