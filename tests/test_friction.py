"""The toes' friction replayed at every physics step (analysis.friction)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mjbound import config as cfg
from mjbound.analysis.friction import (AT_EDGE, LOADED, friction_summary, replay_toe_friction,
                                       stance_slides)
from mjbound.config.scenarios import SCENARIOS
from mjbound.control.base import STANCE, SWING
from mjbound.sim.run import run


@pytest.fixture(scope="module")
def bound_run():
    """The bound at 1.5 m/s for 2 s from `mjbound run --speed 1.5`'s start."""
    config = cfg.replace(cfg.RunConfig(), {**SCENARIOS["bound"], "scenario.speed_command": "1.5",
                                           "scenario.initial_speed": 1.5,
                                           "scenario.duration": 2.0})
    result = run(config)
    return result, replay_toe_friction(result.config, result.log)


def test_the_replay_is_the_run(bound_run):
    """At the last physics step before each sample the replay's normal force is, bit for
    bit, the touch force the run logged there (the sensor MuJoCo computed in the run);
    its steps lie one timestep apart from each sample."""
    result, steps = bound_run
    nstep, dt = result.config.substeps, result.config.solver.timestep
    touch = result.log["touch"]
    assert steps["normal"].shape == ((len(touch) - 1) * nstep, 2)
    before_sample = np.arange(1, len(touch)) * nstep - 1
    assert np.array_equal(steps["normal"][before_sample], touch[1:])
    assert touch.max() > 1000.0  # the run's toes did land
    offsets = steps["time"].reshape(-1, nstep) - result.log["time"][:-1, None]
    assert np.allclose(offsets, np.arange(nstep) * dt, atol=1e-12)


def test_the_force_stays_in_the_cone_and_a_toe_at_its_edge_slides(bound_run):
    """MuJoCo's elliptic cone: |F_t| <= μ F_n at every loaded step; the steps at its edge
    slide ten times faster and more than those well inside it, which grip up to the pad's
    creep."""
    result, steps = bound_run
    mu = result.config.robot.friction
    loaded = steps["normal"] >= LOADED
    ratio = steps["tangential"][loaded] / steps["normal"][loaded]
    assert ratio.max() <= mu * (1 + 1e-9)
    slip = steps["slip_speed"][loaded]
    edge, inside = ratio >= AT_EDGE * mu, ratio < 0.5 * mu
    assert edge.sum() > 50 and inside.sum() > 50
    assert np.median(slip[edge]) > 10 * np.median(slip[inside])


def _log(modes: list[int], angles: list[float], dt: float) -> dict:
    n = len(modes)
    mode = np.full((n, 2), SWING, np.int8)
    mode[:, 0] = modes
    angle = np.zeros((n, 2))
    angle[:, 0] = angles
    return {"time": np.arange(n) * dt, "leg_mode": mode, "leg_angle": angle}


def test_a_stances_slide_sums_its_loaded_steps():
    """One back stance from sample 2 to sample 5 (samples 10 ms apart, one physics step
    per sample); its toe loaded at samples 2-4 sliding 0.5 m/s, at sample 3 at the cone's
    edge: 15 mm slid, 1 of 3 loaded steps at the edge; a second stance the run ends in
    counts in `stance_slides` but not in the summary."""
    dt = 0.01
    log = _log([SWING, SWING, STANCE, STANCE, STANCE, SWING, STANCE, STANCE],
               [0.0, 0.0, 0.3, 0.2, 0.1, 0.0, 0.4, 0.3], dt)
    normal = np.zeros((8, 2))
    normal[2:5, 0] = 100.0
    normal[6:, 0] = 100.0
    normal[1, 0] = LOADED / 2  # a graze before the stance: not loaded
    tangential = np.zeros((8, 2))
    tangential[2:5, 0] = [10.0, 35.0, 20.0]
    slip = np.zeros((8, 2))
    slip[1:5, 0] = 0.5
    slip[6:, 0] = 0.2
    steps = {"time": log["time"], "normal": normal, "tangential": tangential,
             "slip_speed": slip}
    back, front = stance_slides(steps, log, dt)
    assert [(s["t"], s["angle"], s["ended"]) for s in back] == [(0.02, 0.3, True),
                                                                (0.06, 0.4, False)]
    assert back[0]["slide"] == pytest.approx(0.015) and back[1]["slide"] == pytest.approx(0.004)
    assert front == []
    summary = friction_summary(steps, log, 0.35, dt, t_from=0.0)["back"]
    assert summary["stances"] == 1 and summary["slide_per_stance_m"] == pytest.approx(0.015)
    assert summary["touchdown_angle_rad"] == {"median": 0.3, "max": 0.3}
    assert summary["loaded_steps"] == 5
    assert summary["share_at_edge"] == pytest.approx(1 / 5)
    late = friction_summary(steps, log, 0.35, dt, t_from=0.05)["back"]
    assert late["stances"] == 0 and late["slide_per_stance_m"] is None
    assert late["loaded_steps"] == 2


def test_analyze_friction_reports_each_leg_against_the_cone(capsys):
    """`mjbound analyze friction --speed 1.5`: each leg's stances from --from, the share
    of its loaded steps at the cone's edge, as the summary computes them; the text
    states the JSON's figures."""
    from mjbound.cli import main

    args = ["analyze", "friction", "--speed", "1.5", "--duration", "2", "--from", "1"]
    assert main([*args, "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["status"] == "ok" and rep["cone_rad"] == pytest.approx(np.arctan(0.35))
    for leg in ("back", "front"):
        row = rep[leg]
        assert row["stances"] >= 2 and row["loaded_steps"] > 100
        assert 0.0 <= row["share_at_edge"] <= 1.0
        assert -0.3 < row["touchdown_angle_rad"]["median"] < rep["cone_rad"]
    assert main(args) == 0
    text = capsys.readouterr().out
    assert f"back: touchdown at {rep['back']['touchdown_angle_rad']['median']:.3f} rad" in text
    assert f"{100 * rep['front']['share_at_edge']:.0f} % of {rep['front']['loaded_steps']}" \
        in text


def test_analyze_friction_refuses_a_start_beyond_the_run(capsys):
    from mjbound.cli import main

    assert main(["analyze", "friction", "--speed", "1.5", "--duration", "1",
                 "--from", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--from 1.0" in err[0] and "1 s" in err[0]
