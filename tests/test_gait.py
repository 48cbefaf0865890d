"""The paper's open-loop experiment, on the default configuration (what the README's
main command and `mjbound run` use)."""

import numpy as np
import pytest

from mjbound.config import RunConfig, replace
from mjbound.sim.batch import run_batch
from mjbound.sim.run import run

PAPER_SPEED = 1.5  # m/s


#: Starts of the flat-run statistics: the default start and 7 more, 1e-9 m/s apart.
STARTS = 8


@pytest.fixture(scope="module")
def flat_starts(flat_run):
    """The paper's open-loop experiment from 8 starts 1e-9 m/s apart (`flat_run` is the
    first): the bound is chaotic, so one 10 s run is one sample of its attractor, and
    which cycles miss a stance turns on the last bits of the start."""
    base = flat_run.config
    v0 = base.scenario.initial_speed
    return [flat_run, *run_batch([replace(base, {"scenario.initial_speed": v0 + k * 1e-9})
                                  for k in range(1, STARTS)], nthread=2)]


def _true_bound(rows) -> list[bool]:
    return [r["back_stance_s"] > 0 and r["front_stance_s"] > 0 for r in rows]


def test_open_loop_flat_10s_runs_at_the_papers_speed(flat_starts):
    """Every start runs the 10 s with at least 10 cycles (36-42 over 32 starts). Its
    mean speed is 1.31 m/s on average, 0.075 m/s apart from start to start (1.14-1.45
    over 32 starts 1e-9 m/s apart, 23 of them within the paper's +-15 %; means over 8
    starts 1.29-1.35): within 20 % of the paper's 1.5 m/s on average over 8 starts."""
    speeds = []
    for r in flat_starts:
        s = r.summary
        assert s["status"] == "ok", s["reason"]
        assert s["duration_s"] == pytest.approx(10.0)
        assert s["cycles"] >= 10
        speeds.append(s["mean_speed_mps"])
    assert abs(np.mean(speeds) - PAPER_SPEED) <= 0.20 * PAPER_SPEED, speeds


def test_open_loop_gait_is_mostly_a_bound(flat_starts):
    """Regression guard at the level the default gait reaches (see the README), contact
    seen at every physics step: over 16 starts 1e-9 m/s apart, 97-100 % of each start's
    cycles bound (99 % on average), double stance 4.1-7.6 % of the time, flight 33-39 %."""
    cycles = [r.summary["bound_cycle_fraction"] * r.summary["cycles"] for r in flat_starts]
    assert sum(cycles) >= 0.9 * sum(r.summary["cycles"] for r in flat_starts)
    for r in flat_starts:
        s = r.summary
        assert s["bound_cycle_fraction"] >= 0.8
        assert s["double_stance_fraction"] < 0.15
        assert s["flight_fraction"] > 0.15


def test_open_loop_flat_10s_is_mostly_a_true_bound(flat_starts):
    """The paper's bound: double stance under 10 % of the time from every start, and
    on the hard floor 90 % of the cycles have a back-only and a front-only stance
    (docs/results.md; over 16 starts 1e-9 m/s apart 97-100 % per start, 99 % on
    average)."""
    for r in flat_starts:
        assert r.summary["double_stance_fraction"] < 0.10
    true = [t for r in flat_starts for t in _true_bound(r.strides)]
    assert np.mean(true) >= 0.9


def test_open_loop_flat_10s_misses_at_most_two_true_bound_cycles_per_start(flat_starts):
    """The paper's target is every cycle a true bound. Seen at every physics step, 12 of
    16 starts 1e-9 m/s apart make every cycle one, and the other four miss one leg's
    stance in one of their 37-42 cycles: at most two misses from any start."""
    for r in flat_starts:
        assert _true_bound(r.strides).count(False) <= 2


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
    """60 s from the default start, and at the paper's speed within 20 % after 30 s
    (over 8 starts 1e-9 m/s apart all run the 60 s, at 1.29-1.43 m/s after 30 s)."""
    result = run(replace(RunConfig(), {"scenario.duration": 60.0}))
    s = result.summary
    assert s["status"] == "ok", s["reason"]
    late = [r for r in result.strides if r["t_start"] > 30.0]
    speeds = np.array([r["mean_speed_mps"] for r in late])
    assert abs(speeds.mean() - PAPER_SPEED) <= 0.20 * PAPER_SPEED


def test_every_run_starts_with_the_suites_nudge(start_nudge):
    """MJBOUND_TEST_NUDGE reaches the simulations (tests/conftest.py): a run, a batch
    and the gym environment start at the config's forward speed plus the nudge."""
    from mjbound.gym import BoundCore
    from mjbound.robot.model import Layout, build_model

    config = replace(RunConfig(), {"scenario.duration": 0.02})
    rootx = Layout.of(build_model(config)).rootx_dof
    expected = config.scenario.initial_speed + start_nudge
    assert run(config).log["qvel"][0, rootx] == expected
    assert run_batch([config, config])[1].log["qvel"][0, rootx] == expected
    core = BoundCore(1, config=config)
    assert core.qvel0[rootx] == core.config.scenario.initial_speed + start_nudge
