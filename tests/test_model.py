import mujoco
import numpy as np
import pytest

from mjbound import config as cfg
from mjbound.robot.model import LEGS, Layout, build_model, model_path, set_incline

N = cfg.RobotParams().legs_per_lumped_leg


def test_model_file_opens_on_its_own():
    m = mujoco.MjModel.from_xml_path(str(model_path()))
    assert m.nq == 9 and m.nu == 8  # 4 torque motors + 4 switchable servos


def test_table2_values_read_back_from_the_compiled_model(model):
    r = cfg.RobotParams()
    assert r.legs_per_lumped_leg == 2
    np.testing.assert_allclose(model.body("trunk").mass, 23.0, err_msg="mb")
    np.testing.assert_allclose(model.body("trunk").inertia[1], 1.091, err_msg="I")
    for leg, sign in zip(LEGS, (-1, 1)):
        np.testing.assert_allclose(model.body(f"{leg}_thigh").mass, N * 0.85, err_msg="m1")
        np.testing.assert_allclose(model.body(f"{leg}_shank").mass, N * 0.82, err_msg="m2")
        np.testing.assert_allclose(model.body(f"{leg}_thigh").inertia[1], N * 0.020, err_msg="I1")
        np.testing.assert_allclose(model.body(f"{leg}_shank").inertia[1], N * 0.019, err_msg="I2")
        np.testing.assert_allclose(model.body(f"{leg}_thigh").pos, [sign * 0.4, 0, 0], err_msg="2L")
        np.testing.assert_allclose(model.body(f"{leg}_shank").pos, [0, 0, -0.325], err_msg="l1")
        np.testing.assert_allclose(model.site(f"{leg}_toe").pos, [0, 0, -0.325], err_msg="l2")
        # the lower link's mass sits at the toe
        np.testing.assert_allclose(model.body(f"{leg}_shank").ipos, [0, 0, -0.325])
        spring = model.joint(f"{leg}_spring")
        np.testing.assert_allclose(model.jnt_stiffness[spring.id], 3600.0, err_msg="k")
        np.testing.assert_allclose(model.dof_damping[spring.dofadr[0]], 30.0, err_msg="b")
        np.testing.assert_allclose(model.qpos_spring[spring.qposadr[0]],
                                   r.spring_free_length - 0.325, err_msg="l0")
        np.testing.assert_allclose(model.geom(f"{leg}_toe").friction[0], 0.35, err_msg="mu")
    np.testing.assert_allclose(model.geom("ground").friction[0], 0.35, err_msg="mu ground")
    total = 23.0 + 2 * N * (0.85 + 0.82)
    np.testing.assert_allclose(model.body("trunk").subtreemass, total)


def test_robot_parameters_override_the_model_without_xml_edits():
    c = cfg.apply_overrides(cfg.RunConfig(), [
        "robot.spring_k=5000", "robot.spring_damping=12", "robot.body_mass=30",
        "robot.friction=0.6", "robot.thigh_length=0.3", "robot.legs_per_lumped_leg=1",
        "robot.hip_spacing=1.0"])
    m = build_model(c)
    j = m.joint("front_spring")
    assert m.jnt_stiffness[j.id] == 5000 and m.dof_damping[j.dofadr[0]] == 12
    assert m.body("trunk").mass == 30 and m.geom("back_toe").friction[0] == 0.6
    assert m.body("back_shank").pos[2] == pytest.approx(-0.3)
    assert m.body("back_thigh").mass == pytest.approx(0.85)
    assert m.body("front_thigh").pos[0] == pytest.approx(0.5)


def test_every_element_is_named_and_promised_parts_exist(model):
    for kind, count in (("body", model.nbody), ("joint", model.njnt), ("geom", model.ngeom),
                        ("actuator", model.nu), ("sensor", model.nsensor),
                        ("camera", model.ncam), ("site", model.nsite)):
        for i in range(1, count) if kind == "body" else range(count):
            assert getattr(model, kind)(i).name, f"unnamed {kind} {i}"
    assert {model.camera(i).name for i in range(model.ncam)} >= {"track", "side"}
    assert {model.sensor(i).name for i in range(model.nsensor)} == {"back_touch", "front_touch"}
    assert model.sensor("back_touch").type == mujoco.mjtSensor.mjSENS_TOUCH
    key = model.keyframe("home")
    np.testing.assert_array_equal(key.qpos, np.zeros(model.nq))  # Table 1: all angles 0
    names = [model.joint(i).name for i in range(model.njnt)]
    assert names[:3] == ["rootx", "rootz", "rooty"]
    assert model.jnt_type[model.joint("rooty").id] == mujoco.mjtJoint.mjJNT_HINGE


def test_home_pose_has_legs_of_065_m(model):
    d = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, d, model.keyframe("home").id)
    mujoco.mj_forward(model, d)
    for leg in LEGS:
        hip = d.body(f"{leg}_thigh").xpos
        toe = d.site(f"{leg}_toe").xpos
        assert np.linalg.norm(toe - hip) == pytest.approx(0.65)


def test_random_control_steps_without_warnings(model):
    d = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    mujoco.mj_resetDataKeyframe(model, d, 0)
    lo, hi = model.actuator_ctrlrange.T
    for _ in range(int(3.0 / model.opt.timestep)):
        d.ctrl[:] = rng.uniform(lo, hi)
        mujoco.mj_step(model, d)
    # the joints' actuator force range is the motor limit, whatever the commands
    assert np.abs(d.qfrc_actuator).max() <= 150 + 1e-9
    assert sum(w.number for w in d.warning) == 0
    assert np.isfinite(d.qpos).all()


@pytest.mark.parametrize("incline", [0.1, -0.1])
def test_incline_tilts_the_ground_at_run_time(model, incline):
    set_incline(model, incline)
    try:
        d = mujoco.MjData(model)
        mujoco.mj_forward(model, d)
        normal = d.geom("ground").xmat.reshape(3, 3)[:, 2]
        along = d.body("slope").xmat.reshape(3, 3)[:, 0]
        np.testing.assert_allclose(normal, [-np.sin(incline), 0, np.cos(incline)], atol=1e-12)
        assert np.sign(along[2]) == np.sign(incline)  # uphill positive raises +x
    finally:
        set_incline(model, 0.0)


def _toe_forces(impedance: str, depths) -> list[float]:
    """Total normal force on the toes, standing still with the leg springs at rest,
    pressed `depth` m into the ground."""
    from mjbound.robot.model import TOE_RADIUS

    c = cfg.replace(cfg.RunConfig(), {"solver.contact_impedance": impedance})
    m = build_model(c)
    data = mujoco.MjData(m)
    home = m.keyframe("home").qpos.copy()
    home[Layout.of(m).spring] = c.robot.spring_free_length - c.robot.shank_length
    data.qpos[:] = home
    mujoco.mj_kinematics(m, data)
    lowest = min(data.site_xpos[m.site(f"{leg}_toe").id][2] for leg in ("back", "front"))
    out = []
    for depth in depths:
        data.qpos[:] = home
        data.qpos[Layout.of(m).rootz] += TOE_RADIUS - lowest - depth
        data.qvel[:] = 0.0
        mujoco.mj_forward(m, data)
        f, total = np.zeros(6), 0.0
        for i in range(data.ncon):
            mujoco.mj_contactForce(m, data, i, f)
            total += f[0]
        out.append(total)
    return out


def test_contact_force_at_zero_distance_is_the_load_or_nothing():
    """MuJoCo's default impedance (0.9 at zero distance) lets a barely touching toe
    hold what it carries (here the lower links' weight, in a push the spring's force),
    so the force drops to zero within one step as the toe lets go; the continuous
    impedance makes it vanish with the penetration."""
    held, = _toe_forces("mujoco", [1e-6])
    shank_weight = 2 * 2 * cfg.RobotParams().shank_mass * 9.81  # 2 lumped legs of 2
    assert held > 0.5 * shank_weight
    touching, pressed = _toe_forces("continuous", [1e-6, 5e-4])
    assert touching < 0.01 * held
    assert pressed > 10 * touching


def test_the_torque_limits_clamp_servo_and_motor_together():
    """robot.hip_torque_limit / knee_torque_limit are the joints' actuatorfrcrange: a motor
    command past the limit, with the servo on, delivers exactly the limit."""
    c = cfg.replace(cfg.RunConfig(), {"robot.hip_torque_limit": 50.0,
                                      "robot.knee_torque_limit": 100.0})
    m = build_model(c)
    d = mujoco.MjData(m)
    layout = Layout.of(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    d.ctrl[layout.hip_act] = [400.0, -400.0]
    d.ctrl[layout.knee_act] = [-400.0, 400.0]
    d.ctrl[layout.hip_servo] = 1.0
    d.ctrl[layout.knee_servo] = 1.0
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(d.qfrc_actuator[layout.hip_dof], [50.0, -50.0])
    np.testing.assert_allclose(d.qfrc_actuator[layout.knee_dof], [-100.0, 100.0])
    assert build_model(cfg.RunConfig()).jnt_actfrcrange[m.joint("back_hip").id][1] == 150.0


def test_the_lower_links_travel_limit_is_a_config_field():
    """robot.lower_link_min_length is the spring slide's lower range: the shortest the lower
    link gets; the default keeps the MJCF's 0.2 m below the nominal l2."""
    default = build_model(cfg.RunConfig())
    longer = build_model(cfg.replace(cfg.RunConfig(), {"robot.lower_link_min_length": 0.05}))
    l2 = cfg.RunConfig().robot.shank_length
    for leg in ("back", "front"):
        j = default.joint(f"{leg}_spring").id
        assert default.jnt_range[j][0] == pytest.approx(0.125 - l2)
        assert longer.jnt_range[j][0] == pytest.approx(0.05 - l2)
        assert longer.jnt_range[j][1] == default.jnt_range[j][1]


def test_joint_torques_from_a_log_are_what_mujoco_applies(model):
    """Motor commands beyond the control range, servo shares between 0 and 1, and sums
    beyond the joint's limit: each joint's torque is MuJoCo's own qfrc_actuator."""
    from mjbound.robot.model import Layout, joint_torques

    ly = Layout.of(model)
    d = mujoco.MjData(model)
    rng = np.random.default_rng(1)
    rows = []
    for k in range(20):
        mujoco.mj_resetDataKeyframe(model, d, 0)
        d.qpos[ly.hip] += rng.uniform(-0.5, 0.5, 2)
        d.qvel[:] = rng.uniform(-3, 3, model.nv)
        big = 2500 if k % 4 == 0 else 100
        d.ctrl[ly.hip_act] = rng.uniform(-big, big, 2)
        d.ctrl[ly.knee_act] = rng.uniform(-100, 100, 2)
        d.ctrl[np.r_[ly.hip_servo, ly.knee_servo]] = rng.uniform(0, 1, 4)
        mujoco.mj_forward(model, d)
        felt = joint_torques(model, d.qpos[None], d.qvel[None], d.ctrl[None])[0]
        applied = np.stack([d.qfrc_actuator[ly.hip_dof], d.qfrc_actuator[ly.knee_dof]], axis=1)
        rows.append(np.abs(applied).max() >= ly.torque_limit.max() - 1e-9)
        assert np.allclose(felt, applied, rtol=0, atol=1e-9)
    assert any(rows) and not all(rows)  # some sums at the limit, some inside it
