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


def test_open_loop_flat_10s_is_mostly_a_true_bound(flat_run):
    """The paper's bound: double stance under 10 % of the time, and on the hard floor
    37 of the 39 cycles have a back-only and a front-only stance (docs/results.md)."""
    s, rows = flat_run.summary, flat_run.strides
    assert s["double_stance_fraction"] < 0.10
    true = [r["back_stance_s"] > 0 and r["front_stance_s"] > 0 for r in rows]
    assert np.mean(true) >= 0.9


def test_open_loop_flat_10s_is_a_true_bound_in_every_cycle(flat_run):
    assert all(r["back_stance_s"] > 0 and r["front_stance_s"] > 0 for r in flat_run.strides)


def test_cycle_count_matches_the_back_touchdowns(flat_run):
    """A cycle runs from one back touchdown (a physical contact the controller takes
    for a stance) to the next; bounces and swing strikes are contacts too, but no
    touchdowns."""
    from mjbound.control.base import STANCE

    log = flat_run.log
    back = log["contact"][:, 0]
    contacts = np.count_nonzero(back[1:] & ~back[:-1])
    mode = log["leg_mode"][:, 0]
    stances = np.count_nonzero((mode[1:] == STANCE) & (mode[:-1] != STANCE))
    assert flat_run.summary["cycles"] == stances - 1
    assert contacts >= stances  # every stance begins on a contact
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
