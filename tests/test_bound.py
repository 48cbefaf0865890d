"""The bound controller: registered and configured, within its actuator limits, and a
regular true bound at its design speed (the short version of docs/bound.md's rows)."""

import numpy as np
import pytest

from mjbound import config as cfg
from mjbound.config.scenarios import SCENARIOS
from mjbound.control import registry
from mjbound.control.base import PUSH_END_BIT
from mjbound.metrics.contact import strikes
from mjbound.robot.model import Layout
from mjbound.sim.run import run
from mjbound.sim.setup import prepare

SPEED = 1.0


def bound_config(speed=SPEED, duration=6.0, **values):
    """The `bound` scenario at a constant command."""
    return cfg.replace(cfg.RunConfig(), {
        **SCENARIOS["bound"], "scenario.speed_command": repr(speed),
        "scenario.initial_speed": speed, "scenario.duration": duration, **values})


@pytest.fixture(scope="module")
def bounding():
    return run(bound_config(), energetics=True)


def test_the_bound_controller_is_registered_with_its_fields():
    assert "bound" in registry.names()
    assert registry.get("bound").uses_speed_command
    names = {f"bound.{k}" for k in cfg.BoundGains.__dataclass_fields__}
    assert {"bound.touchdown_knee", "bound.apex_height", "bound.sweep_integral_gain"} <= names
    assert "bound.touchdown_knee" in {f["name"] for f in cfg.describe_fields()}


def test_a_bound_run_ticks_fast_and_the_model_holds_its_torque_limits():
    config, model = prepare(bound_config())
    assert config.solver.control_period == 0.0005
    assert np.allclose(Layout.of(model).torque_limit, [[50.0, 100.0], [50.0, 100.0]])
    # a lower limit the user set is kept
    lower, _ = prepare(bound_config(**{"robot.hip_torque_limit": 30.0}))
    assert lower.robot.hip_torque_limit == 30.0 and lower.robot.knee_torque_limit == 100.0


def test_every_torque_is_within_the_hips_50_and_knees_100_newton_metres(bounding):
    log = bounding.log
    names = list(log["actuator_names"])
    ctrl = log["ctrl"]
    for joint, limit in (("hip", 50.0), ("knee", 100.0)):
        motors = [i for i, n in enumerate(names) if n.endswith(f"_{joint}")]
        assert len(motors) == 2
        peak = np.abs(ctrl[:, motors]).max()
        assert 0.5 * limit < peak <= limit + 1e-9, (joint, peak)
    servos = [i for i, n in enumerate(names) if "servo" in n]
    assert servos and np.all(ctrl[:, servos] == 0.0)


def test_at_its_design_speed_it_bounds_regularly_on_command(bounding):
    s = bounding.summary
    assert s["status"] == "ok"
    late = np.array([x["mean_speed_mps"] for x in bounding.strides])[7:]
    assert len(late) >= 8
    assert np.all(np.abs(late / SPEED - 1) <= 0.05), late
    assert abs(late.mean() / SPEED - 1) <= 0.02
    # the summary's CVs count from the first quarter, inside the start's transient here
    period = np.array([x["duration_s"] for x in bounding.strides])[7:]
    assert period.std() / period.mean() <= 0.02
    assert late.std() / late.mean() <= 0.02
    assert s["bound_cycle_fraction"] == 1.0
    assert s["swing_strikes"] == 0 and not strikes(bounding.log)
    assert s["median_swing_clearance_m"] >= 0.02
    lower = min(bounding.log["back_spring_length"].min(),
                bounding.log["front_spring_length"].min())
    assert lower > cfg.RunConfig().robot.lower_link_min_length + 0.002
    assert s["max_toe_penetration_m"] < 0.003


def test_every_stance_ends_by_the_spring_rule_or_the_toe_leaving(bounding):
    ends = bounding.log["push_end"]
    seen = set(np.unique(ends[ends > 0]).tolist())
    assert PUSH_END_BIT["spring_extended"] in seen
    assert seen <= {PUSH_END_BIT["spring_extended"], PUSH_END_BIT["left_ground"]}


def test_the_speed_feedback_holds_the_command_off_the_design_speed():
    """At 0.8 m/s the searched sweep feedback holds the command; without it the same
    gait runs off it (the feedback acts, with the right sign)."""
    # the 1.0 m/s set alone (no schedule), 0.2 m/s off its design speed
    on = run(bound_config(0.8, 4.0, **{"bound.schedule": "none"}))
    off = run(bound_config(0.8, 4.0, **{"bound.schedule": "none",
                                          "bound.sweep_integral_gain": 0.0,
                                          "bound.sweep_speed_gain": 0.0}))
    assert on.summary["status"] == "ok"
    late = np.array([x["mean_speed_mps"] for x in on.strides])[7:]
    assert np.all(np.abs(late / 0.8 - 1) <= 0.05), late
    err_off = abs(off.summary["mean_speed_mps"] / 0.8 - 1) if off.summary["status"] == "ok" else 1
    assert abs(on.summary["mean_speed_mps"] / 0.8 - 1) < err_off


def test_the_memory_is_logged_restored_and_part_of_the_return_map(bounding, tmp_path):
    from mjbound.analysis.periodic import Coordinates
    from mjbound.control.bound import BoundController

    config, model = prepare(bound_config())
    co = Coordinates.of(config, model)
    assert co.names[-len(BoundController.memory_names):] == [
        f"memory:{m}" for m in BoundController.memory_names]
    assert len(co.scale) == len(co.names)
    memory = bounding.log["controller_memory"]
    assert memory.shape == (len(bounding.log["time"]), len(BoundController.memory_names))
    assert np.isfinite(memory[1:]).all()
    # the filtered speed it carries is the run's speed, low-passed
    assert abs(memory[-2000:, 0].mean() - SPEED) < 0.05
    # a run started with a memory starts from it
    from mjbound.sim.batch import run_batch
    i = len(memory) // 2
    qpos, qvel = bounding.log["qpos"][i], bounding.log["qvel"][i]
    mode = bounding.log["leg_mode"][i]
    short = cfg.replace(config, {"scenario.duration": 0.01})
    (r,) = run_batch([short], initial=[(qpos, qvel, mode, memory[i])])
    first = r.log["controller_memory"][0]
    # filters, estimates, integral and ramp are held through a tick of zero length
    assert np.array_equal(first[:7], memory[i][:7])


def test_a_schedule_interpolates_its_fields_at_the_command(tmp_path):
    import json

    from mjbound.control import bound_schedule
    from mjbound.errors import ConfigError

    path = tmp_path / "schedule.json"
    path.write_text(json.dumps({"points": [
        {"speed": 0.5, "values": {"bound.pitch_kp": 10.0, "bound.back_thrust": 0.2}},
        {"speed": 1.5, "values": {"bound.pitch_kp": 30.0, "bound.back_thrust": 0.4}}]}))
    fields, speeds, values = bound_schedule.load(str(path))
    assert fields == ("back_thrust", "pitch_kp")
    table = bound_schedule.interpolate(speeds, values, np.array([0.0, 1.0, 2.0]))
    assert np.allclose(table, [[0.2, 10.0], [0.3, 20.0], [0.4, 30.0]])
    assert bound_schedule.values_at(str(path), 1.0) == pytest.approx(
        {"bound.back_thrust": 0.3, "bound.pitch_kp": 20.0})
    # in a run, the controller's gains follow the ramped command
    from mjbound.sim.loop import SingleBackend, Loop
    config, model = prepare(bound_config(1.0, 0.01, **{"bound.schedule": str(path)}))
    loop = Loop([config], SingleBackend(model), model)
    loop.tick()
    assert np.isclose(loop.controller.pitch_kp[0, 0], 20.0)
    assert np.isclose(loop.controller.thrust0[0, 0], 0.3)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"points": [{"speed": 1.0, "values": {"robot.spring_k": 1.0}}]}))
    with pytest.raises(ConfigError, match="not a bound field a schedule can set"):
        prepare(bound_config(**{"bound.schedule": str(bad)}))
    with pytest.raises(ConfigError, match="no such file"):
        prepare(bound_config(**{"bound.schedule": str(tmp_path / "missing.json")}))


def test_the_builtin_schedule_bounds_regularly_at_its_slowest_point():
    from mjbound.control import bound_schedule

    fields, speeds, _ = bound_schedule.load("builtin")
    assert speeds[0] == 0.5 and len(speeds) >= 3 and "pitch_kp" in fields
    r = run(bound_config(0.5, 6.0))
    late = np.array([x["mean_speed_mps"] for x in r.strides])[7:]
    assert r.summary["status"] == "ok" and len(late) >= 8
    assert np.all(np.abs(late / 0.5 - 1) <= 0.05), late
    assert r.summary["swing_strikes"] == 0 and r.summary["bound_cycle_fraction"] == 1.0


def _search_tool():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "scripts" / "tools" / "search_bound.py"
    spec = importlib.util.spec_from_file_location("search_bound", path)
    search = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(search)
    return search


def test_the_search_counts_strides_off_the_band_and_draws_unseen_starts():
    search = _search_tool()
    # 20 strides of 1 s, at the command but for strides 3, 10 and 11 (0-based)
    speeds = np.full(20, 1.5)
    speeds[[3, 10, 11]] = [1.2, 1.7, 1.3]
    strides = [{"t_start": float(i), "mean_speed_mps": float(v)} for i, v in enumerate(speeds)]
    assert search.band_miss(strides, 1.5, None) == pytest.approx(2 / 13)  # from the 8th
    # a shove at 9 s: the 6 strides from it (9-14) do not count
    assert search.band_miss(strides, 1.5, 9.0) == 0.0
    assert search.band_miss(strides[:5], 1.5, None) == 0.0
    starts = search.random_starts(1.5, 8, seed=1)
    assert starts == search.random_starts(1.5, 8, seed=1)
    speed = np.array([s["scenario.initial_speed"] for s in starts])
    rate = np.array([s["scenario.initial_pitch_rate"] for s in starts])
    assert np.all((speed >= 1.0) & (speed <= 2.0)) and np.all((rate >= -1) & (rate <= 2))
    # the report's draws (seed 0, as scripts/tools/robustness.py) are not the search's
    rng = np.random.default_rng(0)
    report = [float(rng.uniform(1.0, 2.0)) for _ in range(1)]
    assert not np.isclose(speed[0], report[0])


def test_the_schedule_the_search_and_the_controller_name_the_same_fields():
    from mjbound.control import bound, bound_schedule

    search = _search_tool()
    assert set(bound_schedule.SCHEDULED) == set(bound._ATTR) == set(search.BOX)
    assert set(bound_schedule.SCHEDULED) <= set(cfg.BoundGains.__dataclass_fields__)
    # every packaged schedule sets the searched fields, at its searched commands
    for name in bound_schedule.PACKAGED:
        fields, speeds, _ = bound_schedule.load(name)
        assert set(fields) == set(bound_schedule.SCHEDULED), name
        assert speeds[0] == 0.5 and 1.5 in speeds, name


def test_the_latched_bound_does_not_chatter_where_the_switched_thrust_does():
    """The default thrust, switched on the spring's extension, flips the stance knee
    between +-100 N m from one tick to the next about the spring's turn (the thrust
    itself compresses the spring). The `bound-latched` scenario (thrust latched from the
    first extension to the stance's end, switching dated, its own schedule) bounds
    regularly at 1.0 m/s with no flip."""
    from mjbound.metrics.chatter import limit_flips

    switched = run(bound_config(1.0, 3.0)).log
    latched = run(cfg.replace(cfg.RunConfig(), {
        **SCENARIOS["bound-latched"], "scenario.duration": 4.0}))
    assert limit_flips(switched) >= 10
    assert latched.summary["status"] == "ok" and limit_flips(latched.log) == 0
    assert latched.summary["stride_period_cv"] < 0.02
    assert abs(latched.summary["mean_speed_mps"] - 1.0) < 0.05


def test_dated_switching_ends_stances_by_the_spring_or_its_backstop_within_ticks():
    from mjbound.sim.loop import Loop
    from mjbound.sim.loop import SingleBackend

    config, model = prepare(bound_config(duration=1.5, **{"bound.switching": "blended"}))
    loop = Loop([config], SingleBackend(model), model)
    h = config.solver.control_period
    offsets, modes, ends = [], set(), set()
    last = loop.state.mode.copy()
    while True:
        t = float(loop.backend.time[0])  # the tick's time (tick() steps past it)
        if not loop.tick(step=loop.k < loop.nticks):
            break
        changed = loop.state.mode[0] != last[0]
        for leg in np.flatnonzero(changed):
            offsets.append(t - float(loop.state.t_switch[0, leg]))
        modes |= set(loop.state.mode[0].tolist())
        ends |= set(loop.state.push_end[0][loop.state.push_end[0] != 0].tolist())
        last = loop.state.mode.copy()
        if loop.k > loop.nticks:
            break
    offsets = np.array(offsets)
    assert len(offsets) >= 8
    # each change dated within the tick that saw it, most of them strictly inside
    assert np.all((offsets >= 0) & (offsets <= h + 1e-12))
    assert np.mean((offsets > 1e-9) & (offsets < h - 1e-9)) > 0.5
    assert 2 not in modes  # no UNLOAD: the leg swings from the spring's end on
    assert PUSH_END_BIT["spring_extended"] in ends
    assert ends <= {PUSH_END_BIT["spring_extended"], PUSH_END_BIT["overdue"]}


def test_the_latched_bound_keeps_its_gait_under_small_gain_changes():
    """The latched variant at 1.5 m/s on its schedule's gains, bound.speed_gain moved by
    up to +-0.002 (the scale at which the chattering default's fate flips,
    docs/bound.md): every run bounds on at the command with the same regularity."""
    from mjbound.control import bound_schedule
    from mjbound.sim.batch import run_batch

    held = bound_schedule.values_at("latched", 1.5)
    k0 = held["bound.speed_gain"]
    configs = [bound_config(1.5, 5.0, **{"bound.switching": "blended",
                                         "bound.thrust_onset": "latched", **held,
                                         "bound.schedule": "none",
                                         "bound.speed_gain": k0 + d})
               for d in (-0.002, 0.0007, 0.002)]
    results = run_batch(configs, nthread=2)
    speeds = []
    for r in results:
        assert r.summary["status"] == "ok"
        late = np.array([x["mean_speed_mps"] for x in r.strides[7:]])  # from the 8th
        assert len(late) >= 5 and late.std() / late.mean() < 0.01, late
        speeds.append(late.mean())
    assert np.ptp(speeds) < 0.01 and abs(np.mean(speeds) - 1.5) < 0.02


def _stances(log, leg):
    """(start, end) times of each complete stance of one leg in a log."""
    t, s = log["time"], (log["leg_mode"][:, leg] == 1).astype(int)
    d = np.diff(s)
    on, off = t[1:][d == 1], t[1:][d == -1]
    off = off[off > on[0]] if len(on) else off
    n = min(len(on), len(off))
    return np.column_stack([on[:n], off[:n]])


def test_a_dated_stance_the_spring_does_not_end_ends_at_its_backstop():
    """bound.stance_limit ends a dated stance after that many of the leg's measured
    stance times, recorded as 'overdue'; 0 never does, and tick switching ignores it."""
    latched = {"bound.switching": "blended", "bound.thrust_onset": "latched",
               "bound.schedule": "latched"}
    tight = run(bound_config(duration=1.5, **latched, **{"bound.stance_limit": 0.6}))
    off = run(bound_config(duration=1.5, **latched, **{"bound.stance_limit": 0.0}))
    h = tight.config.bound.control_period
    ts = tight.log["controller_memory"][:, 1:3]
    for leg in (0, 1):
        st = _stances(tight.log, leg)
        assert len(st) >= 3
        # the limit is read at the tick, from the stance time filtered before the end
        limit = 0.6 * np.interp(st[:, 1] - h, tight.log["time"], ts[:, leg])
        assert np.all(st[:, 1] - st[:, 0] <= limit + 2 * h), (st, limit)
    overdue = PUSH_END_BIT["overdue"]
    assert np.any(tight.log["push_end"] & overdue)
    assert not np.any(off.log["push_end"] & overdue)
    ticked = run(bound_config(duration=1.0, **{"bound.stance_limit": 0.3}))
    assert not np.any(ticked.log["push_end"] & overdue)


def test_a_batch_mixing_dated_and_tick_switching_equals_each_single_run():
    from mjbound.sim.batch import run_batch

    configs = [bound_config(duration=1.0, **{"bound.switching": s, "bound.thrust_onset": o})
               for s, o in (("blended", "latched"), ("tick", "extending"))]
    batch = run_batch(configs, nthread=2)
    for c, b in zip(configs, batch):
        single = run(c)
        for key in ("qpos", "qvel", "ctrl", "leg_mode"):
            assert np.array_equal(single.log[key], b.log[key]), key


def test_the_latched_bound_clips_its_speed_integral_so_a_shove_does_not_wind_it_up():
    """A backward shove of 0.5 m/s at 1.5 m/s: with the integral clipped as the
    bound-latched scenario clips it (10 % above its steady value), the strides after
    the recovery stay within 5 % of the command; unclipped (1 m) the integral fills
    to several times its steady value and the strides overshoot by more than 10 %."""
    from mjbound.control.bound import BoundController
    from mjbound.sim.batch import run_batch

    e_col = BoundController.memory_names.index("speed_integral")
    base = cfg.replace(cfg.RunConfig(), {
        **SCENARIOS["bound-latched"], "scenario.speed_command": "1.5",
        "scenario.initial_speed": 1.5, "scenario.duration": 9.0,
        "scenario.push_time": 4.0, "scenario.push_speed": -0.5})
    clip = base.bound.speed_integral_limit
    assert 0.1 < clip < 0.2
    clipped, wound = run_batch([base, cfg.replace(base, {"bound.speed_integral_limit": 1.0})],
                               nthread=2)
    after = {}
    for name, r in (("clipped", clipped), ("wound", wound)):
        assert r.summary["status"] == "ok"
        after[name] = np.array([x["mean_speed_mps"] for x in r.strides if x["t_start"] >= 4.0])
        assert len(after[name]) >= 10
    assert after["clipped"][0] < 0.8 * 1.5 and after["wound"][0] < 0.8 * 1.5  # the shove
    assert np.all(np.abs(after["clipped"][3:] / 1.5 - 1) <= 0.05), after["clipped"]
    assert after["wound"].max() > 1.10 * 1.5, after["wound"]
    e_clipped = clipped.log["controller_memory"][:, e_col]
    e_wound = wound.log["controller_memory"][:, e_col]
    assert e_clipped.min() >= -clip - 1e-12
    assert e_wound.min() < -3 * clip


@pytest.mark.parametrize("mode", [0, 1])  # swing (toes 1 cm up), stance (pressed 4 mm in)
def test_with_its_pds_in_the_servos_each_joint_feels_the_law_s_torque_at_the_tick(mode):
    """The same first tick from the same state, its PDs held or carried by the servos:
    the torque each joint feels (the motor's command less the servo's share) is the
    same, and a servo carries it."""
    import mujoco

    from mjbound.robot.model import initial_state
    from mjbound.sim.loop import Loop, SingleBackend

    felt, shares = {}, {}
    for pds in ("controller", "servos"):
        config, model = prepare(bound_config(**{
            **SCENARIOS["bound-latched"], "scenario.speed_command": "1.5",
            "bound.joint_pds": pds, "gait.servo_frequency": 40.0}))
        ly = Layout.of(model)
        qpos, qvel = initial_state(model, config)
        qpos[ly.rootz] -= 0.014 * mode
        loop = Loop([config], SingleBackend(model), model,
                    initial=[(qpos, qvel, np.full(2, mode))])
        loop.state.t_switch[:] = 0.0  # the mode just began: no stance end is due
        loop.tick(step=False)
        data = loop.backend.data
        mujoco.mj_forward(model, data)
        felt[pds] = data.qfrc_actuator[np.r_[ly.hip_dof, ly.knee_dof]].copy()
        shares[pds] = data.ctrl[np.r_[ly.hip_servo, ly.knee_servo]].copy()
        assert (loop.state.mode == mode).all()
    assert np.abs(felt["controller"]).max() > 1.0
    assert np.allclose(felt["servos"], felt["controller"], rtol=0, atol=1e-9)
    assert np.all(shares["controller"] == 0.0)
    assert np.all((shares["servos"] >= 0) & (shares["servos"] <= 1))
    assert shares["servos"][2:].min() > 0.01  # the knees' PDs are carried


def test_with_its_pds_in_the_servos_the_motor_command_stays_inside_its_range():
    r = run(bound_config(**{
        **SCENARIOS["bound-latched"], "scenario.speed_command": "1.5",
        "scenario.initial_speed": 1.5, "scenario.duration": 1.5, "bound.joint_pds": "servos",
        "bound.control_period": 0.005, "gait.servo_frequency": 40.0}))
    names = list(r.log["actuator_names"])
    motors = [i for i, n in enumerate(names) if n.endswith(("_hip", "_knee"))]
    servos = [i for i, n in enumerate(names) if "servo" in n]
    ctrl = r.log["ctrl"]
    assert np.abs(ctrl[:, motors]).max() <= 0.95 * 2000 + 1e-9
    assert ctrl[:, servos].min() >= 0 and ctrl[:, servos].max() <= 1
    assert (ctrl[:, servos] > 0).mean() > 0.5


def _touchdown_errors(dating: str) -> np.ndarray:
    from mjbound.analysis.touchdown import touchdown_errors

    return touchdown_errors(bound_config(1.5, 3.0, **{
        **SCENARIOS["bound-latched"], "scenario.speed_command": "1.5",
        "scenario.duration": 3.0, "bound.control_period": 0.005,
        "bound.touchdown_dating": dating}))


def test_at_a_slow_tick_the_toe_dates_a_touchdown_closer_than_the_force():
    """The touch force jumps from 0 to kN within a physics step or two, so its crossing
    dates a touchdown only to the tick (errors up to its 5 ms); the toe's height,
    extrapolated from the last two ticks, dates most within a millisecond (a toe that
    grazed the ground the tick before falls back to the force)."""
    force, toe = _touchdown_errors("force"), _touchdown_errors("toe")
    assert len(force) >= 10 and len(toe) >= 10
    assert np.median(toe) <= 0.0015, toe
    assert np.median(force) >= 2 * np.median(toe), (force, toe)


def test_at_200_hz_with_its_pds_in_the_servos_it_bounds_regularly_on_command():
    """The bound-200hz scenario at its 1.5 m/s point: the short version of its row."""
    config = cfg.replace(cfg.RunConfig(), {
        **SCENARIOS["bound-200hz"], "scenario.speed_command": "1.5",
        "scenario.initial_speed": 1.5, "scenario.duration": 12.0})
    r = run(config)
    assert r.config.solver.control_period == 0.005 and r.config.substeps == 20
    s = r.summary
    assert s["status"] == "ok"
    late = np.array([x["mean_speed_mps"] for x in r.strides])[7:]
    period = np.array([x["duration_s"] for x in r.strides])[7:]
    assert len(late) >= 15
    assert np.all(np.abs(late / 1.5 - 1) <= 0.05), late
    assert abs(late.mean() / 1.5 - 1) <= 0.02
    assert period.std() / period.mean() <= 0.02 and late.std() / late.mean() <= 0.02
    assert s["swing_strikes"] == 0 and s["bound_cycle_fraction"] == 1.0
    assert s["median_swing_clearance_m"] >= 0.02


def test_at_200_hz_a_step_is_followed_with_the_feedback_on_the_ramped_command():
    """bound-200hz compares the speed with the command ramped at 0.5 m/s^2: after a step
    from 1.0 to 2.0 m/s it bounds on, near its hip-limited 1.85 m/s at 2.0; with the
    feedback on the command itself its hips saturate and it falls."""
    def step(reference):
        return run(cfg.replace(cfg.RunConfig(), {
            **SCENARIOS["bound-200hz"], "scenario.speed_command": "1.0@0,2.0@3",
            "scenario.initial_speed": 1.0, "scenario.duration": 9.0,
            "bound.speed_reference": reference}))
    ramped = step("ramped")
    assert ramped.summary["status"] == "ok"
    late = np.array([x["mean_speed_mps"] for x in ramped.strides if x["t_start"] >= 7.0])
    assert len(late) >= 3 and late.min() >= 1.75, late
    assert step("command").summary["status"] == "fell"


def test_the_search_prices_each_strike_per_cycle_at_its_weight():
    search = _search_tool()
    run = {"status": "ok", "t_end_s": 30.0, "cycles": 80, "stride_period_cv": 0.003,
           "stride_speed_cv": 0.002, "mean_speed_mps": 1.0, "swing_strikes": 0,
           "bound_cycle_fraction": 1.0, "double_stance_fraction": 0.0}
    clean = search.cost(run, 1.0, 30.0, 3.0, 5.0)
    assert clean == pytest.approx(0.005)
    struck = {**run, "swing_strikes": 2}
    assert search.cost(struck, 1.0, 30.0, 3.0, 5.0) - clean == pytest.approx(0.05 * 2 / 80)
    assert (search.cost(struck, 1.0, 30.0, 3.0, 5.0, strike_weight=2.0) - clean
            == pytest.approx(2.0 * 2 / 80))
    # a knee flip is priced as a strike
    assert search.cost(run, 1.0, 30.0, 3.0, 5.0, 2, 2.0) - clean == pytest.approx(2.0 * 2 / 80)
