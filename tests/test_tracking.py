"""The tracking speed controller and its gait library."""

import json
import subprocess
import sys

import numpy as np
import pytest

from mjbound import config as cfg
from mjbound.analysis.contact_convergence import HARD_FLOOR
from mjbound.control import gait_library
from mjbound.control.base import STANCE
from mjbound.control.phase import PhaseDetector
from mjbound.robot.model import Layout, build_model, servo_gains
from mjbound.sim.batch import run_batch
from mjbound.sim.run import run
from mjbound.sim.setup import make_controller


def tracking(command: str, duration: float, **extra) -> cfg.RunConfig:
    """The tracking controller on the hard floor, where its library and gains were
    searched (on the foot pad it falls: docs/tracking/README.md)."""
    return cfg.replace(cfg.RunConfig(), {"scenario.controller": "tracking",
                                         "scenario.speed_command": command,
                                         "scenario.duration": duration, **HARD_FLOOR,
                                         **extra})


def late_speed(result, t0: float) -> float:
    return float(np.mean([r["mean_speed_mps"] for r in result.strides if r["t_start"] >= t0]))


def test_builtin_library_is_sorted_and_interpolates_between_entries():
    speeds, values = gait_library.load("builtin")
    assert len(speeds) >= 3 and np.all(np.diff(speeds) > 0)
    assert values.shape == (len(speeds), len(gait_library.FIELDS))
    s, v = gait_library.stack(["builtin", "builtin"])
    at = gait_library.interpolate(s, v, np.array([speeds[1], 0.5 * (speeds[1] + speeds[2])]))
    np.testing.assert_allclose(at[0], values[1])
    np.testing.assert_allclose(at[1], 0.5 * (values[1] + values[2]))
    outside = gait_library.interpolate(s, v, np.array([0.0, 9.0]))
    np.testing.assert_allclose(outside, [values[0], values[-1]])  # flat beyond the ends


def test_library_holds_its_base_gait_with_the_papers_torques():
    """One entry is the base set-up's own gait (posture from the library's base, the
    paper's torques), and a tracking run simulates that base, not the config's."""
    speeds, values = gait_library.load("builtin")
    config = gait_library.resolve(cfg.replace(cfg.RunConfig(),
                                              {"scenario.controller": "tracking"}))
    row = [getattr(config.gait, f.split(".")[1]) for f in gait_library.FIELDS]
    assert any(np.allclose(r, row) for r in values)
    base = gait_library._read("builtin")["base"]
    for name, value in base.items():
        section, field = name.split(".")
        assert getattr(getattr(config, section), field) == value, name
    own = cfg.replace(cfg.RunConfig(), {"scenario.controller": "tracking",
                                        "tracking.base": "config"})
    assert gait_library.resolve(own) == own
    open_loop = cfg.RunConfig()
    assert gait_library.resolve(open_loop) == open_loop


def test_bad_library_file_is_refused(tmp_path):
    bad = tmp_path / "lib.json"
    bad.write_text(json.dumps({"entries": [{"speed": 1.0, "values": {}}]}))
    with pytest.raises(cfg.ConfigError, match="every entry needs a speed and values"):
        gait_library.load(str(bad))
    proc = subprocess.run([sys.executable, "-m", "mjbound", "run", "--controller", "tracking",
                           "--speed", "1.5", "--set", "tracking.library=/nope.json",
                           "--out", str(tmp_path / "out")], capture_output=True, text=True)
    assert proc.returncode == 2
    assert "tracking.library '/nope.json': no such file" in proc.stderr
    assert not (tmp_path / "out").exists()


def _controller(configs):
    model = build_model(configs[0])
    layout = Layout.of(model)
    kp = np.repeat(servo_gains(model)[0][None], len(configs), axis=0)
    return model, layout, make_controller(configs, layout, kp)


def _two_at_home(configs, contact: bool):
    """Controller, detector (both toes down or both up), state and the home state at
    1.5 m/s for two simulations."""
    model, layout, ctl = _controller(configs)
    det = PhaseDetector.create(*(np.full(2, x) for x in (20, 5, 0, 0, 0, 0)),
                               initial_contact=np.full((2, 2), contact))
    state = ctl.reset(np.zeros(2), det)
    qpos = np.tile(model.keyframe("home").qpos, (2, 1))
    qvel = np.zeros((2, model.nv))
    qvel[:, layout.rootx_dof] = 1.5
    return model, layout, ctl, det, state, qpos, qvel


def test_uphill_stance_hips_add_the_weights_share_along_the_slope():
    configs = [tracking("1.5", 1.0, **{"scenario.incline": a}) for a in (0.0, 0.1)]
    model, layout, ctl, det, state, qpos, qvel = _two_at_home(configs, contact=True)
    out = ctl(np.zeros(2), qpos, qvel, det, state).copy()
    assert (state.mode == STANCE).all()
    mass = sum(model.body_mass)
    extra = -(out[1, layout.hip_act] - out[0, layout.hip_act])  # hip torque sweeping back
    np.testing.assert_allclose(extra, mass * 9.81 * np.sin(0.1) * ctl.leg_length[1], rtol=1e-6)


def test_attitude_foot_placement_follows_the_pitch_through_the_swing():
    """touchdown angle = the one placed at lift-off + k_theta theta + k_omega theta_dot,
    per leg, recomputed every tick (continuous in the state)."""
    gains = {"tracking.back_touchdown_pitch_gain": 0.2,
             "tracking.front_touchdown_pitch_gain": -0.1,
             "tracking.back_touchdown_pitch_rate_gain": 0.01,
             "tracking.front_touchdown_pitch_rate_gain": 0.03}
    configs = [tracking("1.5", 1.0), tracking("1.5", 1.0, **gains)]
    model, layout, ctl, det, state, qpos, qvel = _two_at_home(configs, contact=False)
    for pitch, rate in ((0.1, -2.0), (-0.05, 1.5)):
        qpos[:, layout.pitch], qvel[:, layout.pitch_dof] = pitch, rate
        ctl(np.full(2, 0.01), qpos, qvel, det, state)
        offset = state.touchdown_angle[1] - state.touchdown_angle[0]
        np.testing.assert_allclose(offset, [0.2 * pitch + 0.01 * rate,
                                            -0.1 * pitch + 0.03 * rate], atol=1e-12)


def test_hop_regulation_scales_the_knee_thrust_by_the_landing_speed():
    """Each stance's knee torque is scaled by 1 + k (v_td + v_ref), v_td the hip's
    normal velocity at touchdown (frozen through the stance)."""
    gains = {"tracking.back_thrust_gain": 1.0, "tracking.front_thrust_gain": 0.5,
             "tracking.back_landing_speed": 0.4, "tracking.front_landing_speed": 0.6}
    configs = [tracking("1.5", 1.0), tracking("1.5", 1.0, **gains)]
    model, layout, ctl, det, state, qpos, qvel = _two_at_home(configs, contact=False)
    qvel[:, layout.rootz_dof], qvel[:, layout.pitch_dof] = -0.8, 0.5
    ctl(np.full(2, 0.01), qpos, qvel, det, state)  # in flight: the factor follows
    half = configs[0].robot.hip_spacing / 2
    v_hip = np.array([-0.8 - half * 0.5, -0.8 + half * 0.5])  # pitch 0 at home
    np.testing.assert_allclose(ctl.thrust[1], 1 + np.array([1.0, 0.5]) * (v_hip + [0.4, 0.6]))
    np.testing.assert_allclose(ctl.thrust[0], 1.0)
    state.mode[:] = STANCE  # in stance it is frozen, whatever the velocity
    det.contact[:] = True
    frozen = ctl.thrust.copy()
    qvel[:, layout.rootz_dof] = 0.3
    u = ctl(np.full(2, 0.02), qpos, qvel, det, state)
    np.testing.assert_array_equal(ctl.thrust, frozen)
    np.testing.assert_allclose(u[1, layout.knee_act] / u[0, layout.knee_act], frozen[1],
                               rtol=1e-12)


#: Commands of the flat tracking statistics (m/s), and starts per command.
COMMANDS, STARTS = (1.0, 1.6, 2.0), 8


def _starts(config: cfg.RunConfig, n: int = STARTS) -> list[cfg.RunConfig]:
    """n copies of a config, their starts 1e-9 m/s apart (the first one its own)."""
    v0 = config.scenario.initial_speed
    return [cfg.replace(config, {"scenario.initial_speed": v0 + k * 1e-9}) for k in range(n)]


#: Per command (m/s): how far the mean over its starts may be from it.
TOLERANCE = {1.0: 0.15, 1.6: 0.10, 2.0: 0.10}


def test_holds_its_command_on_average_from_most_starts():
    """10 s on flat ground at each command from 8 starts 1e-9 m/s apart, one batch (one
    test, so that one worker runs it). The gait is chaotic: one run's fate turns on the
    last bits of its start (a machine's rounding), so each figure is over the starts.

    Falls: of 16 starts, 1 falls at 1.0 m/s, 2 at 1.6 and 2 at 2.0 (an earlier count
    over 16: 0, 3 and 2), a rate near 10 %: at 15 % 9 falls of 24 come once in 170
    draws, 6 of one command's 8 once in 4000.
    Speed: the mean of the strides after 3 s, averaged over the starts that run the
    10 s, is within 10 % of the command (15 % at 1.0 m/s), and no start runs at less
    than 0.6 of it (each stride is not on command: see the xfail below). Over 16
    starts, per start: 0.92-1.04 m/s at 1.0, but for 2 starts that settle into a
    slower bound at 0.73-0.76 m/s (the mean of 8 starts with 4 of those is still
    within 15 %); 1.52-1.68 at 1.6, one at 1.41; 1.78-1.98 at 2.0."""
    results = run_batch([c for v in COMMANDS for c in _starts(tracking(str(v), 10.0))],
                        nthread=2, energetics=False)
    runs = {v: results[i * STARTS:(i + 1) * STARTS] for i, v in enumerate(COMMANDS)}
    held = {v: [r for r in rs if r.summary["status"] == "ok"] for v, rs in runs.items()}
    counts = {v: len(rs) for v, rs in held.items()}
    assert sum(counts.values()) >= 16 and min(counts.values()) >= 3, counts
    for command, rs in held.items():
        late = [late_speed(r, 3.0) for r in rs]
        assert np.mean(late) == pytest.approx(command, rel=TOLERANCE[command]), (command, late)
        assert min(late) > 0.6 * command, (command, late)


@pytest.fixture(scope="module")
def uphill_tracking():
    """The tracking controller at 1.8 m/s up the paper's incline, 10 s."""
    return run(tracking("1.8", 10.0, **{"scenario.incline": 0.1}))


def test_tracking_bounds_up_the_papers_incline(uphill_tracking):
    """Uphill at 1.8 m/s the tracking controller runs the 10 s and keeps bounding, short
    of the command (docs/tracking). Over 8 starts 1e-9 m/s apart: all run, 41-45
    cycles, 1.16-1.34 m/s after 3 s (mean 1.23, spread 0.056)."""
    r = uphill_tracking
    assert r.summary["status"] == "ok"
    assert r.summary["cycles"] >= 10
    assert late_speed(r, 3.0) > 1.0


@pytest.mark.xfail(strict=True, reason="uphill the gains tuned on flat ground fall short: "
                   "1.8 m/s commanded runs at 1.2 m/s (docs/tracking/README.md)")
def test_tracking_holds_its_command_up_the_papers_incline(uphill_tracking):
    assert late_speed(uphill_tracking, 3.0) == pytest.approx(1.8, rel=0.10)


def test_open_loop_bounds_up_the_papers_incline():
    """Touchdown angles from the vertical (gait.touchdown_frame=gravity) keep the
    paper's open loop moving uphill; from the ground normal it slides back down and
    falls. On the foot pad, over 8 starts 1e-9 m/s apart: every start runs the 10 s,
    at 0.61-0.75 m/s after 3 s (mean 0.68), against -0.87 m/s from the ground normal,
    every start falling within 4 s."""
    uphill = run(cfg.replace(cfg.RunConfig(), {"scenario.incline": 0.1}))
    assert uphill.summary["status"] == "ok" and uphill.summary["cycles"] >= 10
    assert late_speed(uphill, 3.0) > 0.5
    ground = run(cfg.replace(cfg.RunConfig(), {"scenario.incline": 0.1,
                                               "gait.touchdown_frame": "ground"}))
    assert late_speed(ground, 3.0) < 0.5 * late_speed(uphill, 3.0)


@pytest.mark.xfail(strict=True, reason="the tracking target: per-stride speed settles within +-10 % "
                   "in 4 strides after each step (8 from the start) - not met; see "
                   "docs/tracking/README.md")
def test_speed_control_scenario_settles_every_stride_within_10_percent():
    """From 8 starts 1e-9 m/s apart: no start's first segment settles, the second
    settles in 13-14 strides from 2 of them."""
    r = run(tracking("2.5@0,1.6@6.2", 12.0))  # the paper's schedule
    segs = r.summary["tracking_segments"]
    assert r.summary["status"] == "ok"
    assert segs[0]["settle_strides"] is not None and segs[0]["settle_strides"] <= 8
    assert segs[1]["settle_strides"] is not None and segs[1]["settle_strides"] <= 4


def test_speed_control_scenario_follows_the_papers_step_down():
    """The tracking controller on the paper's schedule (2.5 m/s, then 1.6 from 6.2 s;
    12 s) from 8 starts 1e-9 m/s apart, one batch. Measured over 8 (one of which fell at 10.6 s): the
    strides from 3 s to the step run at 1.76-2.20 m/s per start (mean 1.96; the open
    loop never gets past 1.5), those from 8 s at 1.54-1.73 (mean 1.64), 0.17-0.59 m/s
    slower. The figures are means over the starts' strides, fallen ones' included."""
    speed_control = run_batch(_starts(tracking("2.5@0,1.6@6.2", 12.0)), nthread=2,
                              energetics=False)
    ran = [r for r in speed_control if r.summary["status"] == "ok"]
    assert len(ran) >= STARTS / 2
    assert all(r.summary["duration_s"] == pytest.approx(12.0) for r in ran)
    fast = [np.mean([x["mean_speed_mps"] for x in r.strides if 3.0 <= x["t_start"] < 6.2])
            for r in speed_control]
    slow = [np.mean([x["mean_speed_mps"] for x in r.strides if 8.0 <= x["t_start"]])
            for r in speed_control if r.summary["t_end_s"] > 9.0]
    assert np.mean(fast) > 1.75
    assert np.mean(slow) == pytest.approx(1.6, rel=0.10)
    assert np.mean(fast) - np.mean(slow) > 0.15


def test_paper_pd_runs_the_papers_schedule_to_the_end():
    r = run(tracking("2.5@0,1.6@6.2", 12.0, **{"scenario.controller": "paper-pd"}))
    assert r.summary["status"] == "ok" and r.summary["t_end_s"] == pytest.approx(12.0)
