"""The touchdown dither (an identification input) and the stride-map identification."""

import math
import shlex
from pathlib import Path

import numpy as np
import pytest

from mjbound import config as cfg
from mjbound.analysis.stride_map import fit, liftoff_strides, pooled, share_within
from mjbound.control.base import SWING
from mjbound.robot.model import Layout, build_model
from mjbound.sim.batch import run_batch
from mjbound.sim.run import run

DITHER = 0.08
ANALYSIS = Path(__file__).resolve().parents[1] / "docs" / "analysis"


def _dithered(seed: int, duration: float = 4.0) -> cfg.RunConfig:
    return cfg.replace(cfg.RunConfig(), {"scenario.duration": duration,
                                         "scenario.touchdown_dither": DITHER,
                                         "scenario.dither_seed": seed})


@pytest.fixture(scope="module")
def dithered_runs():
    return run(_dithered(3)), run(_dithered(3)), run(_dithered(4))


def test_dither_draws_angles_within_its_band_at_back_liftoffs(dithered_runs):
    log = dithered_runs[0].log
    g = cfg.RunConfig().gait
    default = np.array([g.back_touchdown_angle, g.front_touchdown_angle])
    mode = log["leg_mode"][:, 0]
    lifts = np.flatnonzero((mode[1:] == SWING) & (mode[:-1] != SWING)) + 1
    assert lifts.size >= 8
    drawn = log["touchdown_angle"][lifts]
    assert np.all(np.abs(drawn - default) <= DITHER + 1e-12)
    assert np.abs(drawn - default).max() > DITHER / 4  # it does move them
    assert len(np.unique(drawn[:, 0])) == lifts.size  # a new draw at every lift-off
    # between back lift-offs the aims do not change
    changes = np.flatnonzero(np.any(np.diff(log["touchdown_angle"], axis=0) != 0, axis=1)) + 1
    assert set(changes) <= set(lifts)


def test_dither_is_deterministic_per_seed_alone_or_in_a_batch(dithered_runs):
    a, b, other = dithered_runs
    assert np.array_equal(a.log["qpos"], b.log["qpos"])
    n = min(len(a.log["time"]), len(other.log["time"]))
    assert not np.array_equal(a.log["touchdown_angle"][:n], other.log["touchdown_angle"][:n])
    batch = run_batch([_dithered(4), _dithered(3)])
    assert np.array_equal(batch[1].log["qpos"], a.log["qpos"])
    assert np.array_equal(batch[0].log["touchdown_angle"], other.log["touchdown_angle"])


def test_dither_is_refused_for_a_speed_controller():
    with pytest.raises(cfg.ConfigError, match=r"scenario.touchdown_dither = 0.05 needs "
                                              r"scenario.controller = 'open-loop'.*'tracking'"):
        cfg.replace(cfg.RunConfig(), {"scenario.controller": "tracking",
                                      "scenario.speed_command": "1.6",
                                      "scenario.touchdown_dither": 0.05})


def test_liftoff_strides_read_back_the_logged_state(dithered_runs):
    log = dithered_runs[0].log
    rootx = Layout.of(build_model(cfg.RunConfig())).rootx
    s = liftoff_strides(log, rootx=rootx, skip=0)
    mode = log["leg_mode"][:, 0]
    lifts = np.flatnonzero((mode[1:] == SWING) & (mode[:-1] != SWING)) + 1
    assert len(s["speed"]) == lifts.size - 1
    i0, i1 = lifts[0], lifts[1]
    assert s["t"][0] == log["time"][i0]
    assert s["x"][0, -1] == log["qvel"][i0, -1]
    assert s["speed"][0] == pytest.approx((log["com"][i1, 0] - log["com"][i0, 0])
                                          / (log["time"][i1] - log["time"][i0]))
    assert np.all((s["speed"] > 0.3) & (s["speed"] < 3.0))  # a bound's strides


def _synthetic(rng, n):
    x = rng.normal(size=(n, 5))
    u = rng.uniform(-0.1, 0.1, size=(n, 2))
    speed = 1.4 + 0.2 * x[:, 0] - 0.1 * x[:, 3] - 0.6 * u[:, 0] + 0.3 * u[:, 1]
    return {"x": x, "u": u, "speed": speed + 0.02 * rng.normal(size=n)}


def test_linear_fit_recovers_authority_and_noise():
    rng = np.random.default_rng(0)
    train, test = _synthetic(rng, 4000), _synthetic(rng, 2000)
    f = fit(train, test)
    assert f["authority_back_mps_per_rad"] == pytest.approx(-0.6, abs=0.03)
    assert f["authority_front_mps_per_rad"] == pytest.approx(0.3, abs=0.03)
    assert f["residual_std_mps"] == pytest.approx(0.02, rel=0.05)
    assert f["r2"] > 0.99
    knn = fit(train, test, method="neighbours", k=5)
    assert 0.02 < knn["residual_std_mps"] < 0.2  # a cruder but honest predictor
    with pytest.raises(ValueError, match="method 'cubic'"):
        fit(train, test, method="cubic")


def test_pooled_and_share_within():
    a = {"speed": np.array([1.0, 2.0]), "x": np.zeros((2, 3))}
    b = {"speed": np.array([3.0]), "x": np.ones((1, 3))}
    p = pooled([a, b])
    assert p["speed"].tolist() == [1.0, 2.0, 3.0] and p["x"].shape == (3, 3)
    assert share_within(0.1, 0.1) == pytest.approx(math.erf(1 / math.sqrt(2)))  # 68 %
    assert share_within(0.05, 0.1) == pytest.approx(0.9545, abs=1e-4)


def test_push_ends_counts_the_events_the_controller_recorded():
    from mjbound.control.base import PUSH_END_BIT as BIT
    from mjbound.metrics.push_ends import push_end_events, push_ends, rule_consistency

    # back: a push ended at the lift-off angle, then one that left the ground;
    # front: a scuff, then a push ended by the spring and the back touchdown at once
    pe = np.zeros((6, 2), dtype=np.int64)
    pe[1, 0] = BIT["liftoff_angle"]
    pe[4, 0] = BIT["left_ground"]
    pe[1, 1] = BIT["scuff"]
    pe[5, 1] = BIT["spring_extended"] | BIT["other_leg_touchdown"]
    log = {"time": np.arange(6) * 0.005, "push_end": pe}
    ends = push_ends(log)
    assert ends["back"] == {"liftoff_angle": 1, "spring_extended": 0, "other_leg_touchdown": 0,
                            "left_ground": 1, "scuff": 0, "overdue": 0, "stances": 2}
    assert ends["front"] == {"liftoff_angle": 0, "spring_extended": 1,
                             "other_leg_touchdown": 1, "left_ground": 0, "scuff": 1,
                             "overdue": 0, "stances": 2}
    assert push_ends(log, after=0.01)["back"]["stances"] == 1
    assert [e[0].tolist() for e in push_end_events(log)] == [[0.005, 0.02], [0.005, 0.025]]
    assert rule_consistency(ends) == 0.5
    assert rule_consistency({"back": dict(ends["back"], left_ground=0, liftoff_angle=2)}) == 1.0


def test_the_controller_records_why_each_push_ended(default_and_regular):
    """Every end of a push (a stance turning to unload or swing, a swing meeting the
    ground early) carries the rules that ended it, and each rule it names holds in the
    logged state at that tick."""
    from mjbound.control.base import PUSH_END_BIT as BIT
    from mjbound.control.base import STANCE, SWING, UNLOAD

    r = default_and_regular[0]
    log, c = r.log, r.config
    mode, pe = log["leg_mode"], log["push_end"]
    layout = Layout.of(build_model(c))
    liftoff = (c.gait.back_liftoff_angle, c.gait.front_liftoff_angle)
    counted = 0
    for leg, name in enumerate(("back", "front")):
        prev, now = mode[:-1, leg], mode[1:, leg]
        ends = np.flatnonzero((now != prev) & (prev != UNLOAD) & (now != STANCE)) + 1
        assert np.array_equal(ends, np.flatnonzero(pe[:, leg])), name
        for i in ends:
            bits = pe[i, leg]
            if mode[i - 1, leg] == SWING:
                assert bits == BIT["scuff"]
                continue
            if mode[i, leg] == SWING:
                assert bits == BIT["left_ground"]
                continue
            assert bits & (BIT["liftoff_angle"] | BIT["spring_extended"]
                           | BIT["other_leg_touchdown"])
            if bits & BIT["liftoff_angle"]:
                assert log["leg_angle"][i, leg] <= -liftoff[leg] + 1e-9
            if bits & BIT["spring_extended"]:
                assert log[f"{name}_spring_length"][i] >= c.robot.spring_free_length - 1e-9
                assert log["qvel"][i, layout.spring_dof[leg]] > 0
            if bits & BIT["other_leg_touchdown"]:
                assert mode[i, 1 - leg] == STANCE and mode[i - 1, 1 - leg] == SWING
            counted += 1
    assert counted > 20


@pytest.fixture(scope="module")
def default_and_regular():
    from mjbound.cli import config_from_args

    regular = shlex.quote(str(ANALYSIS / "regular_slow_gait.json"))
    return (run(cfg.replace(cfg.RunConfig(), {"scenario.duration": 20.0})),
            run(config_from_args(f"--config {regular} --duration 20")))


def test_every_run_reports_which_rule_ended_each_push(default_and_regular):
    from mjbound.control.base import PUSH_ENDS
    from mjbound.metrics.push_ends import push_end_events, push_ends
    from mjbound.metrics.strides import STRIDE_COLUMNS

    r = default_and_regular[0]
    assert {"back_push_end", "front_push_end"} <= set(STRIDE_COLUMNS)
    masks = np.array([[s["back_push_end"], s["front_push_end"]] for s in r.strides])
    assert masks.min() >= 0 and masks.max() < 2 ** len(PUSH_ENDS)
    assert np.count_nonzero(masks[:, 0]) >= 0.9 * len(r.strides)  # a push ends each stride
    # the strides tile the run from the first back touchdown to the last: a push that
    # ended before it or after it (in the last hop of a run that falls) is in no stride
    lo, hi = r.strides[0]["t_start"], r.strides[-1]["t_end"]
    counts = push_ends(r.log, events=[(t[(t >= lo) & (t < hi)], m[(t >= lo) & (t < hi)])
                                      for t, m in push_end_events(r.log)])
    for leg, col in (("back", 0), ("front", 1)):
        per_rule = [np.count_nonzero(masks[:, col] & (1 << k)) for k in range(len(PUSH_ENDS))]
        total = [counts[leg][rule] for rule in PUSH_ENDS]
        # a stride's mask is the union of its pushes' rules: never more strides with a
        # rule than pushes ended by it, and every rule the log saw in some stride
        assert all(p <= t for p, t in zip(per_rule, total))
        assert all((p > 0) == (t > 0) for p, t in zip(per_rule, total))


def test_regular_gait_ends_its_pushes_by_one_rule_and_the_default_does_not(default_and_regular):
    """The finding of docs/analysis as a regression test: the regular slow gait's
    stances end at the other leg's touchdown and its stride period is steady; the
    default chaotic bound mixes rules and its period scatters. Over 8 starts 1e-9 m/s
    apart (20 s each): the regular gait's consistency 0.987-1 (one push of its ~76 by
    another rule, or none), period CV 0.037-0.062. Over 16 starts 1e-9 m/s apart
    (20 s): the default's consistency 0.55-0.76, period CV 0.23-0.48, speed CV
    0.14-0.52; 5 of the 16 fall, after 12.5-19.6 s, every one after 45 strides or
    more: the default's figures are its strides', fall or not."""
    chaotic, regular = (r.summary for r in default_and_regular)
    assert regular["status"] == "ok"
    assert chaotic["status"] in ("ok", "fell")
    assert len(default_and_regular[0].strides) >= 40
    assert regular["push_end_consistency"] >= 0.95
    assert regular["stride_period_cv"] < 0.1
    assert chaotic["push_end_consistency"] < 0.9
    assert chaotic["stride_period_cv"] > 0.15
    assert chaotic["stride_speed_cv"] > 0.05


def test_windowed_tracking_settles_where_single_strides_scatter():
    from mjbound.metrics.summary import SPEED_WINDOW_STRIDES, tracking_summary

    # strides alternate 0.8 and 1.2 m/s (each 0.25 s): no single stride is within
    # 10 % of 1.0 m/s, every 4-stride mean is exactly 1.0 m/s
    rows = [{"t_start": 0.25 * k, "t_end": 0.25 * (k + 1), "mean_speed_mps": v}
            for k, v in enumerate([0.8, 1.2] * 10)]
    s = tracking_summary(rows, "1.0")
    seg = s["segments"][0]
    assert s["settle_strides"] is None and seg["on_command_share"] == 0.0
    assert s["window_settle_strides"] == SPEED_WINDOW_STRIDES - 1
    # a slow drift out of the band at the end unsettles the windows too
    rows[-4:] = [dict(r, mean_speed_mps=0.5) for r in rows[-4:]]
    assert tracking_summary(rows, "1.0")["window_settle_strides"] is None
    assert tracking_summary(rows, "")["window_settle_strides"] is None


def test_analyze_stride_map_command(capsys):
    import json

    from mjbound.cli import main

    assert main(["analyze", "stride-map", "--runs", "6", "--duration", "10", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    linear, knn = report["models"]
    assert linear["method"] == "linear" and knn["method"] == "neighbours"
    assert linear["n_train"] >= 50 and linear["n_test"] >= 50
    assert 0 < linear["residual_share"] < 0.5
    assert 0 < linear["best_share_within_10pct"] <= 1
    assert report["undithered"]["status"] == "ok"
    assert report["undithered"]["push_ends"]["back"]["stances"] > 5
    for bad, message in ((["--runs", "1"], "--runs 1 must be at least 2"),
                         (["--dither", "0.5"], "--dither 0.5 must be in"),
                         (["--controller", "tracking", "--speed", "1.6"],
                          "identified on the open-loop controller")):
        assert main(["analyze", "stride-map", "--duration", "3", *bad]) == 2
        assert message in capsys.readouterr().err
