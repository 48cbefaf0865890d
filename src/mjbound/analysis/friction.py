"""The toes' friction at every physics step: how near each toe's contact force lies to
the friction cone's edge, and how fast the toe slides along the ground.

Every tick is replayed from the state the run logged at its start (its commands are
part of that state; MuJoCo is deterministic, so the replay is the run), and each
physics step's contact is read before the step integrates it: the normal force, the
tangential force, and the tangential speed of the toe's contact point. With MuJoCo's
elliptic cone the tangential force is at most μ times the normal one; a toe whose
force sits at that edge is sliding (the soft friction constraint yields), one inside
it grips, up to the pad's slow creep (docs/floor.md).
"""

from __future__ import annotations

import mujoco
import numpy as np

from ..config import RunConfig
from ..robot.model import INTEGRATION_STATE, LEGS, build_model
from ..control.base import STANCE

#: A toe carries its stance from this normal force (N): below it, a grazing touch or a
#: touchdown's first steps, the cone's ratio is noise.
LOADED = 50.0
#: A loaded toe sits at the cone's edge once |F_t| / F_n reaches this share of μ.
AT_EDGE = 0.95


def replay_toe_friction(config: RunConfig, log: dict, model: mujoco.MjModel | None = None
                        ) -> dict[str, np.ndarray]:
    """Each toe's contact at every physics step of a logged run.

    Args:
      config: the run's configuration (as `run` returns it).
      log: its log (`time`, `state`).
      model: the run's model (default: built from config).

    Returns:
      "time": (N,) s, each physics step's time before it integrates (N: the intervals
      between samples times the physics steps per tick); "normal", "tangential": (N, 2) N,
      each toe's contact forces (0: no contact); "slip_speed": (N, 2) m/s, the tangential
      speed of its contact point (0: no contact; a contact MuJoCo keeps within its margin
      carries no force but has a speed).
    """
    model = build_model(config) if model is None else model
    data = mujoco.MjData(model)
    toes = [model.geom(f"{leg}_toe").id for leg in LEGS]
    nstep, states = config.substeps, log["state"]
    n = max(len(states) - 1, 0) * nstep
    out = {"time": np.zeros(n), "normal": np.zeros((n, 2)), "tangential": np.zeros((n, 2)),
           "slip_speed": np.zeros((n, 2))}
    force, velocity = np.zeros(6), np.zeros(6)
    i = 0
    for k in range(len(states) - 1):
        mujoco.mj_setState(model, data, states[k], INTEGRATION_STATE)
        for _ in range(nstep):
            mujoco.mj_forward(model, data)
            out["time"][i] = data.time
            for c in range(data.ncon):
                con = data.contact[c]
                toe = con.geom1 if con.geom1 in toes else con.geom2
                if toe not in toes:
                    continue
                j = toes.index(toe)
                mujoco.mj_contactForce(model, data, c, force)
                mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_GEOM, toe,
                                         velocity, 0)
                point = velocity[3:] + np.cross(velocity[:3], con.pos - data.geom_xpos[toe])
                normal = con.frame[:3]
                out["normal"][i, j] += force[0]
                out["tangential"][i, j] += np.hypot(force[1], force[2])
                out["slip_speed"][i, j] = np.linalg.norm(point - point @ normal * normal)
            mujoco.mj_step(model, data)
            i += 1
    return out


def stance_slides(steps: dict[str, np.ndarray], log: dict, timestep: float
                  ) -> list[list[dict]]:
    """Each leg's stances (by the controller's leg mode), in order: "t" its first
    sample's time (s), "angle" the leg angle there (rad: hip to toe from the ground
    normal, toe ahead positive), "slide" the distance its loaded toe slid (m: slip
    speed × timestep over the steps from that sample to the stance's end carrying at
    least LOADED) and "ended" (False: the run ended in it)."""
    t, mode, angle = log["time"], log["leg_mode"], log["leg_angle"]
    out = []
    for j in range(len(LEGS)):
        stance = mode[:, j] == STANCE
        starts = np.flatnonzero(stance[1:] & ~stance[:-1]) + 1
        ends = np.flatnonzero(~stance[1:] & stance[:-1]) + 1
        loaded = steps["normal"][:, j] >= LOADED
        rows = []
        for s in starts:
            later = ends[ends > s]
            stop = t[later[0]] if len(later) else np.inf
            within = loaded & (steps["time"] >= t[s]) & (steps["time"] < stop)
            rows.append({"t": float(t[s]), "angle": float(angle[s, j]),
                         "slide": float(steps["slip_speed"][within, j].sum() * timestep),
                         "ended": bool(len(later))})
        out.append(rows)
    return out


def friction_summary(steps: dict[str, np.ndarray], log: dict, friction: float,
                     timestep: float, t_from: float = 0.0) -> dict[str, dict]:
    """Per leg ("back", "front"), over the steps and the stances that begin from t_from:

    "loaded_steps": physics steps carrying at least LOADED; "share_at_edge": of them,
    the share whose |F_t| / F_n reaches AT_EDGE × μ (friction); "median_slip_mps":
    their median sliding speed; "stances": the stances that end; "slide_per_stance_m":
    the median distance a loaded toe slid in one of them; "touchdown_angle_rad": the
    median and largest leg angle at their first samples (`stance_slides`).
    """
    keep = steps["time"] >= t_from
    out = {}
    for j, (leg, stances) in enumerate(zip(LEGS, stance_slides(steps, log, timestep))):
        fn, ft = steps["normal"][keep, j], steps["tangential"][keep, j]
        loaded = fn >= LOADED
        ratio = ft[loaded] / fn[loaded]
        done = [s for s in stances if s["ended"] and s["t"] >= t_from]
        angles = np.array([s["angle"] for s in done])
        out[leg] = {
            "loaded_steps": int(loaded.sum()),
            "share_at_edge": float(np.mean(ratio >= AT_EDGE * friction)) if ratio.size
            else None,
            "median_slip_mps": (float(np.median(steps["slip_speed"][keep, j][loaded]))
                                if loaded.any() else None),
            "stances": len(done),
            "slide_per_stance_m": (float(np.median([s["slide"] for s in done]))
                                   if done else None),
            "touchdown_angle_rad": ({"median": float(np.median(angles)),
                                     "max": float(angles.max())} if done else None),
        }
    return out
