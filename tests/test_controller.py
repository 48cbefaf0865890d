import numpy as np
import pytest

from mjbound import config as cfg
from mjbound.control.base import STANCE, SWING, UNLOAD
from mjbound.control.open_loop import OpenLoopController
from mjbound.control.phase import PhaseDetector
from mjbound.robot.model import Layout, build_model, leg_offset, servo_gains


def _controller(model, configs):
    kp = np.repeat(servo_gains(model)[0][None], len(configs), axis=0)
    return OpenLoopController(configs, Layout.of(model), kp)


def _detector(contact):
    n = contact.shape[0]
    ones = np.ones(n)
    return PhaseDetector.create(20 * ones, 5 * ones, 0.04 * ones, 0.04 * ones, 0 * ones,
                                0.01 * ones, initial_contact=contact)


def test_leg_offset_geometry():
    # straight knee: the hip-to-toe line is the thigh; 90 deg with equal links: 45 deg
    assert leg_offset(np.array(0.0), 0.325, 0.325) == 0.0
    np.testing.assert_allclose(leg_offset(np.array(np.pi / 2), 0.325, 0.325), np.pi / 4)


def test_batch_rows_equal_single_runs(model):
    """The controller is array code over nsim: row i of a batch equals a batch of one."""
    rng = np.random.default_rng(1)
    configs = [cfg.apply_overrides(cfg.RunConfig(), [f"gait.back_touchdown_angle={a}",
                                                     f"gait.front_hip_torque={t}"])
               for a, t in ((0.05, 25), (0.2, 10), (-0.1, 40))]
    qpos = np.tile(model.keyframe("home").qpos, (3, 1)) + rng.normal(0, 0.1, (3, model.nq))
    qvel = rng.normal(0, 1, (3, model.nv))
    contact = np.array([[True, False], [False, True], [True, True]])
    time = np.full(3, 1.0)
    batch = _controller(model, configs)
    det = _detector(contact)
    state = batch.reset(time - 0.5, det)
    out = batch(time, qpos, qvel, det, state).copy()
    for i, c in enumerate(configs):
        one = _controller(model, [c])
        d1 = _detector(contact[i:i + 1])
        s1 = one.reset(time[i:i + 1] - 0.5, d1)
        np.testing.assert_array_equal(one(time[i:i + 1], qpos[i:i + 1], qvel[i:i + 1], d1, s1),
                                      out[i:i + 1])
        np.testing.assert_array_equal(s1.mode, state.mode[i:i + 1])
    assert out.shape == (3, model.nu) and np.isfinite(out).all()
    assert not np.array_equal(out[0], out[1])  # the configs really differ


def _one_leg_setup(model, contact, overrides=()):
    """A controller (default config plus `overrides`), detector and state for one
    simulation at home."""
    c = cfg.apply_overrides(cfg.RunConfig(), list(overrides))
    ctl = _controller(model, [c])
    det = _detector(np.array([contact]))
    state = ctl.reset(np.zeros(1), det)
    return c, ctl, ctl.layout, det, state, model.keyframe("home").qpos[None].copy()


def test_stance_applies_the_papers_torques_with_propulsive_signs(model):
    c, ctl, layout, det, state, qpos = _one_leg_setup(model, [True, True])
    assert (state.mode == STANCE).all()
    u = ctl(np.array([0.01]), qpos, np.zeros((1, model.nv)), det, state)
    g = c.gait
    np.testing.assert_allclose(u[0, layout.hip_act], [-g.back_hip_torque, -g.front_hip_torque])
    np.testing.assert_allclose(u[0, layout.knee_act], [-g.back_knee_torque, -g.front_knee_torque])
    np.testing.assert_array_equal(u[0, layout.hip_servo], [0, 0])  # servo off in stance


def test_liftoff_angle_ends_the_push_and_airborne_leg_swings(model):
    c, ctl, layout, det, state, qpos = _one_leg_setup(model, [True, False])
    qpos[0, layout.hip[0]] = -c.gait.back_liftoff_angle - 0.01  # swept past the lift-off angle
    ctl(np.array([0.1]), qpos, np.zeros((1, model.nv)), det, state)
    assert state.mode[0, 0] == UNLOAD
    det.contact[:] = False  # the toe leaves the ground
    u = ctl(np.array([0.11]), qpos, np.zeros((1, model.nv)), det, state)
    assert state.mode[0, 0] == SWING
    assert u[0, layout.hip_servo[0]] == 1.0
    kp = servo_gains(model)[0][0, 0]
    expected = kp * (c.gait.back_touchdown_angle
                     - leg_offset(c.gait.back_touchdown_knee, 0.325, c.robot.spring_free_length))
    assert u[0, layout.hip_act[0]] == pytest.approx(expected)


def test_servo_gains_follow_frequency_and_damping():
    slow = build_model(cfg.apply_overrides(cfg.RunConfig(), ["gait.servo_frequency=5"]))
    fast = build_model(cfg.apply_overrides(cfg.RunConfig(), ["gait.servo_frequency=10"]))
    kp5, kd5 = servo_gains(slow)
    kp10, kd10 = servo_gains(fast)
    np.testing.assert_allclose(kp10 / kp5, 4.0)
    np.testing.assert_allclose(kd10 / kd5, 2.0)
    assert (kp5 > 0).all() and (kd5 > 0).all()


@pytest.mark.parametrize("rule, expected", [("on", UNLOAD), ("back", UNLOAD), ("off", STANCE),
                                            ("front", STANCE)])
def test_other_legs_touchdown_ends_the_push_when_asked(model, rule, expected):
    """gait.liftoff_on_touchdown on or back: the back leg stops pushing when the front
    lands; off or front: it pushes on."""
    c, ctl, layout, det, state, qpos = _one_leg_setup(
        model, [True, False], [f"gait.liftoff_on_touchdown={rule}"])
    # the front leg swung to its touchdown angle (within the window), the back leg
    # mid-stance, well short of its lift-off angle
    qpos[0, layout.hip[1]] = c.gait.front_touchdown_angle
    ctl(np.array([0.1]), qpos, np.zeros((1, model.nv)), det, state)
    assert tuple(state.mode[0]) == (STANCE, SWING)
    det.contact[:] = True  # the front toe lands
    ctl(np.array([0.2]), qpos, np.zeros((1, model.nv)), det, state)
    assert state.mode[0, 1] == STANCE
    assert state.mode[0, 0] == expected


@pytest.mark.parametrize("frame, expected", [("trunk", UNLOAD), ("ground", STANCE)])
def test_liftoff_frame_reads_the_angle_at_the_hip_or_from_the_ground(model, frame, expected):
    """With the trunk pitched nose-up by 0.3 rad and the hip swept back by the lift-off
    angle, the leg is past lift-off at the hip joint but not from the ground normal."""
    c, ctl, layout, det, state, qpos = _one_leg_setup(
        model, [True, True], [f"gait.liftoff_frame={frame}"])
    qpos[0, layout.pitch] = 0.3
    qpos[0, layout.hip[0]] = -c.gait.back_liftoff_angle - 0.01
    ctl(np.array([0.1]), qpos, np.zeros((1, model.nv)), det, state)
    assert ctl.leg_angle(qpos)[0, 0] > -c.gait.back_liftoff_angle  # not past it from the ground
    assert state.mode[0, 0] == expected
