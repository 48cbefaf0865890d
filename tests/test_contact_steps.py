"""The log misses no toe contact between its samples: a replay of each run physics step
by step, from each logged state and ctrl, finds every contact the log records and
none it does not."""

import mujoco
import numpy as np
import pytest

from mjbound import config as cfg
from mjbound.control.phase import hysteresis
from mjbound.metrics.contact import contacts
from mjbound.robot.model import INTEGRATION_STATE, Layout, build_model
from mjbound.sim.run import run

CASES = {
    "open loop": {},
    "speed command": {"scenario.controller": "bound", "scenario.speed_command": "1.5",
                      "scenario.initial_speed": 1.5},
    "incline 0.1 rad": {"scenario.incline": 0.1},
}


def replay(config, log):
    """(n - 1, S, 2) touch forces at every physics step between samples, from mj_forward
    at each real state, and the qpos the steps reach at each next sample."""
    model = build_model(config)
    data = mujoco.MjData(model)
    touch = Layout.of(model).touch
    n, nstep = log["time"].size, config.substeps
    forces, reached = np.zeros((n - 1, nstep, 2)), np.zeros((n - 1, model.nq))
    for k in range(n - 1):
        mujoco.mj_setState(model, data, log["state"][k], INTEGRATION_STATE)
        for j in range(nstep):
            mujoco.mj_forward(model, data)
            forces[k, j] = data.sensordata[touch]
            mujoco.mj_step(model, data)
        reached[k] = data.qpos
    return forces, reached


@pytest.fixture(scope="module", params=list(CASES), ids=list(CASES))
def replayed(request):
    config = cfg.replace(cfg.RunConfig(), {"scenario.duration": 1.5, **CASES[request.param]})
    result = run(config)
    return (config, result.log, *replay(result.config, result.log), result.summary)


def test_the_replay_is_the_run(replayed):
    _, log, _, reached, _ = replayed
    assert np.array_equal(reached, log["qpos"][1:])


def test_every_contact_between_samples_is_in_the_log(replayed):
    config, log, forces, _, _ = replayed
    n, nstep = forces.shape[:2]
    g, dt = config.gait, config.solver.timestep
    on = hysteresis(forces.reshape(-1, 2), g.touch_on, g.touch_off).reshape(n, nstep, 2)
    before = np.concatenate([np.zeros((1, 2), bool), on.reshape(-1, 2)[:-1]]).reshape(on.shape)
    starts = on & ~before
    # the runs touch the ground between samples, unseen by them
    sample_on = log["touch"][1:] > g.touch_on
    hidden = on.any(axis=1) & ~sample_on & ~(log["touch"][:-1] > g.touch_on)
    assert hidden.sum() >= 3
    assert np.array_equal(log["contact_starts"][:-1], starts.sum(axis=1))
    np.testing.assert_allclose(log["contact_time"][:-1], on.sum(axis=1) * dt)
    np.testing.assert_allclose(log["touch_peak"][:-1], forces.max(axis=1))
    np.testing.assert_allclose(log["touch_impulse"][:-1], forces.sum(axis=1) * dt, rtol=1e-12)
    t_step = log["time"][:-1, None, None] + np.arange(nstep)[None, :, None] * dt
    first = np.where(starts, t_step, np.inf).min(axis=1)
    np.testing.assert_allclose(np.where(np.isnan(log["contact_start"][:-1]), np.inf,
                                        log["contact_start"][:-1]), first)


def test_contact_impulse_is_strikes_and_stances(replayed):
    """Every contact's impulse is a strike's or a stance's: the toe impulse in contact
    is all accounted for, and the strikes' impulse is what the summary reports."""
    config, log, forces, _, summary = replayed
    found = contacts(log)
    for leg in range(2):
        ep = found.episodes[leg]
        assert ep["start"].size == log["contact_starts"][:, leg].sum()
        assert np.all(ep["end"] >= ep["start"])
    strikes = sum(s["impulse_ns"] for s in found.strikes)
    total = sum(e["impulse_ns"].sum() for e in found.episodes)
    assert 0 <= strikes <= total <= forces.sum() * config.solver.timestep * (1 + 1e-12)
    assert summary["swing_strike_impulse_ns"] == pytest.approx(strikes)
    assert summary["touchdown_bounces"] == sum(s["bounces"] for leg in found.stances
                                               for s in leg)


def test_a_log_without_the_per_step_contact_keys_is_refused_in_one_line(tmp_path):
    """A log.npz written before contact was kept at every physics step lacks its keys:
    reading it names them instead of failing later on a KeyError."""
    from mjbound.errors import UsageError
    from mjbound.sim.output import read_log, save_npz

    save_npz(tmp_path / "log.npz", {"time": np.zeros(3), "touch": np.zeros((3, 2))})
    with pytest.raises(UsageError, match=r"lacks the log keys .*touch_peak"):
        read_log(tmp_path)
