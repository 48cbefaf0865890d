"""Load the MJCF model, apply a configuration to it, and name its parts.

The XML holds Table 2's defaults; `build_model` rewrites every Table 2 value from a
`RobotParams` through `MjSpec`, so that no parameter change needs an XML edit. The
incline is a run-time model field (the static body "slope" carries the ground and the
robot), so one compiled model serves every slope.
"""

from __future__ import annotations

import importlib.resources
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from ..config import RobotParams, RunConfig, SolverOptions

MODEL_NAME = "quadruped_sagittal.xml"
LEGS = ("back", "front")  # index 0 and 1 of every per-leg array
TOE_RADIUS = 0.015  # m, radius of the toe sphere in the XML (class "foot")
GRAVITY = 9.81  # m/s^2, MuJoCo's default, which the MJCF keeps
#: The state recorded per tick (log key "state"): everything mj_step reads, so that any
#: tick can be replayed exactly (metrics.energetics).
INTEGRATION_STATE = mujoco.mjtState.mjSTATE_INTEGRATION
_INTEGRATORS = {"euler": mujoco.mjtIntegrator.mjINT_EULER,
                "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
                "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
                "rk4": mujoco.mjtIntegrator.mjINT_RK4}


def model_path() -> Path:
    """The MJCF file: inside the installed package, or the checkout's models/ folder."""
    packaged = importlib.resources.files(__package__) / MODEL_NAME
    if packaged.is_file():
        return Path(str(packaged))
    checkout = Path(__file__).resolve().parents[3] / "models" / MODEL_NAME
    if checkout.is_file():
        return checkout
    raise FileNotFoundError(f"{MODEL_NAME} is neither in the mjbound package nor in {checkout.parent}")


def apply_robot(spec: mujoco.MjSpec, robot: RobotParams) -> None:
    """Write every Table 2 value (and our free length, travel and torque limits) into
    the spec."""
    n = robot.legs_per_lumped_leg
    l1, l2, half = robot.thigh_length, robot.shank_length, robot.hip_spacing / 2
    trunk = spec.body("trunk")
    trunk.mass = robot.body_mass
    # Roll and yaw inertias do not act in the plane; keep them valid for any pitch inertia.
    trunk.inertia = [0.16, robot.body_inertia, robot.body_inertia + 0.15]
    trunk.pos = [0.0, 0.0, l1 + l2 + TOE_RADIUS]
    for leg, sign in (("back", -1.0), ("front", 1.0)):
        thigh = spec.body(f"{leg}_thigh")
        thigh.pos = [sign * half, 0.0, 0.0]
        thigh.mass = n * robot.thigh_mass
        thigh.ipos = [0.0, 0.0, -l1 / 2]
        i1 = n * robot.thigh_inertia
        thigh.inertia = [i1, i1, 0.1 * i1]
        spec.geom(f"{leg}_thigh_visual").fromto = [0, 0, 0, 0, 0, -l1]
        shank = spec.body(f"{leg}_shank")
        shank.pos = [0.0, 0.0, -l1]
        shank.mass = n * robot.shank_mass
        shank.ipos = [0.0, 0.0, -l2]  # the lower link's mass sits at the toe (paper)
        i2 = n * robot.shank_inertia
        shank.inertia = [i2, i2, 0.1 * i2]
        spec.geom(f"{leg}_shank_visual").fromto = [0, 0, 0, 0, 0, -l2]
        spec.geom(f"{leg}_toe").pos = [0.0, 0.0, -l2]
        spec.geom(f"{leg}_toe").friction = [robot.friction, 0.005, 0.0001]
        spec.site(f"{leg}_toe").pos = [0.0, 0.0, -l2]
        spec.joint(f"{leg}_hip").actfrcrange = [-robot.hip_torque_limit, robot.hip_torque_limit]
        spec.joint(f"{leg}_knee").actfrcrange = [-robot.knee_torque_limit,
                                                 robot.knee_torque_limit]
        spring = spec.joint(f"{leg}_spring")
        spring.stiffness = [robot.spring_k, 0.0, 0.0]
        spring.damping = [robot.spring_damping, 0.0, 0.0]
        # The slide's zero is the nominal l2; the spring is at rest at l0.
        spring.springref = robot.spring_free_length - l2
        spring.range = [robot.lower_link_min_length - l2, spring.range[1]]
    spec.geom("ground").friction = [robot.friction, 0.005, 0.0001]


#: The geoms that carry the floor's solref: the robot's collision geoms outrank the
#: ground (`priority` in the MJCF), so a contact with the ground takes the robot geom's
#: solref and solimp unmixed (a toe's: the floor; the trunk's: MuJoCo's default).
FLOOR_GEOMS = ("back_toe", "front_toe")


#: MuJoCo's default solimp: impedance 0.9 at zero distance, rising to 0.95 over 1 mm.
MUJOCO_SOLIMP = (0.9, 0.95, 0.001, 0.5, 2.0)


def solimp(impedance: str, width: float) -> list[float]:
    """A solimp, (d at zero distance, d at full width, width, midpoint, power).

    continuous: starting at MuJoCo's smallest impedance, a constraint's force grows from
    zero with penetration, as a compliant foot pad's does, so that neither a landing nor
    a lift-off switches a finite force on or off between two physics steps (MuJoCo's
    0.9 at zero distance lets a barely touching toe hold its whole load, and the toe
    chatters on and off at the step's own scale)."""
    if impedance == "continuous":
        return [mujoco.mjMINIMP, 0.95, width, 0.5, 2.0]
    return list(MUJOCO_SOLIMP)


def apply_solver(model: mujoco.MjModel, solver: SolverOptions) -> None:
    model.opt.timestep = solver.timestep
    model.opt.integrator = _INTEGRATORS[solver.integrator]
    model.opt.impratio = solver.impratio
    # the toe-ground contact takes the toes' solref whole (the toes outrank the ground)
    for name in FLOOR_GEOMS:
        model.geom(name).solref[:] = (solver.floor_timeconst, solver.floor_dampratio)
    model.geom_solimp[:] = solimp(solver.contact_impedance, solver.contact_width)
    limits = solver.limit_impedance
    model.jnt_solimp[:] = solimp(solver.contact_impedance if limits == "contact" else limits,
                                 solver.contact_width)


def slope_quat(incline: float) -> np.ndarray:
    """Quaternion of the slope frame: uphill (positive incline) raises +x."""
    return np.array([np.cos(incline / 2), 0.0, -np.sin(incline / 2), 0.0])


def set_incline(model: mujoco.MjModel, incline: float) -> None:
    """Tilt the ground (and with it the planar root and side camera) by incline rad."""
    model.body("slope").quat = slope_quat(incline)


def build_model(config: RunConfig) -> mujoco.MjModel:
    """Compile the model with the config's robot, solver, servo gains and incline."""
    spec = mujoco.MjSpec.from_file(str(model_path()))
    apply_robot(spec, config.robot)
    model = spec.compile()
    apply_solver(model, config.solver)
    set_servo_gains(model, config)
    set_incline(model, config.scenario.incline)
    return model


def servo_inertia(model: mujoco.MjModel, config: RunConfig) -> np.ndarray:
    """(2, 2) kg m^2: effective inertia [leg, (hip, knee)] each joint sees in flight.

    A joint's effective inertia in the floating robot is 1 / (M^-1)_ii at the
    touchdown posture: the trunk and the other joints give way, so it is far below
    the leg's own inertia about the hip (0.09 against 0.82 kg m^2 for Table 2).
    """
    layout = Layout.of(model)
    data = mujoco.MjData(model)
    data.qpos[:] = model.keyframe("home").qpos
    data.qpos[layout.knee] = [config.gait.back_touchdown_knee, config.gait.front_touchdown_knee]
    data.qpos[layout.spring] = config.robot.spring_free_length - config.robot.shank_length
    mujoco.mj_forward(model, data)
    minv = np.zeros((model.nv, model.nv))
    mujoco.mj_solveM(model, data, minv, np.eye(model.nv))
    diag = np.diag(minv)
    return 1.0 / np.stack([diag[layout.hip_dof], diag[layout.knee_dof]], axis=1)


def set_servo_gains(model: mujoco.MjModel, config: RunConfig) -> None:
    """Write the flight servo's kp = J w^2 and kd = 2 z J w into the servo actuators.

    J is each joint's effective inertia (`servo_inertia`), w the servo's natural
    frequency and z its damping ratio, so every joint responds alike.
    """
    layout = Layout.of(model)
    inertia = servo_inertia(model, config)
    w = 2 * np.pi * config.gait.servo_frequency
    z = config.gait.servo_damping_ratio
    for joint, ids in ((0, layout.hip_servo), (1, layout.knee_servo)):
        model.actuator_gainprm[ids, 1] = -inertia[:, joint] * w ** 2
        model.actuator_gainprm[ids, 2] = -2 * z * inertia[:, joint] * w


def servo_damping_per_stiffness(config: RunConfig) -> float:
    """The servo's kd / kp (s) = 2 z / w, alike for every joint (`set_servo_gains`)."""
    return 2 * config.gait.servo_damping_ratio / (2 * np.pi * config.gait.servo_frequency)


def servo_gains(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray]:
    """(kp, kd), each (2, 2) [leg, (hip, knee)], as the model's servo actuators hold them."""
    layout = Layout.of(model)
    ids = np.stack([layout.hip_servo, layout.knee_servo], axis=1)
    return -model.actuator_gainprm[ids, 1], -model.actuator_gainprm[ids, 2]


def joint_torques(model: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray,
                  ctrl: np.ndarray) -> np.ndarray:
    """(n, 2, 2) N m [sample, leg, (hip, knee)]: the torque each joint feels from its two
    actuators, the motor's command less the servo's share of its spring-damper, within
    the joint's actuator force range, as MuJoCo applies them (qpos (n, nq), qvel (n, nv),
    ctrl (n, nu), a log's samples)."""
    ly = Layout.of(model)
    kp, kd = servo_gains(model)
    out = np.empty((len(ctrl), 2, 2))
    for j, (act, servo, q, v) in enumerate(((ly.hip_act, ly.hip_servo, ly.hip, ly.hip_dof),
                                            (ly.knee_act, ly.knee_servo, ly.knee, ly.knee_dof))):
        motor = np.clip(ctrl[:, act], -ly.motor_range[:, j], ly.motor_range[:, j])
        spring = kp[:, j] * qpos[:, q] + kd[:, j] * qvel[:, v]
        felt = motor - np.clip(ctrl[:, servo], 0.0, 1.0) * spring
        out[:, :, j] = np.clip(felt, -ly.torque_limit[:, j], ly.torque_limit[:, j])
    return out


@dataclass(frozen=True)
class Layout:
    """Addresses of the named joints, actuators and sensors, read once from a model.

    Per-leg index arrays have shape (2,): back then front (`LEGS`).
    """

    rootx: int
    rootz: int
    pitch: int
    hip: np.ndarray
    knee: np.ndarray
    spring: np.ndarray
    rootx_dof: int
    rootz_dof: int
    pitch_dof: int
    hip_dof: np.ndarray
    knee_dof: np.ndarray
    spring_dof: np.ndarray
    hip_act: np.ndarray
    knee_act: np.ndarray
    hip_servo: np.ndarray
    knee_servo: np.ndarray
    touch: np.ndarray
    nu: int
    trunk_height0: float  # m, trunk height above the ground at rootz = 0
    torque_limit: np.ndarray  # (2, 2) N m, [leg, (hip, knee)] motor torque limit
    motor_range: np.ndarray  # (2, 2) N m, [leg, (hip, knee)] the motor channel's ctrlrange

    @classmethod
    def of(cls, model: mujoco.MjModel) -> "Layout":
        def qadr(name):
            return int(model.joint(name).qposadr[0])

        def dadr(name):
            return int(model.joint(name).dofadr[0])

        def qid(name):
            return model.joint(name).id

        def per_leg(fn, part):
            return np.array([fn(f"{leg}_{part}") for leg in LEGS])

        def act(name):
            return model.actuator(name).id

        return cls(
            rootx=qadr("rootx"), rootz=qadr("rootz"), pitch=qadr("rooty"),
            hip=per_leg(qadr, "hip"), knee=per_leg(qadr, "knee"), spring=per_leg(qadr, "spring"),
            rootx_dof=dadr("rootx"), rootz_dof=dadr("rootz"), pitch_dof=dadr("rooty"),
            hip_dof=per_leg(dadr, "hip"), knee_dof=per_leg(dadr, "knee"),
            spring_dof=per_leg(dadr, "spring"),
            hip_act=per_leg(act, "hip"),
            knee_act=per_leg(act, "knee"),
            hip_servo=per_leg(act, "hip_servo"),
            knee_servo=per_leg(act, "knee_servo"),
            touch=per_leg(lambda n: int(model.sensor(n).adr[0]), "touch"),
            nu=model.nu,
            trunk_height0=float(model.body("trunk").pos[2]),
            torque_limit=np.stack([model.jnt_actfrcrange[per_leg(qid, "hip"), 1],
                                   model.jnt_actfrcrange[per_leg(qid, "knee"), 1]], axis=1),
            motor_range=np.stack([model.actuator_ctrlrange[per_leg(act, "hip"), 1],
                                  model.actuator_ctrlrange[per_leg(act, "knee"), 1]], axis=1),
        )


def leg_offset(knee, thigh, lower):
    """Angle gamma (rad) of the hip-to-toe line from the thigh, for a knee flexion."""
    return np.arctan2(lower * np.sin(knee), thigh + lower * np.cos(knee))


def leg_reach(knee, thigh, lower):
    """Hip-to-toe distance (m) for a knee flexion and a lower-link length."""
    return np.sqrt(thigh ** 2 + lower ** 2 + 2 * thigh * lower * np.cos(knee))


def initial_state(model: mujoco.MjModel, config: RunConfig) -> tuple[np.ndarray, np.ndarray]:
    """(qpos, qvel) at t = 0: Table 1's home pose (or the scenario's knee flexion),
    dropped and launched by the scenario."""
    key = model.keyframe("home")
    qpos = key.qpos.copy()
    qvel = np.zeros(model.nv)
    layout = Layout.of(model)
    knee = config.scenario.initial_knee
    if knee > 0:
        # legs vertical below their hips, springs free: the toes' lowest point on the ground
        r = config.robot
        reach = leg_reach(knee, r.thigh_length, r.spring_free_length)
        qpos[layout.knee] = knee
        qpos[layout.hip] = -leg_offset(knee, r.thigh_length, r.spring_free_length)
        qpos[layout.spring] = r.spring_free_length - r.shank_length
        qpos[layout.rootz] = reach + TOE_RADIUS - layout.trunk_height0
    qpos[layout.rootz] += config.scenario.initial_height
    qvel[layout.rootx_dof] = config.scenario.initial_speed
    qvel[layout.pitch_dof] = config.scenario.initial_pitch_rate
    return qpos, qvel
