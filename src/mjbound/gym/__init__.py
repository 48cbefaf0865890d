"""Gymnasium environments of the bounding robot (``pip install "mjbound[gym]"``).

Importing this package registers ``mjbound/Bound-v0``:
``gymnasium.make("mjbound/Bound-v0", **kwargs)`` builds one environment (`BoundEnv`),
``gymnasium.make_vec("mjbound/Bound-v0", num_envs=N,
vectorization_mode="vector_entry_point")`` N on one `mujoco.batch`
(`BoundVectorEnv`). docs/gym.md documents the spaces, reward and arguments.
"""

from __future__ import annotations

import gymnasium

from .core import BoundCore, make_config
from .env import ENV_ID, MAX_EPISODE_STEPS, BoundEnv
from .spaces import ACTIONS, OBSERVATION_NAMES, OBSERVATIONS, TORQUE_LIMITS
from .vector import BoundVectorEnv

__all__ = ["ENV_ID", "MAX_EPISODE_STEPS", "BoundEnv", "BoundVectorEnv", "BoundCore",
           "make_config", "ACTIONS", "OBSERVATIONS", "OBSERVATION_NAMES", "TORQUE_LIMITS"]

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="mjbound.gym.env:BoundEnv",
                       vector_entry_point="mjbound.gym.vector:BoundVectorEnv",
                       max_episode_steps=MAX_EPISODE_STEPS)
