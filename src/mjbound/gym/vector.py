"""`gymnasium.make_vec("mjbound/Bound-v0", num_envs=N,
vectorization_mode="vector_entry_point")`: N environments on one `mujoco.batch`,
stepped in MuJoCo's native threads with one batched controller call.

Gymnasium 1.x semantics (`AutoresetMode.NEXT_STEP`, as `SyncVectorEnv`): the step after
an environment terminated or truncated resets it (its action is ignored; reward 0,
flags False) while the others step. Each environment draws from its own generator
(`reset(seed=s)` seeds environment i with s + i), so environment i equals a single
`mjbound/Bound-v0` seeded and driven the same way, bit for bit.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .core import BoundCore
from .env import Frames, action_space, observation_space

INFO_KEYS = ("reward_tracking", "reward_ctrl", "forward_velocity", "speed_command")


class BoundVectorEnv(VectorEnv):
    """num_envs bounding robots on one `mujoco.batch.Batch`; the keyword arguments of
    `BoundEnv`, plus max_episode_steps (truncation; `make_vec` passes the registered
    one) and nthread (the batch's threads; 0: every CPU)."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": ["rgb_array"],
                "render_fps": 200}

    def __init__(self, num_envs: int = 1, *, max_episode_steps: int | None = None,
                 autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
                 render_mode: str | None = None, nthread: int = 0, width: int = 480,
                 height: int = 360, **kwargs: Any):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r}: the vector environment renders "
                             "rgb_array frames only")
        autoreset_mode = AutoresetMode(autoreset_mode)
        if autoreset_mode not in (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP):
            raise ValueError(f"autoreset_mode={autoreset_mode!r}: NEXT_STEP or SAME_STEP")
        if max_episode_steps is not None and max_episode_steps < 1:
            raise ValueError(f"max_episode_steps={max_episode_steps!r} must be >= 1")
        self.core = core = BoundCore(num_envs, batch=True, nthread=nthread, **kwargs)
        self.config, self.model = core.config, core.model
        self.num_envs = num_envs
        self.max_episode_steps = max_episode_steps
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": int(round(1 / core.dt)),
                         "autoreset_mode": autoreset_mode}
        self._same_step = autoreset_mode == AutoresetMode.SAME_STEP
        self.single_observation_space = observation_space()
        self.single_action_space = action_space()
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._rngs: list[np.random.Generator] | None = None
        self._autoreset = np.zeros(num_envs, bool)
        self._elapsed = np.zeros(num_envs, np.int64)
        self._all = np.arange(num_envs)
        self._size = (width, height)
        self._frames: Frames | None = None

    def reset(self, *, seed: int | Sequence[int | None] | None = None,
              options: dict | None = None):
        n = self.num_envs
        if seed is None:
            seeds = [None] * n
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"{len(seeds)} seeds for {n} environments")
        if self._rngs is None:
            self._rngs = [seeding.np_random(s)[0] for s in seeds]
        else:
            for i, s in enumerate(seeds):
                if s is not None:  # else the environment's generator carries on
                    self._rngs[i] = seeding.np_random(s)[0]
        if seed is not None:
            self._np_random, self._np_random_seed = seeding.np_random(seeds[0])
        core = self.core
        core.restart(self._all, self._rngs)
        self._autoreset[:] = False
        self._elapsed[:] = 0
        return core.obs.copy(), {"speed_command": core.speed_command.copy(),
                                 "_speed_command": np.ones(n, bool)}

    def step(self, actions):
        core = self.core
        pending = self._autoreset
        core.step(np.asarray(actions, dtype=np.float64))
        restarting = pending.any()
        if restarting:
            ids = np.flatnonzero(pending)
            core.restart(ids, [self._rngs[i] for i in ids])
            self._elapsed[ids] = 0
            self._elapsed[~pending] += 1
        else:
            self._elapsed += 1
        rewards = core.reward.copy()
        terminated = core.terminated.copy()
        if self.max_episode_steps is None:
            truncated = np.zeros(self.num_envs, bool)
        else:
            truncated = self._elapsed >= self.max_episode_steps
        stepped = ~pending
        info: dict[str, Any] = {k: getattr(core, k).copy() for k in INFO_KEYS}
        for k in INFO_KEYS:
            info["_" + k] = stepped
        if restarting:
            rewards[pending] = 0.0
            terminated[pending] = False
            truncated[pending] = False
            for k in INFO_KEYS[:-1]:
                info[k][pending] = 0.0
            info["_speed_command"] = np.ones(self.num_envs, bool)
        done = terminated | truncated
        if self._same_step and done.any():
            # SAME_STEP: the ended episodes restart now; their last observation is
            # info["final_obs"] (as Gymnasium's SyncVectorEnv in that mode)
            ids = np.flatnonzero(done)
            final = np.empty(self.num_envs, dtype=object)
            for i in ids:
                final[i] = core.obs[i].copy()
            info["final_obs"], info["_final_obs"] = final, done.copy()
            core.restart(ids, [self._rngs[i] for i in ids])
            self._elapsed[ids] = 0
            done = np.zeros(self.num_envs, bool)
        self._autoreset = done
        return core.obs.copy(), rewards, terminated, truncated, info

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._frames is None:
            self._frames = Frames(self.model, *self._size)
        qpos = self.core.backend.qpos
        return tuple(self._frames.frame(qpos[i]) for i in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        if self._frames is not None:
            self._frames.close()
            self._frames = None
