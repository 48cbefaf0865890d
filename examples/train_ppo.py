"""A short PPO run (stable-baselines3) on mjbound/Bound-v0's vector environment in
residual mode: the policy adds joint torques to the built-in controller's bound, to
track a speed command drawn per episode. Writes the learning curve (mean return of
the episodes ended in each rollout, and of the zero policy for reference) as a figure.

    pip install torch==2.13.0 && pip install "mjbound[train]"
    python examples/train_ppo.py [--timesteps 300000] [--num-envs 16] [--out docs/figures]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import gymnasium as gym
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from stable_baselines3 import PPO  # noqa: E402
from stable_baselines3.common.vec_env import VecEnv  # noqa: E402

import mjbound.gym  # noqa: E402,F401 (registers mjbound/Bound-v0)


class SB3Vector(VecEnv):
    """A Gymnasium vector env in SAME_STEP autoreset mode as a stable-baselines3 VecEnv
    (which restarts an ended episode at once and hands back its last observation as
    info["terminal_observation"]); records each ended episode's return."""

    def __init__(self, env, seed: int):
        self.render_mode = None
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)
        self.env, self._seed, self._actions = env, seed, None
        self._returns = np.zeros(env.num_envs)
        self.episodes: list[float] = []

    def reset(self):
        obs, _ = self.env.reset(seed=self._seed)
        self._returns[:] = 0
        return obs.astype(np.float32)

    def step_async(self, actions):
        self._actions = actions

    def step_wait(self):
        obs, rewards, term, trunc, info = self.env.step(self._actions)
        self._returns += rewards
        done = term | trunc
        infos = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(done):
            infos[i] = {"terminal_observation": info["final_obs"][i].astype(np.float32),
                        "TimeLimit.truncated": bool(trunc[i] and not term[i])}
            self.episodes.append(float(self._returns[i]))
            self._returns[i] = 0
        return obs.astype(np.float32), rewards.astype(np.float32), done, infos

    def close(self):
        self.env.close()

    def get_attr(self, attr_name, indices=None):
        return [getattr(self.env, attr_name)] * self.num_envs

    def set_attr(self, attr_name, value, indices=None):
        setattr(self.env, attr_name, value)

    def env_method(self, method_name, *args, indices=None, **kwargs):
        return [getattr(self.env, method_name)(*args, **kwargs)]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * self.num_envs


def zero_policy_return(kwargs: dict, episodes: int, max_steps: int) -> float:
    env = gym.make("mjbound/Bound-v0", max_episode_steps=max_steps, **kwargs)
    out = []
    for k in range(episodes):
        env.reset(seed=1000 + k)
        total, done = 0.0, False
        while not done:
            _, r, term, trunc, _ = env.step(np.zeros(4, np.float32))
            total, done = total + r, term or trunc
        out.append(total)
    return float(np.mean(out))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--timesteps", type=int, default=300_000)
    ap.add_argument("--num-envs", type=int, default=16)
    ap.add_argument("--max-episode-steps", type=int, default=1000, help="5 s at 5 ms ticks")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="docs/figures")
    args = ap.parse_args()
    kwargs = {"action_mode": "residual", "base_controller": "open-loop", "speed_range": (1.0, 2.0)}
    vec = gym.make_vec("mjbound/Bound-v0", num_envs=args.num_envs,
                       vectorization_mode="vector_entry_point", autoreset_mode="SameStep",
                       max_episode_steps=args.max_episode_steps, **kwargs)
    env = SB3Vector(vec, args.seed)
    model = PPO("MlpPolicy", env, n_steps=256, batch_size=1024, n_epochs=5,
                learning_rate=3e-4, gamma=0.99, gae_lambda=0.95, ent_coef=0.0,
                policy_kwargs={"log_std_init": -2.0, "net_arch": [64, 64]},
                seed=args.seed, verbose=0, device="cpu")
    curve = []  # (timesteps, mean return of the episodes ended since the last point)
    t0 = time.perf_counter()
    rollout = args.num_envs * 256
    seen = 0
    while model.num_timesteps < args.timesteps:
        model.learn(rollout, reset_num_timesteps=False, progress_bar=False)
        new = env.episodes[seen:]
        seen = len(env.episodes)
        if new:
            curve.append((model.num_timesteps, float(np.mean(new)), len(new)))
            print(f"{model.num_timesteps:8d} steps  {time.perf_counter() - t0:6.0f} s  "
                  f"mean return {curve[-1][1]:7.1f} over {len(new)} episodes", flush=True)
    wall = time.perf_counter() - t0
    zero = zero_policy_return(kwargs, 8, args.max_episode_steps)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    steps, returns, _ = np.array(curve).T
    fig, ax = plt.subplots(figsize=(7, 3.6))
    ax.plot(steps, returns, label="PPO (residual over the open-loop controller)")
    ax.axhline(zero, color="grey", ls="--", label="zero policy (the controller alone)")
    ax.set_xlabel("environment steps")
    ax.set_ylabel(f"episode return ({args.max_episode_steps} steps max)")
    ax.set_title(f"mjbound/Bound-v0, {args.num_envs} envs, {wall / 60:.1f} min on this machine")
    ax.legend(loc="lower right")
    fig.tight_layout()
    fig.savefig(out / "gym_learning_curve.png", dpi=110)
    summary = {"timesteps": int(model.num_timesteps), "wall_time_s": round(wall, 1),
               "final_mean_return": curve[-1][1], "zero_policy_return": zero,
               "num_envs": args.num_envs, "max_episode_steps": args.max_episode_steps,
               "curve": curve}
    (out / "gym_learning_curve.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps({k: v for k, v in summary.items() if k != "curve"}))


if __name__ == "__main__":
    main()
