"""Whether the toe's contact is resolved by the physics step: one run's control ticks
replayed at a step and at its halves, the toes' touch force and height read at every
physics step, and each stance reduced to its contact episodes, its touchdown's peak
force and its deepest penetration.

Every tick is replayed from the state the run logged at its start with the commands
it logged (MuJoCo is deterministic: at the run's own step the replay is the run), so
every step sees the same touchdowns; a finer step only resolves each tick's physics
more finely. A contact that converges gives each stance the same episodes and each
touchdown the same peak force whatever the step.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ..config import RunConfig
from ..robot.model import INTEGRATION_STATE, LEGS, TOE_RADIUS, build_model
from ..sim.loop import simulate_one

#: The foot pad, the default (docs/analysis/foot_pad.json): the toe's impedance rises from zero
#: over 2 mm of penetration, and a critically damped 0.5 ms floor stops it beyond; the
#: joint limits keep MuJoCo's impedance (the pad is the foot's, not the joints').
FOOT_PAD = {"solver.contact_impedance": "continuous", "solver.contact_width": 0.002,
            "solver.floor_timeconst": 0.0005, "solver.floor_dampratio": 1.0,
            "solver.limit_impedance": "mujoco"}
#: The hard floor (docs/analysis/hard_floor.json): MuJoCo's impedance at zero distance,
#: at which the toe chatters at the step's scale.
HARD_FLOOR = {"solver.contact_impedance": "mujoco", "solver.limit_impedance": "contact",
              "solver.contact_width": 0.001, "solver.floor_timeconst": 0.0007,
              "solver.floor_dampratio": 1.0}
#: Contact episodes closer than this (s) belong to one stance.
MERGE_GAP = 0.015
#: The touchdown: the stance's first this many seconds (its impact).
IMPACT_WINDOW = 0.02
#: The steps of the measurement, as fractions of the run's own step.
REFINEMENTS = (1, 2, 4)


@dataclass
class StepTrace:
    """The toes at every physics step of a replay: (n, 2) [step, leg] touch force (N)
    and lowest point's height above the ground (m, negative: penetration)."""

    timestep: float
    force: np.ndarray
    height: np.ndarray


def replay(config: RunConfig, log: dict[str, np.ndarray], timestep: float) -> StepTrace:
    """Replay every tick of a run's log at `timestep` (a whole fraction of the control
    period), reading the toes after each physics step."""
    model = build_model(config)
    model.opt.timestep = timestep
    data = mujoco.MjData(model)
    substeps = int(round(config.solver.control_period / timestep))
    touch = [int(model.sensor(f"{leg}_touch").adr[0]) for leg in LEGS]
    sites = [model.site(f"{leg}_toe").id for leg in LEGS]
    slope = model.body("slope").id
    ticks = len(log["time"]) - 1
    force = np.empty((ticks * substeps, 2))
    height = np.empty((ticks * substeps, 2))
    k = 0
    for state, ctrl in zip(log["state"][:ticks], log["ctrl"][:ticks]):
        mujoco.mj_setState(model, data, state, INTEGRATION_STATE)
        data.ctrl[:] = ctrl
        for _ in range(substeps):
            mujoco.mj_step(model, data)
            # sensors and kinematics are those of the step's start state
            force[k] = data.sensordata[touch]
            frame = data.xmat[slope].reshape(3, 3)
            local = (data.site_xpos[sites] - data.xpos[slope]) @ frame
            height[k] = local[:, 2] - TOE_RADIUS
            k += 1
    return StepTrace(timestep, force, height)


def stances(trace: StepTrace, touch_on: float) -> list[dict]:
    """Every stance of both legs: episodes of touch force above `touch_on`, those less
    than MERGE_GAP apart one stance. Each: {"leg", "start" (s), "episodes",
    "peak_n" (the largest force in its first IMPACT_WINDOW), "penetration_m"}."""
    dt = trace.timestep
    gap, window = int(round(MERGE_GAP / dt)), int(round(IMPACT_WINDOW / dt))
    out = []
    for leg in range(2):
        on = np.r_[False, trace.force[:, leg] > touch_on, False].astype(np.int8)
        starts = np.flatnonzero(np.diff(on) == 1)
        ends = np.flatnonzero(np.diff(on) == -1)
        groups: list[list[int]] = []
        for a, b in zip(starts, ends):
            if groups and a - groups[-1][1] < gap:
                groups[-1][1] = b
                groups[-1][2] += 1
            else:
                groups.append([a, b, 1])
        for a, b, n in groups:
            out.append({"leg": leg, "start": float(a * dt), "episodes": n,
                        "peak_n": float(trace.force[a:min(b, a + window), leg].max()),
                        "penetration_m": float(max(0.0, -trace.height[a:b, leg].min()))})
    return sorted(out, key=lambda s: s["start"])


def summarize(found: list[dict], trace: StepTrace) -> dict:
    """A replay's figures: stances, episodes per stance, median peak touchdown force,
    peak penetration (any step, in contact or not), peak force."""
    n = len(found)
    episodes = sum(s["episodes"] for s in found)
    return {"timestep_s": trace.timestep, "stances": n, "episodes": episodes,
            "episodes_per_stance": episodes / n if n else float("nan"),
            "median_peak_touchdown_force_n":
                float(np.median([s["peak_n"] for s in found])) if n else float("nan"),
            "max_penetration_m": float(max(0.0, -trace.height.min())),
            "max_force_n": float(trace.force.max())}


def touchdown_change(found: list[dict], finest: list[dict]) -> float:
    """Median over the touchdowns of |peak force / the finest step's - 1|, each stance
    matched to the finest step's stance of that leg starting within MERGE_GAP."""
    changes = []
    for s in found:
        match = [f for f in finest
                 if f["leg"] == s["leg"] and abs(f["start"] - s["start"]) < MERGE_GAP]
        if match:
            changes.append(abs(s["peak_n"] / match[0]["peak_n"] - 1))
    return float(np.median(changes)) if changes else float("nan")


def convergence(config: RunConfig, refinements=REFINEMENTS) -> dict:
    """Run `config` and replay it at its step divided by each refinement: each step's
    figures (`summarize`, and the median change of a touchdown's peak force from the
    finest step's) and the largest relative spread of episodes per stance and of the
    median peak touchdown force about the finest step's."""
    config, _, log, outcome = simulate_one(config)
    rows, found = [], []
    for r in refinements:
        trace = replay(config, log, config.solver.timestep / r)
        found.append(stances(trace, config.gait.touch_on))
        rows.append(summarize(found[-1], trace))
    for row, f in zip(rows, found):
        row["median_touchdown_peak_change"] = touchdown_change(f, found[-1])
    finest = rows[-1]
    spread = {key: max(abs(row[key] / finest[key] - 1) for row in rows)
              for key in ("episodes_per_stance", "median_peak_touchdown_force_n")}
    return {"status": outcome.status[0], "duration_s": float(log["time"][-1]),
            "steps": rows, "spread": spread}
