"""Energy bookkeeping of a run, by exact replay of its log.

Every tick of a log holds MuJoCo's full integration state (log key `state`, controls
included), so each tick's physics steps can be replayed bit for bit. The replay
evaluates, over every physics step, the power of each generalised force
class on the velocities — actuators (motors and leg servos), the spring dampers
(`qfrc_damper`), and the constraints (`qfrc_constraint`: toe impacts, sliding
friction, soft-contact dissipation, joint limits) — and integrates it over each step
with the integrator's own quadrature (RK4: the powers at its four stage states,
weighted 1, 2, 2, 1; the others: the trapezoid on the step's ends). The springs
and gravity are conservative: they are in the mechanical energy E (kinetic +
gravitational + spring), so

    E(end) - E(start) = W_actuators + W_dampers + W_constraints   (+ integration error)

and `energy_balance_error` is that residual over the positive actuator work. The cost
of transport is positive actuator work over weight times distance.

The same replay measures the toes' deepest penetration into the ground at every
physics step (`max_toe_penetration_m`): a landing's peak lasts about a millisecond,
between two logged samples; and each joint's actuator torque (motor and servo
together, `qfrc_actuator`) at the start of every physics step, whose largest magnitude
and RMS over the run are `joint_torque_peak_nm` and `joint_torque_rms_nm`.

The replay also finds each toe's landings, the steps where it enters the ground after
20 ms or more out of it (its first contact, the start's, aside), and their velocity
over the step before the touch: `toe_touchdown_speed_mps` and
`toe_touchdown_normal_speed_mps`, the medians per toe.

The physics steps run compiled (`energetics_replay`) where MuJoCo's C functions are
found, and in Python through the bindings elsewhere: the same arithmetic, the same bits.
"""

from __future__ import annotations

import mujoco
import numpy as np

from ..errors import UsageError
from ..robot.model import INTEGRATION_STATE, LEGS, TOE_RADIUS, Layout
from ..robot.mujoco_c import functions
from .energy import energy_parts, mechanical_energy

#: m/s or rad/s: a replayed tick that ends this far from the recorded velocity was
#: pushed (scenario.push_*); the replay's own RK4 stays within rounding of mj_step's.
PUSH_THRESHOLD = 1e-6
_TIME = int(mujoco.mjtState.mjSTATE_TIME)
#: s: a toe that enters the ground after this long out of it lands (a touchdown); a
#: bounce, back within a few milliseconds, does not
MIN_AIR = 0.02
#: a toe's steps out of the ground before its first contact: never MIN_AIR's
NO_CONTACT_YET = -(2 ** 62)
#: Per-sample cumulative energy columns (J), from the first sample.
COLUMNS = ("actuator_positive", "actuator_negative", "damper", "constraint", "external")
#: Summary keys (None when a run's energetics were not computed).
SUMMARY_KEYS = ("cost_of_transport", "energy_balance_error", "actuator_positive_work_j",
                "actuator_negative_work_j", "damper_loss_j", "contact_loss_j",
                "push_work_j", "mechanical_energy_change_j", "max_toe_penetration_m",
                "joint_torque_peak_nm", "joint_torque_rms_nm", "toe_touchdown_speed_mps",
                "toe_touchdown_normal_speed_mps", "toe_touchdowns")
#: The joints of the torque figures, in their order.
JOINTS = ("back_hip", "front_hip", "back_knee", "front_knee")
#: strides.csv columns (empty when not computed).
STRIDE_KEYS = ("spring_stored_j", "spring_returned_j", "damper_loss_j", "contact_loss_j",
               "actuator_positive_work_j", "actuator_negative_work_j", "cost_of_transport")


def replay(model: mujoco.MjModel, log: dict[str, np.ndarray], substeps: int, *,
           compiled: bool = True) -> dict:
    """Cumulative works (J) at every sample, and the energies, by replaying the log.

    Returns {"work": {column: (n,)}, "kinetic", "gravity", "spring", "energy": (n,),
    "penetration": (n, 2) m, each toe's deepest penetration over the physics steps
    from the sample before (0 when above the ground), "landing": (n, 2, 2) m/s, a toe
    that landed in the interval before the sample (entered the ground after `MIN_AIR`
    out of it, since its first contact): its velocity along the ground's normal and
    along the ground over the physics step before it touched (NaN: none),
    "torque_peak", "torque_rms": (4,) N m, each joint's (`JOINTS`) over the physics
    steps' starts}.
    compiled: the physics steps in one compiled loop (`energetics_replay`, the same
    bits) where MuJoCo's C functions are found; False: in Python.
    """
    data = mujoco.MjData(model)
    n = len(log["time"])
    work = np.zeros((n, len(COLUMNS)))
    toes = np.array([model.site(f"{leg}_toe").id for leg in LEGS])
    slope = model.body("slope").id
    penetration = np.zeros((n, 2))
    layout = Layout.of(model)
    joint_dofs = np.r_[layout.hip_dof, layout.knee_dof]
    peak, squares = np.zeros(len(joint_dofs)), np.zeros(len(joint_dofs))
    states = np.ascontiguousarray(log["state"])
    width = mujoco.mj_stateSize(model, INTEGRATION_STATE)
    if states.ndim != 2 or states.shape[1] != width or log["qvel"].shape[1:] != (model.nv,):
        # the compiled replay reads each row as the model's integration state
        raise UsageError(f"the log's states are {states.shape[1:]} wide and its qvel "
                         f"{log['qvel'].shape[1:]}; this model's are ({width},) and "
                         f"({model.nv},): a log of another model")
    mujoco.mj_setState(model, data, states[0], INTEGRATION_STATE)
    mujoco.mj_forward(model, data)
    # the slope body is static: its frame is the same at every step
    normal, origin = data.xmat[slope].reshape(3, 3)[:, 2].copy(), data.xpos[slope].copy()
    tangent = data.xmat[slope].reshape(3, 3)[:, 0].copy()
    landing = np.full((n, 2, 2), np.nan)
    # each toe's last two positions and its steps out of the ground since its last
    # contact, carried over steps; none before its first contact (the start's drop, or
    # a toe on the ground at t = 0, is not a landing)
    prev = data.site_xpos[toes].copy()
    prev2, air = prev.copy(), np.full(2, NO_CONTACT_YET, np.int64)
    min_air = int(round(MIN_AIR / model.opt.timestep))
    rk4 = model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    pushed = np.zeros(n, dtype=bool)
    end_qpos, end_qvel = np.zeros((n, model.nq)), np.zeros((n, model.nv))
    recorded_qvel = np.ascontiguousarray(log["qvel"])
    c_fn = functions() if compiled else None
    if c_fn is not None:
        from .energetics_replay import replay as replay_compiled  # numba's, at first use

        steps = replay_compiled(
            c_fn.mj_setState, c_fn.mj_getState, c_fn.mj_forward, c_fn.mj_integratePos,
            c_fn.mj_step, model._address, data._address, states, int(INTEGRATION_STATE),
            _TIME, recorded_qvel, substeps, model.opt.timestep, rk4, PUSH_THRESHOLD,
            data.qpos, data.qvel, data.qacc, data.qfrc_actuator, data.qfrc_damper,
            data.qfrc_constraint, data.site_xpos, toes, origin, normal, tangent, TOE_RADIUS,
            min_air, joint_dofs, work, penetration, landing, prev, prev2, air, peak, squares,
            pushed, end_qpos, end_qvel)
    else:
        steps = _replay_python(model, data, states, recorded_qvel, substeps, rk4, toes,
                               origin, normal, tangent, min_air, joint_dofs, work,
                               penetration, landing, prev, prev2, air, peak, squares,
                               pushed, end_qpos, end_qvel)
    # A push (scenario.push_*) changed the velocity between ticks: its work is the
    # jump in kinetic energy from the replayed state to the recorded one.
    jumps = np.zeros(n)
    for k in np.flatnonzero(pushed):
        jumps[k + 1] = (_kinetic(model, log["qpos"][k + 1], log["qvel"][k + 1])
                        - _kinetic(model, end_qpos[k], end_qvel[k]))
    work[:, 4] = np.cumsum(jumps)  # in tick order, as the works accumulate
    energies = _energies(model, log)
    return {"work": {c: work[:, i] for i, c in enumerate(COLUMNS)}, **energies,
            "penetration": penetration, "landing": landing, "torque_peak": peak,
            "torque_rms": np.sqrt(squares / max(steps, 1))}


def _replay_python(model, data, states, recorded_qvel, substeps, rk4, toes, origin, normal,
                   tangent, min_air, joint_dofs, work, penetration, landing, prev, prev2, air,
                   peak, squares, pushed, end_qpos, end_qvel) -> int:
    """`energetics_replay.replay` in Python, through the bindings (`replay`'s
    compiled=False, and where MuJoCo's C functions are not found): the same steps, in
    the same order."""
    from .energetics_replay import powers, toes_after_step  # numba's, at first use

    n = states.shape[0]
    acc = np.zeros(len(COLUMNS))
    dt = model.opt.timestep
    steps = 0
    # MjData's arrays as views made once: the per-step code reads them some 40 times
    qpos, qvel, qacc = data.qpos, data.qvel, data.qacc
    f_act, f_damp, f_con = data.qfrc_actuator, data.qfrc_damper, data.qfrc_constraint
    site_xpos = data.site_xpos
    out = np.zeros(len(COLUMNS))

    def power() -> np.ndarray:
        powers(f_act, f_damp, f_con, qvel, out)
        return out.copy()

    q0, v0 = np.zeros(model.nq), np.zeros(model.nv)
    vel, qacc_k = np.zeros(model.nv), np.zeros(model.nv)
    vel_sum, acc_sum = np.zeros(model.nv), np.zeros(model.nv)

    def rk4_step() -> np.ndarray:
        """Work over one physics step by RK4's own quadrature, and the step: the powers
        at its four stage states weighted 1, 2, 2, 1 (sixths), and the state advanced
        by the same stages, as mj_step's RK4 does. A contact whose force rises and
        falls within a few steps (a landing on a hard floor) is then integrated as the
        integrator integrated it; a trapezoid on the step's ends would miss a part.
        The stage-1 forward pass is the caller's (at the step's start)."""
        q0[:], v0[:], t0 = qpos, qvel, data.time
        total = power() / 6
        vel_sum[:], acc_sum[:] = qvel, qacc
        for h, weight in ((0.5, 2 / 6), (0.5, 2 / 6), (1.0, 1 / 6)):
            vel[:], qacc_k[:] = qvel, qacc
            qpos[:] = q0
            mujoco.mj_integratePos(model, qpos, vel, h * dt)
            qvel[:] = v0 + h * dt * qacc_k
            data.time = t0 + h * dt
            mujoco.mj_forward(model, data)
            total += weight * power()
            vel_sum[:] += 6 * weight * qvel
            acc_sum[:] += 6 * weight * qacc
        qpos[:] = q0
        mujoco.mj_integratePos(model, qpos, vel_sum / 6, dt)
        qvel[:] = v0 + dt / 6 * acc_sum
        data.time = t0 + dt
        return total * dt

    for k in range(n - 1):
        # Each tick from its recorded state, its controls held over its steps.
        mujoco.mj_setState(model, data, states[k], INTEGRATION_STATE)
        mujoco.mj_forward(model, data)
        p0 = None if rk4 else power()
        for _ in range(substeps):
            tau = f_act[joint_dofs]  # at the step's start: mj_forward's
            np.maximum(peak, np.abs(tau), out=peak)
            squares += tau * tau
            steps += 1
            if rk4:
                acc += rk4_step()
                mujoco.mj_forward(model, data)  # the next step's first stage
            else:  # the other integrators: the trapezoid on each step's ends
                mujoco.mj_step(model, data)
                mujoco.mj_forward(model, data)
                p1 = power()
                acc += 0.5 * (p0 + p1) * dt
                p0 = p1
            toes_after_step(site_xpos, toes, origin, normal, tangent, TOE_RADIUS, dt,
                            min_air, prev, prev2, air, penetration[k + 1], landing[k + 1])
        if np.abs(qvel - recorded_qvel[k + 1]).max() > PUSH_THRESHOLD:
            pushed[k] = True
            end_qpos[k], end_qvel[k] = qpos, qvel
        work[k + 1, :4] = acc[:4]
    return steps


def touchdowns(landing: np.ndarray) -> dict:
    """Per toe (`LEGS`): the median speed of its landings (the toe's speed over the
    physics step before it touched), the median of its speed into the ground (None for
    a toe that never landed), and how many landings (`replay`'s "landing")."""
    speed, normal, count = {}, {}, {}
    for j, leg in enumerate(LEGS):
        v = landing[:, j][~np.isnan(landing[:, j, 0])]
        count[leg] = int(len(v))
        speed[leg] = float(np.median(np.hypot(v[:, 0], v[:, 1]))) if len(v) else None
        normal[leg] = float(np.median(-v[:, 0])) if len(v) else None
    return {"toe_touchdown_speed_mps": speed, "toe_touchdown_normal_speed_mps": normal,
            "toe_touchdowns": count}


def _kinetic(model: mujoco.MjModel, qpos: np.ndarray, qvel: np.ndarray) -> float:
    """Mechanical energy of one state (J); differences at equal qpos are kinetic."""
    return float(mechanical_energy(model, np.asarray(qpos)[None], np.asarray(qvel)[None])[0])


def _energies(model: mujoco.MjModel, log: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Kinetic, gravitational and spring energy (J) at every sample."""
    layout = Layout.of(model)
    potential, kinetic = energy_parts(model, log["qpos"], log["qvel"])
    k_spring = np.array([model.jnt_stiffness[model.joint(f"{leg}_spring").id] for leg in LEGS])
    ref = model.qpos_spring[layout.spring]
    spring = 0.5 * ((log["qpos"][:, layout.spring] - ref) ** 2) @ k_spring
    return {"kinetic": kinetic, "gravity": potential - spring, "spring": spring,
            "energy": kinetic + potential}


def summarize(model: mujoco.MjModel, log: dict[str, np.ndarray], rows: list[dict],
              substeps: int) -> tuple[dict, list[dict]]:
    """Run energetics (summary keys) and per-stride energetics (strides.csv columns)."""
    r = replay(model, log, substeps)
    w, e = r["work"], r["energy"]
    total = {c: float(w[c][-1]) for c in COLUMNS}
    d_energy = float(e[-1] - e[0])
    residual = d_energy - sum(total.values())
    weight = float(sum(model.body_mass)) * float(np.linalg.norm(model.opt.gravity))
    distance = float(log["com"][-1, 0] - log["com"][0, 0])
    positive = total["actuator_positive"]
    summary = {
        "cost_of_transport": positive / (weight * distance) if distance > 0 else None,
        "energy_balance_error": abs(residual) / positive if positive > 0 else None,
        "actuator_positive_work_j": positive,
        "actuator_negative_work_j": total["actuator_negative"],
        "damper_loss_j": -total["damper"],
        "contact_loss_j": -total["constraint"],
        "push_work_j": total["external"],
        "mechanical_energy_change_j": d_energy,
        "max_toe_penetration_m": float(r["penetration"].max()),
        "joint_torque_peak_nm": {j: float(v) for j, v in zip(JOINTS, r["torque_peak"])},
        "joint_torque_rms_nm": {j: float(v) for j, v in zip(JOINTS, r["torque_rms"])},
        **touchdowns(r["landing"]),
    }
    t = log["time"]
    spring = r["spring"]
    strides = []
    for row in rows:
        i0, i1 = np.searchsorted(t, [row["t_start"], row["t_end"]])
        ds = np.diff(spring[i0:i1 + 1])
        dist = row["distance_m"]
        pos = float(w["actuator_positive"][i1] - w["actuator_positive"][i0])
        strides.append({
            "spring_stored_j": float(ds[ds > 0].sum()),
            "spring_returned_j": float(-ds[ds < 0].sum()),
            "damper_loss_j": float(-(w["damper"][i1] - w["damper"][i0])),
            "contact_loss_j": float(-(w["constraint"][i1] - w["constraint"][i0])),
            "actuator_positive_work_j": pos,
            "actuator_negative_work_j": float(w["actuator_negative"][i1]
                                              - w["actuator_negative"][i0]),
            "cost_of_transport": pos / (weight * dist) if dist > 0 else float("nan"),
        })
    return summary, strides
