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


def test_open_loop_flat_10s_runs_every_start_at_its_measured_speed(flat_starts):
    """Every start runs the 10 s with at least 10 cycles (36-39 over 24 starts). On the
    foot pad its mean speed is 0.93-1.19 m/s over 24 starts 1e-9 m/s apart, 1.03-1.10
    averaged over any 8 consecutive of them: within 0.9-1.3 m/s on average over 8
    starts (a regression guard; the paper's 1.5 m/s is the next test's)."""
    speeds = []
    for r in flat_starts:
        s = r.summary
        assert s["status"] == "ok", s["reason"]
        assert s["duration_s"] == pytest.approx(10.0)
        assert s["cycles"] >= 10
        speeds.append(s["mean_speed_mps"])
    assert 0.9 <= np.mean(speeds) <= 1.3, speeds


@pytest.mark.xfail(strict=True, reason="on the foot pad the paper's open loop runs 1.10 m/s "
                   "on average over 8 starts, 27 % below the paper's 1.5 m/s (docs/results.md)")
def test_open_loop_flat_10s_runs_at_the_papers_speed(flat_starts):
    speeds = [r.summary["mean_speed_mps"] for r in flat_starts]
    assert abs(np.mean(speeds) - PAPER_SPEED) <= 0.20 * PAPER_SPEED, speeds


def test_open_loop_gait_is_mostly_a_bound(flat_starts):
    """Regression guard at the level the default gait reaches on the foot pad (see the
    README), contact seen at every physics step: over 8 starts 1e-9 m/s apart, 97-100 %
    of each start's cycles bound, double stance 9.1-11.8 % of the time, flight 17-21 %."""
    cycles = [r.summary["bound_cycle_fraction"] * r.summary["cycles"] for r in flat_starts]
    assert sum(cycles) >= 0.9 * sum(r.summary["cycles"] for r in flat_starts)
    for r in flat_starts:
        s = r.summary
        assert s["bound_cycle_fraction"] >= 0.8
        assert s["double_stance_fraction"] < 0.15
        assert s["flight_fraction"] > 0.12


def test_open_loop_flat_10s_is_mostly_a_true_bound(flat_starts):
    """The paper's bound: 90 % of the cycles have a back-only and a front-only stance
    (over 8 starts 1e-9 m/s apart 97-100 % per start), and double stance is a small
    share of the time from every start (9.1-11.8 % on the foot pad: under 14 %)."""
    for r in flat_starts:
        assert r.summary["double_stance_fraction"] < 0.14
    true = [t for r in flat_starts for t in _true_bound(r.strides)]
    assert np.mean(true) >= 0.9


def test_open_loop_flat_10s_misses_at_most_two_true_bound_cycles_per_start(flat_starts):
    """The paper's target is every cycle a true bound. Seen at every physics step, 7 of
    8 starts 1e-9 m/s apart make every cycle one, and the other misses one leg's stance
    in one of its 39 cycles: at most two misses from any start."""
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


def test_the_gait_keeps_its_speed_through_the_run(flat_starts):
    """The open loop does not stabilise its bound, and on the foot pad 4 of 8 starts
    1e-9 m/s apart run 60 s while the others fall at 14.8-28.9 s (docs/results.md).
    Over its 10 s each start keeps bounding on: over 24 starts the strides after 5 s run
    at 0.79-1.29 m/s per start, 0.98-1.12 averaged over any 8 consecutive starts; here
    0.85-1.25 on average and above 0.6 from every start."""
    late = []
    for result in flat_starts:
        speeds = [r["mean_speed_mps"] for r in result.strides if r["t_start"] > 5.0]
        assert len(speeds) >= 10
        late.append(np.mean(speeds))
    assert 0.85 <= np.mean(late) <= 1.25 and min(late) > 0.6, late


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
