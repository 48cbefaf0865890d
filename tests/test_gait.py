"""The paper's open-loop experiment, on the default configuration (what the README's
main command and `mjbound run` use)."""

import numpy as np
import pytest

from mjbound.config import RunConfig, replace
from mjbound.sim.run import run

PAPER_SPEED = 1.5  # m/s


def test_open_loop_flat_10s_runs_at_the_papers_speed(flat_run):
    s = flat_run.summary
    assert s["status"] == "ok", s["reason"]
    assert s["duration_s"] == pytest.approx(10.0)
    assert s["cycles"] >= 10
    assert abs(s["mean_speed_mps"] - PAPER_SPEED) <= 0.15 * PAPER_SPEED, s["mean_speed_mps"]


def test_open_loop_gait_is_mostly_a_bound(flat_run):
    """Regression guard at the level the default gait reaches (see the README)."""
    s = flat_run.summary
    assert s["bound_cycle_fraction"] >= 0.85
    assert s["double_stance_fraction"] < 0.15
    assert s["flight_fraction"] > 0.15


def test_open_loop_flat_10s_is_a_true_bound(flat_run):
    """The paper's bound: every cycle has a back-only and a front-only stance, and
    double stance is under 10 % of the time."""
    s, rows = flat_run.summary, flat_run.strides
    assert s["double_stance_fraction"] < 0.10
    assert all(r["back_stance_s"] > 0 and r["front_stance_s"] > 0 for r in rows)


def test_cycle_count_matches_the_back_touchdowns(flat_run):
    log = flat_run.log
    back = log["contact"][:, 0]
    touchdowns = np.count_nonzero(back[1:] & ~back[:-1])
    assert flat_run.summary["cycles"] == touchdowns - 1
    period = np.array([r["duration_s"] for r in flat_run.strides])
    np.testing.assert_allclose(flat_run.summary["stride_frequency_hz"],
                               len(period) / period.sum(), rtol=1e-9)


def test_the_same_gait_keeps_going_for_60s():
    result = run(replace(RunConfig(), {"scenario.duration": 60.0}))
    s = result.summary
    assert s["status"] == "ok", s["reason"]
    late = [r for r in result.strides if r["t_start"] > 30.0]
    speeds = np.array([r["mean_speed_mps"] for r in late])
    assert abs(speeds.mean() - PAPER_SPEED) <= 0.15 * PAPER_SPEED
