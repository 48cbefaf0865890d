"""The energetics replay's physics steps, compiled (numba): every tick of a log from
its recorded state, its physics steps advanced by RK4's stages as `mj_step` advances
them and the powers integrated by the same quadrature (other integrators: `mj_step`
and the trapezoid), as `metrics.energetics` gives the bookkeeping. MuJoCo's
`mj_setState`, `mj_getState`, `mj_forward`, `mj_integratePos` and `mj_step` are called
through ctypes (`robot.mujoco_c`) on the same mjModel and mjData the Python replay
uses, so both give the same bits (tested).

From Python a physics step of the replay costs some sixty calls (four forward passes,
their stage arithmetic and the powers' dot products); a 10 s run's 40,000 steps spent
several times its simulation in them.

The dot products and the toes' depths are summed in index order, here and in the
Python replay (`powers`, `toes_after_step`): numpy's BLAS picks its order by machine.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def dot(a, b):
    s = 0.0
    for i in range(a.shape[0]):
        s += a[i] * b[i]
    return s


@numba.njit(cache=True)
def powers(f_act, f_damp, f_con, qvel, out):
    """The powers (W) of the force classes on the velocities into out (`COLUMNS`'
    order: the actuators' positive and negative part, the dampers, the constraints,
    0 for the external pushes, whose work is counted from the velocity jumps)."""
    pa = dot(f_act, qvel)
    out[0] = 0.0 if 0.0 > pa else pa  # Python's max(pa, 0.0), NaN kept
    out[1] = 0.0 if 0.0 < pa else pa  # min(pa, 0.0)
    out[2] = dot(f_damp, qvel)
    out[3] = dot(f_con, qvel)
    out[4] = 0.0


@numba.njit(cache=True)
def toes_after_step(site_xpos, toes, origin, normal, tangent, radius, dt, min_air, prev,
                    prev2, air, penetration, landing):
    """After a physics step, each toe against the ground plane (origin, normal):
    - its penetration (m; 0 above the plane) folded into penetration[toe] by
      np.maximum's rule (the larger, NaN kept);
    - a landing, where it enters the ground after at least min_air steps out of it:
      its velocity over the step before (in flight: (prev - prev2) / dt) along the
      ground's normal and tangent into landing[toe] (the tick's landing; NaN none).
    prev, prev2 (toes, 3) hold each toe's last two positions, air (toes,) its steps
    out of the ground since its last contact (before its first: a large negative
    number, so that the first is not a landing)."""
    for j in range(toes.shape[0]):
        s = 0.0
        for c in range(3):
            s += (site_xpos[toes[j], c] - origin[c]) * normal[c]
        depth = radius - s
        if depth > 0.0:
            if air[j] >= min_air:
                vn = 0.0
                vt = 0.0
                for c in range(3):
                    v = (prev[j, c] - prev2[j, c]) / dt
                    vn += v * normal[c]
                    vt += v * tangent[c]
                landing[j, 0] = vn
                landing[j, 1] = vt
            air[j] = 0
        else:
            air[j] += 1
        for c in range(3):
            prev2[j, c] = prev[j, c]
            prev[j, c] = site_xpos[toes[j], c]
        if not (depth >= 0.0 or depth != depth):
            depth = 0.0
        if not (penetration[j] >= depth or penetration[j] != penetration[j]):
            penetration[j] = depth


@numba.njit(cache=True, nogil=True)
def replay(set_state, get_state, forward, integrate_pos, step, m, d, states, spec, time_spec,
           recorded_qvel, substeps, dt, rk4, push_threshold, qpos, qvel, qacc, f_act, f_damp,
           f_con, site_xpos, toes, origin, normal, tangent, radius, min_air, joint_dofs, work,
           penetration, landing, prev, prev2, air, peak, squares, pushed, end_qpos,
           end_qvel):
    """Tick k of the log replayed from states[k]: the cumulative works after it into
    work[k + 1, :4], the toes' deepest penetration over its steps into penetration[k +
    1] and a toe's landing in it into landing[k + 1] (`toes_after_step`), the joints'
    torques at each step's start into peak and squares (their running largest |torque|
    and sum of squares), and, where its replayed end is
    `push_threshold` off the recorded velocity (a shove), pushed[k] True with the
    replayed end state in end_qpos[k], end_qvel[k]. Returns the physics steps."""
    n = states.shape[0]
    nq, nv = qpos.shape[0], qvel.shape[0]
    acc = np.zeros(5)
    p = np.zeros(5)
    p0 = np.zeros(5)
    total = np.zeros(5)
    q0 = np.zeros(nq)
    v0 = np.zeros(nv)
    vel = np.zeros(nv)
    qacc_k = np.zeros(nv)
    vel_sum = np.zeros(nv)
    acc_sum = np.zeros(nv)
    half = np.zeros(nv)
    clock = np.zeros(1)
    stage_h = (0.5, 0.5, 1.0)
    stage_w = (2 / 6, 2 / 6, 1 / 6)
    steps = 0
    for k in range(n - 1):
        row = np.ascontiguousarray(states[k])
        set_state(m, d, row.ctypes.data, spec)
        forward(m, d)
        if not rk4:
            powers(f_act, f_damp, f_con, qvel, p0)
        for _ in range(substeps):
            for j in range(joint_dofs.shape[0]):
                tau = f_act[joint_dofs[j]]
                a = abs(tau)
                if not (peak[j] >= a or peak[j] != peak[j]):
                    peak[j] = a
                squares[j] += tau * tau
            steps += 1
            if rk4:
                # the stages of mj_step's RK4 and their powers weighted 1, 2, 2, 1
                q0[:] = qpos
                v0[:] = qvel
                get_state(m, d, clock.ctypes.data, time_spec)
                t0 = clock[0]
                powers(f_act, f_damp, f_con, qvel, p)
                for c in range(5):
                    total[c] = p[c] / 6
                vel_sum[:] = qvel
                acc_sum[:] = qacc
                for s in range(3):
                    h, weight = stage_h[s], stage_w[s]
                    vel[:] = qvel
                    qacc_k[:] = qacc
                    qpos[:] = q0
                    integrate_pos(m, qpos.ctypes.data, vel.ctypes.data, h * dt)
                    hdt = h * dt
                    for i in range(nv):
                        qvel[i] = v0[i] + hdt * qacc_k[i]
                    clock[0] = t0 + h * dt
                    set_state(m, d, clock.ctypes.data, time_spec)
                    forward(m, d)
                    powers(f_act, f_damp, f_con, qvel, p)
                    for c in range(5):
                        total[c] += weight * p[c]
                    w6 = 6 * weight
                    for i in range(nv):
                        vel_sum[i] += w6 * qvel[i]
                        acc_sum[i] += w6 * qacc[i]
                qpos[:] = q0
                for i in range(nv):
                    half[i] = vel_sum[i] / 6
                integrate_pos(m, qpos.ctypes.data, half.ctypes.data, dt)
                dt6 = dt / 6
                for i in range(nv):
                    qvel[i] = v0[i] + dt6 * acc_sum[i]
                clock[0] = t0 + dt
                set_state(m, d, clock.ctypes.data, time_spec)
                for c in range(5):
                    acc[c] += total[c] * dt
                forward(m, d)  # the next step's first stage
            else:  # the other integrators: the trapezoid on each step's ends
                step(m, d)
                forward(m, d)
                powers(f_act, f_damp, f_con, qvel, p)
                for c in range(5):
                    acc[c] += 0.5 * (p0[c] + p[c]) * dt
                    p0[c] = p[c]
            toes_after_step(site_xpos, toes, origin, normal, tangent, radius, dt, min_air,
                            prev, prev2, air, penetration[k + 1], landing[k + 1])
        off = 0.0
        for i in range(nv):
            e = abs(qvel[i] - recorded_qvel[k + 1, i])
            if e != e or off != off:
                off = np.nan
            elif e > off:
                off = e
        if off > push_threshold:
            pushed[k] = True
            end_qpos[k] = qpos
            end_qvel[k] = qvel
        for c in range(4):
            work[k + 1, c] = acc[c]
    return steps
