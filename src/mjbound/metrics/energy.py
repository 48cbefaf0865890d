"""Mechanical energy of logged samples: kinetic, gravitational and spring potential."""

from __future__ import annotations

import copy

import mujoco
import numpy as np


def energy_parts(model: mujoco.MjModel, qpos: np.ndarray,
                 qvel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """((n,) potential, (n,) kinetic) J of each sample; potential is gravitational plus
    spring energy (MuJoCo's mjENBL_ENERGY)."""
    model = copy.copy(model)
    model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_ENERGY
    data = mujoco.MjData(model)
    out = np.zeros((2, qpos.shape[0]))
    for i in range(qpos.shape[0]):
        data.qpos[:], data.qvel[:] = qpos[i], qvel[i]
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_crb(model, data)
        mujoco.mj_energyPos(model, data)
        mujoco.mj_energyVel(model, data)
        out[:, i] = data.energy
    return out[0], out[1]


def mechanical_energy(model: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray) -> np.ndarray:
    """(n,) J: kinetic + gravitational + spring potential energy of each sample."""
    potential, kinetic = energy_parts(model, qpos, qvel)
    return potential + kinetic
