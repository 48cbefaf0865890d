"""From the recorder's raw samples to the documented log arrays (`LOG_KEYS`): positions
in the ground's frame, joint angles by the paper's names, contact and phase, and what
the toes did at every physics step between samples (`contact_steps`)."""

from __future__ import annotations

import mujoco
import numpy as np

from ..control.phase import phase_code
from ..robot.model import LEGS, Layout
from ..robot.mujoco_c import functions
from .contact_steps import STEP_KEYS, reduce_steps

#: The keys of log.npz, with their shapes and units (n samples, one per control tick).
LOG_KEYS = {
    "time": "(n,) s, simulation time of the sample",
    "com": "(n, 2) m, whole-robot centre of mass along and normal to the ground",
    "com_vel": "(n, 2) m/s, its velocity along and normal to the ground",
    "pitch": "(n,) rad, trunk pitch relative to the ground, nose up positive (paper: theta)",
    "back_hip": "(n,) rad, back hip angle, toe forward positive (paper: theta1)",
    "back_knee": "(n,) rad, back knee flexion (paper: theta2)",
    "front_hip": "(n,) rad, front hip angle, toe forward positive (paper: theta3)",
    "front_knee": "(n,) rad, front knee flexion (paper: theta4)",
    "back_spring_length": "(n,) m, back lower-link length l2",
    "front_spring_length": "(n,) m, front lower-link length l2",
    "leg_angle": "(n, 2) rad, hip-to-toe line from the ground normal, toe ahead positive",
    "toe": "(n, 2, 2) m, toe positions (back, front) along and normal to the ground",
    "touch": "(n, 2) N, raw touch-sensor forces (back, front)",
    "contact": "(n, 2) bool, physical contact (back, front) at the physics step the "
               "sample's touch force is read at: the touch force above gait.touch_on, "
               "until it falls below gait.touch_off, carried over every physics step "
               "(no debounce)",
    "contact_online": "(n, 2) bool, the controller's filtered contact (debounce, dwell), "
                      "as the controller saw it",
    "phase": "(n,) int8, 0 flight, 1 back stance, 2 front stance, 3 double stance, from "
             "contact",
    **STEP_KEYS,
    "leg_mode": "(n, 2) int8, controller's leg mode: 0 swing, 1 stance (torques on), 2 unload",
    "touchdown_angle": "(n, 2) rad, touchdown angle the flight servo aims at",
    "push_end": "(n, 2) int, bit mask of the rules that ended a push at this sample, as the "
                "controller reported them (bit k: mjbound.control.base.PUSH_ENDS[k]; 0 none)",
    "ctrl": "(n, nu) actuator commands held until the next sample (N m; servo switches 0-1)",
    "speed_command": "(n,) m/s, commanded forward speed (NaN without a command)",
    "actuator_names": "(nu,) str, names of the ctrl columns",
    "qpos": "(n, nq) generalised positions (MuJoCo order)",
    "qvel": "(n, nv) generalised velocities",
    "state": "(n, nstate) MuJoCo's mjSTATE_INTEGRATION state at the sample, controls "
             "included: replays any tick exactly (energetics)",
    "controller_memory": "(n, k) what the controller carries across ticks after this "
                         "sample's tick (its memory_names; k = 0 for a controller "
                         "without memory)",
}


def derive_log(model: mujoco.MjModel, raw: dict[str, np.ndarray], *, touch_on: float,
               touch_off: float, compiled: bool = True) -> dict[str, np.ndarray]:
    """The documented log (LOG_KEYS) from the recorder's raw samples of one simulation.

    touch_on, touch_off: N, the phase detector's thresholds (gait.touch_on/off).
    compiled: the samples' kinematics in one compiled loop (`log_kinematics`, the
    same bits) where MuJoCo's C functions are found; False: in Python.
    """
    layout = Layout.of(model)
    data = mujoco.MjData(model)
    n = raw["time"].shape[0]
    trunk = model.body("trunk").id
    toe_sites = [model.site(f"{leg}_toe").id for leg in LEGS]
    thighs = [model.body(f"{leg}_thigh").id for leg in LEGS]
    com = np.zeros((n, 3))
    com_vel = np.zeros((n, 3))
    sites = np.zeros((n, model.nsite, 3))
    bodies = np.zeros((n, model.nbody, 3))
    # MjData's arrays are fixed buffers: their views, and the functions, bound once (a
    # sample's Python work is most of this loop's time)
    qpos_in, qvel_in = data.qpos, data.qvel
    subtree_com, subtree_linvel = data.subtree_com[trunk], data.subtree_linvel[trunk]
    site_xpos, xpos = data.site_xpos, data.xpos
    c_fn = functions() if compiled else None
    if c_fn is not None:
        from .log_kinematics import replay  # numba's import, at first use

        replay(c_fn.mj_kinematics, c_fn.mj_comPos, c_fn.mj_comVel, c_fn.mj_subtreeVel,
               model._address, data._address, qpos_in, qvel_in,
               np.ascontiguousarray(raw["qpos"]), np.ascontiguousarray(raw["qvel"]),
               subtree_com, subtree_linvel, site_xpos, xpos, com, com_vel, sites, bodies)
    else:
        kinematics, com_pos, com_vel_of, subtree_vel = (
            mujoco.mj_kinematics, mujoco.mj_comPos, mujoco.mj_comVel, mujoco.mj_subtreeVel)
        for i, (q, v) in enumerate(zip(raw["qpos"], raw["qvel"])):
            qpos_in[:], qvel_in[:] = q, v
            kinematics(model, data)
            com_pos(model, data)
            com_vel_of(model, data)
            subtree_vel(model, data)
            com[i], com_vel[i] = subtree_com, subtree_linvel
            sites[i], bodies[i] = site_xpos, xpos
    toe, hip = sites[:, toe_sites], bodies[:, thighs]
    # Express in the slope frame: x along the ground, z along its normal.
    slope = model.body("slope").id
    mujoco.mj_kinematics(model, data)
    rot, origin = data.xmat[slope].reshape(3, 3), data.xpos[slope]
    to_ground = lambda p: ((p - origin) @ rot)[..., [0, 2]]  # noqa: E731
    qpos = raw["qpos"]
    steps = reduce_steps(raw["touch_steps"], raw["time"], model.opt.timestep, touch_on,
                         touch_off)
    contact = steps.pop("contact")
    lower0 = -model.site("back_toe").pos[2]  # nominal l2: the toe's offset at zero slide
    out = {
        "time": raw["time"],
        "com": to_ground(com),
        "com_vel": (com_vel @ rot)[:, [0, 2]],
        "pitch": qpos[:, layout.pitch],
        "back_hip": qpos[:, layout.hip[0]], "back_knee": qpos[:, layout.knee[0]],
        "front_hip": qpos[:, layout.hip[1]], "front_knee": qpos[:, layout.knee[1]],
        "back_spring_length": lower0 + qpos[:, layout.spring[0]],
        "front_spring_length": lower0 + qpos[:, layout.spring[1]],
        "toe": to_ground(toe),
        "touch": raw["touch"], "contact": contact, "contact_online": raw["contact"],
        "phase": phase_code(contact),
        **steps,
        "leg_mode": raw["mode"], "touchdown_angle": raw["touchdown_angle"],
        "push_end": raw["push_end"],
        "ctrl": raw["ctrl"],
        "actuator_names": np.array([model.actuator(i).name for i in range(model.nu)]),
        "qpos": qpos, "qvel": raw["qvel"], "state": raw["state"],
        "controller_memory": raw["memory"],
    }
    rel = out["toe"] - to_ground(hip)
    out["leg_angle"] = np.arctan2(rel[..., 0], -rel[..., 1])
    return out
