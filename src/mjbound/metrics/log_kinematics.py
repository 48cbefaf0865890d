"""The log's kinematics at every sample (`derive_log`), compiled (numba): each sample's
qpos and qvel written into an MjData and MuJoCo's `mj_kinematics`, `mj_comPos`,
`mj_comVel` and `mj_subtreeVel` called through ctypes (`robot.mujoco_c`), the same
functions on the same data the Python loop calls, so the same bits. From Python each
sample costs four calls, which a 20 s run's 40,000 samples feel.
"""

from __future__ import annotations

import numba


@numba.njit(cache=True, nogil=True)
def replay(kinematics, com_pos, com_vel_of, subtree_vel, m, d, qpos_in, qvel_in, qpos, qvel,
           subtree_com, subtree_linvel, site_xpos, xpos, com, com_vel, sites, bodies):
    """Sample i's whole-robot centre of mass and its velocity (the trunk's subtree),
    site and body positions into com[i], com_vel[i], sites[i] and bodies[i]."""
    for i in range(qpos.shape[0]):
        qpos_in[:] = qpos[i]
        qvel_in[:] = qvel[i]
        kinematics(m, d)
        com_pos(m, d)
        com_vel_of(m, d)
        subtree_vel(m, d)
        com[i] = subtree_com
        com_vel[i] = subtree_linvel
        sites[i] = site_xpos
        bodies[i] = xpos
