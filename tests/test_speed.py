import numpy as np
import pytest

from mjbound import config as cfg
from mjbound.config.commands import batch_command, batch_integral, parse, stack
from mjbound.control.paper_pd import PaperPDController
from mjbound.control.phase import PhaseDetector
from mjbound.robot.model import Layout, servo_gains


def test_schedule_parses_and_integrates():
    s = parse("2.5@0,1.6@6.2")
    np.testing.assert_allclose(s.at(np.array([0.0, 6.1, 6.2, 20.0])), [2.5, 2.5, 1.6, 1.6])
    np.testing.assert_allclose(s.integral(np.array([1.0, 6.2, 8.2])), [2.5, 15.5, 18.7])
    assert parse("2.0").speeds == (2.0,) and parse("") is None


@pytest.mark.parametrize("text, message", [
    ("fast", "'fast' is not SPEED or SPEED@TIME"),
    ("2.5@1", "the first command must start at 0 s"),
    ("1@0,2@3,1@2", "times must increase"),
    ("99", "speed 99.0 is out of range"),
    ("1@0,2@-1", "time -1.0 must be a finite time >= 0 s"),
])
def test_bad_schedules_are_refused(text, message):
    with pytest.raises(cfg.ConfigError, match=message):
        parse(text)


def test_batched_schedules_match_single_ones():
    texts = ["2.5@0,1.6@6.2", "1.0", "1.6@0,2.5@3,1.0@9"]
    times, speeds = stack([parse(t) for t in texts])
    t = np.array([7.0, 7.0, 10.0])
    np.testing.assert_allclose(batch_command(times, speeds, t),
                               [parse(x).at(ti) for x, ti in zip(texts, t)])
    np.testing.assert_allclose(batch_integral(times, speeds, t),
                               [parse(x).integral(ti) for x, ti in zip(texts, t)])


def test_paper_pd_lowers_the_touchdown_angle_when_too_slow(model):
    """Eq. 9 with the paper's stated sense: slower than commanded -> smaller angle."""
    layout = Layout.of(model)
    configs = [cfg.apply_overrides(cfg.RunConfig(), ["scenario.controller=paper-pd",
                                                     f"scenario.speed_command={v}"])
               for v in (3.0, 0.5)]
    kp = np.repeat(servo_gains(model)[0][None], 2, axis=0)
    ctl = PaperPDController(configs, layout, kp)
    ones = np.ones(2)
    det = PhaseDetector.create(20 * ones, 5 * ones, 0 * ones, 0 * ones, 0 * ones, 0 * ones,
                               initial_contact=np.ones((2, 2), bool))
    state = ctl.reset(np.zeros(2), det)
    qpos = np.tile(model.keyframe("home").qpos, (2, 1))
    qvel = np.zeros((2, model.nv))
    qvel[:, layout.rootx_dof] = 1.5
    ctl(np.zeros(2), qpos, qvel, det, state)  # in stance: nothing changes
    before = state.touchdown_angle.copy()
    det.contact[:] = False                    # both legs lift off
    ctl(np.full(2, 0.5), qpos, qvel, det, state)
    assert (state.touchdown_angle[0] < before[0]).all()  # commanded 3.0, doing 1.5
    assert (state.touchdown_angle[1] > before[1]).all()  # commanded 0.5, doing 1.5
    assert (np.abs(state.touchdown_angle) <= configs[0].speed.max_touchdown_angle).all()


def test_paper_pd_runs_the_papers_schedule_without_crashing():
    from mjbound.sim.run import run

    c = cfg.apply_overrides(cfg.RunConfig(), ["scenario.controller=paper-pd",
                                              "scenario.speed_command=2.5@0,1.6@6.2",
                                              "scenario.duration=3"])
    r = run(c)
    # 11-12 strides in the 3 s from each of 8 starts 1e-9 m/s apart, none falling
    assert r.summary["status"] == "ok", r.summary["reason"]
    assert len(r.strides) >= 8
    assert all(row["commanded_speed_mps"] == 2.5 for row in r.strides)
    cmds = r.log["touchdown_angle"]
    assert not np.allclose(cmds, cmds[0])  # the law really moves the touchdown angles


def _rows(speeds, t0=0.0, period=0.3):
    return [{"t_start": t0 + k * period, "t_end": t0 + (k + 1) * period,
             "mean_speed_mps": v} for k, v in enumerate(speeds)]


def test_tracking_summary_counts_strides_to_settle_per_step():
    from mjbound.metrics.summary import tracking_summary

    # 2.0 m/s from 0 s: settles after 3 strides; 1.0 m/s from 3 s: after 1 stride.
    rows = _rows([1.2, 1.5, 2.5, 1.95, 2.1, 2.0, 1.9, 1.95, 2.05, 2.0]) \
        + _rows([1.6, 1.05, 0.95, 1.0, 1.02, 0.98], t0=3.0)
    s = tracking_summary(rows, "2.0@0,1.0@3")
    assert [seg["settle_strides"] for seg in s["segments"]] == [3, 1]
    assert s["settle_strides"] == 3
    settled = np.array([1.95, 2.1, 2.0, 1.9, 1.95, 2.05, 2.0]) - 2.0
    settled = np.r_[settled, np.array([1.05, 0.95, 1.0, 1.02, 0.98]) - 1.0]
    assert s["speed_rms_error_mps"] == pytest.approx(np.sqrt(np.mean(settled ** 2)))


def test_tracking_summary_reports_a_segment_that_never_settles():
    from mjbound.metrics.summary import tracking_summary

    s = tracking_summary(_rows([2.0, 2.0, 2.5, 2.0, 1.5]), "2.0")
    assert s["segments"][0]["settle_strides"] is None and s["settle_strides"] is None
    # on command only in its last four strides: staying there is not shown
    s = tracking_summary(_rows([1.0, 1.0, 2.0, 2.0, 2.05, 1.95]), "2.0")
    assert s["segments"][0]["settle_strides"] is None
    s = tracking_summary(_rows([1.0, 2.0, 2.0, 2.0, 2.05, 1.95]), "2.0")
    assert s["segments"][0]["settle_strides"] == 1
    assert tracking_summary(_rows([1.0]), "")["segments"] == []
