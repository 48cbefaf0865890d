"""Environment steps per second of `mjbound/Bound-v0`, side by side in one run:

* one environment (through `gymnasium.make`, and unwrapped) against bare `mj_step` on
  the same steps: the same model, frame_skip physics steps per environment step,
  replaying the controls the environment applied, from the same start;
* the vector environment (`mujoco.batch`, native threads) at N = 64 against
  Gymnasium's `SyncVectorEnv` of 64 single environments, same seeds and actions;
* as a reference, Gymnasium's HalfCheetah-v5 on this machine, if it installs
  (`pip install "gymnasium[mujoco]"`).

    python benchmarks/bench_gym.py [--steps 2000] [--num-envs 64] [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

import gymnasium as gym
import mujoco
import numpy as np

import mjbound.gym  # noqa: F401 (registers mjbound/Bound-v0)
from mjbound.config import RunConfig

KWARGS = {"action_mode": "residual", "base_controller": "open-loop", "speed_command": 1.5}


def _episodes(env, actions: np.ndarray, data=None, ctrls=None, starts=None) -> float:
    """Seconds to step env through actions, resetting at each episode's end; with data,
    also record each tick's controls and each episode's start."""
    env.reset(seed=0)
    if starts is not None:
        starts[0] = (data.qpos.copy(), data.qvel.copy())
    t0 = time.perf_counter()
    for k in range(len(actions)):
        _, _, term, trunc, _ = env.step(actions[k])
        if ctrls is not None:
            ctrls[k] = data.ctrl
        if term or trunc:
            env.reset()
            if starts is not None:
                starts[k + 1] = (data.qpos.copy(), data.qvel.copy())
    return time.perf_counter() - t0


def single(steps: int, kwargs: dict, scale: float) -> tuple[float, float, float]:
    """(env steps/s through gym.make, unwrapped, bare mj_step on the same steps) for
    seeded uniform actions in +-scale; the bare loop replays the controls the
    environment applied (frame_skip mj_steps each) and its resets (mj_resetData, the
    start's state, mj_forward)."""
    env = gym.make("mjbound/Bound-v0", **kwargs)
    raw = env.unwrapped
    core = raw.core
    data, model, frame_skip = core.backend.data, core.model, core.config.substeps
    actions = (scale * np.random.default_rng(1).uniform(-1, 1, (steps, 4))).astype(np.float32)
    ctrls, starts = np.zeros((steps, model.nu)), {}
    _episodes(env, actions, data, ctrls, starts)
    t_env = _episodes(env, actions)
    t_raw = _episodes(raw, actions)
    bare = mujoco.MjData(model)
    t0 = time.perf_counter()
    for k in range(steps):
        if k in starts:
            mujoco.mj_resetData(model, bare)
            bare.qpos[:], bare.qvel[:] = starts[k]
            mujoco.mj_forward(model, bare)
        bare.ctrl[:] = ctrls[k]
        mujoco.mj_step(model, bare, frame_skip)
    t_bare = time.perf_counter() - t0
    env.close()
    return steps / t_env, steps / t_raw, steps / t_bare


def vector(num: int, steps: int) -> tuple[float, float]:
    """(env steps/s of the vector env, of SyncVectorEnv), same seeds and actions."""
    rng = np.random.default_rng(0)
    actions = rng.uniform(-0.2, 0.2, (steps, num, 4)).astype(np.float32)
    rates = []
    for make in (lambda: gym.make_vec("mjbound/Bound-v0", num_envs=num,
                                      vectorization_mode="vector_entry_point", **KWARGS),
                 lambda: gym.make_vec("mjbound/Bound-v0", num_envs=num,
                                      vectorization_mode="sync", **KWARGS)):
        env = make()
        env.reset(seed=0)
        t0 = time.perf_counter()
        for k in range(steps):
            env.step(actions[k])
        rates.append(num * steps / (time.perf_counter() - t0))
        env.close()
    return rates[0], rates[1]


def half_cheetah(steps: int) -> float | str:
    """HalfCheetah-v5 env steps/s with random actions, or why it does not run."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            env = gym.make("HalfCheetah-v5")
    except Exception as exc:  # not installed, or not working with this mujoco
        return f"not available here ({type(exc).__name__}: {exc})"
    env.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, (steps, 6)).astype(np.float32)
    t0 = time.perf_counter()
    for k in range(steps):
        _, _, term, trunc, _ = env.step(actions[k])
        if term or trunc:
            env.reset()
    rate = steps / (time.perf_counter() - t0)
    env.close()
    return rate


ROWS = (("torque", {"action_mode": "torque"}, 1.0),
        ("residual", {"action_mode": "residual", "base_controller": "open-loop", "speed_command": 1.5}, 0.0))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=2000, help="steps of the one-env rows")
    ap.add_argument("--vector-steps", type=int, default=200, help="steps of the vector rows")
    ap.add_argument("--num-envs", type=int, default=64)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    n = args.num_envs
    print(f"mjbound/Bound-v0, mujoco {mujoco.__version__}, gymnasium {gym.__version__}; "
          f"median of {args.repeat}; load average {os.getloadavg()[0]:.1f} on "
          f"{os.cpu_count()} CPUs at the start")
    for name, kwargs, scale in ROWS:
        env_sps, raw_sps, bare_sps = np.median(
            [single(args.steps, kwargs, scale) for _ in range(args.repeat)], axis=0)
        what = "random actions" if scale else "zero actions (the open-loop gait)"
        print(f"one env, action_mode={name}, {what}, {args.steps} steps "
              f"(frame_skip {RunConfig().substeps}):")
        print(f"  {'bare mj_step (same steps)':34s} {bare_sps:10,.0f} env steps/s")
        print(f"  {'env through gymnasium.make':34s} {env_sps:10,.0f} env steps/s   "
              f"{env_sps / bare_sps:.2f} of bare")
        print(f"  {'env unwrapped':34s} {raw_sps:10,.0f} env steps/s   "
              f"{raw_sps / bare_sps:.2f} of bare")
    vec = np.median([vector(n, args.vector_steps) for _ in range(args.repeat)], axis=0)
    print(f"{n} envs, {KWARGS}, {args.vector_steps} steps of random actions in +-0.2:")
    print(f"  {f'SyncVectorEnv of {n}':34s} {vec[1]:10,.0f} env steps/s")
    print(f"  {f'vector env (mujoco.batch), N = {n}':34s} {vec[0]:10,.0f} env steps/s   "
          f"{vec[0] / vec[1]:.2f} x SyncVectorEnv")
    cheetah = half_cheetah(args.steps)
    if isinstance(cheetah, str):
        print(f"{'HalfCheetah-v5 (reference)':36s} {cheetah}")
    else:
        print(f"{'HalfCheetah-v5 (reference)':36s} {cheetah:10,.0f} env steps/s   "
              "(its frame_skip 5, random actions)")


if __name__ == "__main__":
    main()
