"""The Gymnasium environment mjbound/Bound-v0: Gymnasium's checker, seeded
determinism, the vector environment equal to single ones bit for bit, the residual
mode's built-in gait, frames that follow the robot, a headless backend picked without
MUJOCO_GL, config validation, and the documented spaces."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import mjbound.gym as mgym  # noqa: E402
from mjbound.config import ConfigError  # noqa: E402
from mjbound.gym.spaces import OBSERVATIONS, TORQUE_LIMITS  # noqa: E402

DOCS = Path(__file__).resolve().parents[1] / "docs" / "gym.md"


def test_the_env_passes_gymnasiums_checker_without_warnings(gl_backend):
    from gymnasium.utils.env_checker import check_env

    for kwargs in ({}, {"action_mode": "residual", "speed_command": 1.5}):
        env = gym.make(mgym.ENV_ID, **kwargs)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            check_env(env.unwrapped)  # renders rgb_array too (and human with a display)
        env.close()


def _episode(env, seed: int, steps: int):
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = [obs]
    for _ in range(steps):
        obs, reward, term, trunc, info = env.step(rng.uniform(-1, 1, 4).astype(np.float32))
        out.append(np.r_[obs, reward, term, trunc, info["reward_tracking"]])
        if term or trunc:
            break
    return np.concatenate(out)


def test_reset_with_a_seed_gives_the_same_episode_bit_for_bit():
    env = gym.make(mgym.ENV_ID, action_mode="residual")
    first, second = _episode(env, 7, 200), _episode(env, 7, 200)
    assert np.array_equal(first, second)
    assert not np.array_equal(first, _episode(env, 8, 200))  # the seed draws command, noise


def test_the_vector_env_equals_single_envs_with_resets_inside_the_window():
    n, steps = 8, 500
    # torque mode under random actions falls within a few hundred ms; the short time
    # limit truncates the others: every environment restarts inside the window
    kwargs = {"action_mode": "torque", "config": {"scenario.max_pitch": 0.5}}
    vec = gym.make_vec(mgym.ENV_ID, num_envs=n, vectorization_mode="vector_entry_point",
                       max_episode_steps=60, **kwargs)
    assert vec.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    singles = gym.vector.SyncVectorEnv(
        [lambda: gym.make(mgym.ENV_ID, max_episode_steps=60, **kwargs) for _ in range(n)])
    a, _ = vec.reset(seed=11)
    b, _ = singles.reset(seed=11)
    assert np.array_equal(a, b)
    rng = np.random.default_rng(0)
    ends = np.zeros(2, int)
    for _ in range(steps):
        action = rng.uniform(-1, 1, (n, 4)).astype(np.float32)
        got, want = vec.step(action), singles.step(action)
        for x, y in zip(got[:4], want[:4]):
            assert np.array_equal(x, y)
        ends += [got[2].sum(), got[3].sum()]
    assert ends[0] >= n and ends[1] >= 1  # falls and time limits both inside the window
    vec.close()
    singles.close()


def test_the_residual_mode_at_zero_actions_is_the_bound_controllers_gait():
    from mjbound import config as cfg
    from mjbound.control.bound import BoundController
    from mjbound.sim.run import run

    env = gym.make(mgym.ENV_ID, action_mode="residual", speed_command=1.5,
                   reset_noise_scale=0.0)
    core = env.unwrapped.core
    assert isinstance(core.controller.base, BoundController)
    assert env.unwrapped.config.scenario.initial_knee > 0  # from the bound's crouch
    env.reset(seed=0)
    steps, speeds, done = 0, [], False
    while not done:
        _, _, term, trunc, info = env.step(np.zeros(4, np.float32))
        assert not term
        speeds.append(info["forward_velocity"])
        steps, done = steps + 1, term or trunc
    assert steps * core.dt == pytest.approx(1.0)  # 2000 steps of its 0.5 ms tick
    # the base controller alone on the same config, as long
    alone = run(cfg.replace(env.unwrapped.config, {"scenario.duration": 1.0}))
    assert alone.summary["status"] == "ok"
    assert np.mean(speeds) == pytest.approx(alone.summary["mean_speed_mps"], rel=0.05)
    # the paper's open loop stays available under it
    paper = gym.make(mgym.ENV_ID, action_mode="residual", base_controller="open-loop")
    assert type(paper.unwrapped.core.controller.base).__name__ == "OpenLoopController"


def _trunk_pixels(frame: np.ndarray) -> tuple[int, float, float]:
    """(count, mean column, mean row) of the trunk's orange pixels in a frame."""
    r, g, b = (frame[..., k].astype(int) for k in range(3))
    rows, cols = np.nonzero((r > g + 40) & (g > b + 25))
    return len(rows), float(cols.mean()) if len(rows) else np.nan, \
        float(rows.mean()) if len(rows) else np.nan


def test_rgb_array_frames_keep_the_trunk_in_view_over_a_long_episode(gl_backend):
    # the open loop's 5 ms step carries the robot 8 m in 1600 steps (the bound's 0.5 ms
    # step would need ten times as many)
    env = gym.make(mgym.ENV_ID, action_mode="residual", base_controller="open-loop",
                   render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    first = _trunk_pixels(env.render())
    assert first[0] > 100
    for step in range(1, 1601):
        _, _, term, trunc, _ = env.step(np.zeros(4, np.float32))
        assert not (term or trunc)
        if step % 400 == 0:  # the robot has run about 3 m between frames
            count, col, row = _trunk_pixels(env.render())
            assert count > 0.7 * first[0], step
            assert abs(col - 80) < 30 and abs(row - first[2]) < 20, (step, col, row)
    assert env.unwrapped.core.backend.data.qpos[0] > 8.0  # it went far out of the start's view
    env.close()


def test_rgb_array_picks_a_headless_backend_without_mujoco_gl(gl_backend):
    env = {k: v for k, v in os.environ.items()
           if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM", "DISPLAY", "WAYLAND_DISPLAY")}
    code = ("import gymnasium, mjbound.gym\n"
            "env = gymnasium.make('mjbound/Bound-v0', render_mode='rgb_array', width=64, "
            "height=48)\n"
            "env.reset(seed=0)\nframe = env.render()\n"
            "print(frame.shape, int(frame.std() > 5))\n")
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ["(48,", "64,", "3)", "1"], proc.stdout


def test_a_bad_config_value_raises_the_configs_error_naming_the_field():
    with pytest.raises(ConfigError, match="robot.spring_k"):
        gym.make(mgym.ENV_ID, config={"robot.spring_k": -1})
    with pytest.raises(ConfigError, match="robot.nonsense"):
        gym.make(mgym.ENV_ID, config={"robot.nonsense": 1})
    with pytest.raises(ConfigError, match="scenario.incline"):
        gym.make(mgym.ENV_ID, slope=1.0)
    with pytest.raises(ConfigError, match="action_mode"):
        gym.make(mgym.ENV_ID, action_mode="position")
    env = gym.make(mgym.ENV_ID, config={"robot.spring_k": 4000}, slope=0.1)
    assert env.unwrapped.config.robot.spring_k == 4000.0
    assert env.unwrapped.reset(seed=0)[0][-1] == pytest.approx(0.1)


def _doc_table(heading: str) -> list[list[str]]:
    """The first table under a heading of docs/gym.md, separator row dropped."""
    table, started = [], False
    for ln in DOCS.read_text().split(heading, 1)[1].splitlines():
        if ln.startswith("|"):
            started = True
            cells = [c.strip().strip("`") for c in ln.strip().strip("|").split("|")]
            if not set("".join(cells)) <= set("-: "):
                table.append(cells)
        elif started:
            break
    return table


def _range(lo: float, hi: float) -> str:
    text = lambda x: {np.pi: "π", -np.pi: "-π"}.get(x, f"{x:g}")  # noqa: E731
    return f"[{text(lo)}, {text(hi)}]"


def test_the_spaces_match_the_documented_tables():
    env = gym.make(mgym.ENV_ID)
    assert env.action_space.shape == (4,) and env.observation_space.shape == (len(OBSERVATIONS),)
    assert np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)
    header, *rows = _doc_table("## Observation space")
    assert header[:4] == ["index", "name", "unit", "range"]
    assert [int(r[0]) for r in rows] == list(range(len(OBSERVATIONS)))
    assert [(r[1], r[2], r[3]) for r in rows] == [(o[0], o[1], _range(o[2], o[3]))
                                                  for o in OBSERVATIONS]
    assert np.array_equal(env.observation_space.low, [o[2] for o in OBSERVATIONS])
    header, *rows = _doc_table("## Action space")
    assert [r[1] for r in rows] == list(mgym.ACTIONS)
    assert [float(r[2].lstrip("±")) for r in rows] == list(TORQUE_LIMITS)
