"""The loop's fall and divergence guard: which simulations it stops, and why."""

import numpy as np

from mjbound.config import RunConfig
from mjbound.robot.model import Layout, build_model
from mjbound.sim.loop import _Guard, _load_kernels


def test_the_guard_stops_a_fall_a_blow_up_and_a_nan_and_skips_an_inactive_one():
    config = RunConfig()
    model = build_model(config)
    _load_kernels()
    ly = Layout.of(model)
    guard = _Guard(ly, [config] * 6)
    qpos, qvel = np.zeros((6, model.nq)), np.zeros((6, model.nv))
    qpos[:, ly.rootz] = 0.0  # every trunk at its start height
    qpos[1, ly.pitch] = config.scenario.max_pitch + 1e-9   # pitched over
    qpos[2, ly.rootz] = config.scenario.min_height - ly.trunk_height0 - 1e-9  # sank
    qvel[3, 0] = -100.5                                    # blew up
    qvel[4, 1] = np.nan                                    # a NaN velocity
    qpos[5, ly.pitch] = 10.0                               # fallen, but no longer active
    warned = np.zeros(6, bool)
    active = np.array([True] * 5 + [False])
    np.testing.assert_array_equal(guard.codes(qpos, qvel, warned, active), [0, 1, 1, 2, 2, 0])
    warned[0] = True
    np.testing.assert_array_equal(guard.codes(qpos, qvel, warned, active), [2, 1, 1, 2, 2, 0])
    assert guard.reason(3, qpos, qvel, np.zeros(6, bool)) == "velocity 100.500 above 100"
