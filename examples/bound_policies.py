"""A zero and a random policy on mjbound/Bound-v0's residual mode: the zero policy is
the built-in controller's own gait (return and mean speed of a few seeded episodes);
random residual torques show what a policy starts from.

    pip install "mjbound[gym]"
    python examples/bound_policies.py [--episodes 3] [--speed 1.5] [--scale 0.2]
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import mjbound.gym  # noqa: F401 (registers mjbound/Bound-v0)


def episode(env, policy, seed: int) -> tuple[float, float, int, bool]:
    """(return, mean forward speed m/s, steps, terminated) of one seeded episode."""
    obs, _ = env.reset(seed=seed)
    total, speeds, done, terminated = 0.0, [], False, False
    while not done:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        total += reward
        speeds.append(info["forward_velocity"])
        done = terminated or truncated
    return total, float(np.mean(speeds)), len(speeds), terminated


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=3)
    ap.add_argument("--speed", type=float, default=1.5, help="speed command, m/s")
    ap.add_argument("--scale", type=float, default=0.2,
                    help="the random policy's actions are uniform in +-scale")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    env = gym.make("mjbound/Bound-v0", action_mode="residual", speed_command=args.speed)
    rng = np.random.default_rng(args.seed)
    policies = {
        "zero": lambda obs: np.zeros(4, np.float32),
        f"random +-{args.scale:g}": lambda obs: rng.uniform(-args.scale, args.scale, 4)
        .astype(np.float32),
    }
    print(f"mjbound/Bound-v0, residual mode over the "
          f"{env.unwrapped.core.controller.name} controller, command {args.speed:g} m/s, "
          f"episodes of at most {env.spec.max_episode_steps} steps "
          f"({env.spec.max_episode_steps * env.unwrapped.core.dt:g} s)")
    print(f"{'policy':14s} {'seed':>4s} {'return':>9s} {'mean speed':>11s} {'steps':>6s}  end")
    for name, policy in policies.items():
        for k in range(args.episodes):
            ret, speed, steps, fell = episode(env, policy, args.seed + k)
            print(f"{name:14s} {args.seed + k:4d} {ret:9.1f} {speed:9.2f} m/s {steps:6d}  "
                  f"{'fell' if fell else 'time limit'}")
    env.close()


if __name__ == "__main__":
    main()
