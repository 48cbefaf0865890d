"""The bound controller: one controller, one scenario, the default of every speed
command; within its torque clip, dated switching, a regular bound on command (short
runs; every assertion is on a figure that holds when the start is nudged by 1e-9 m/s,
none on the last bits of one run)."""

import numpy as np
import pytest

from mjbound import config as cfg
from mjbound.cli import config_from_args
from mjbound.config.scenarios import SCENARIOS
from mjbound.control import registry
from mjbound.control.base import PUSH_END_BIT
from mjbound.robot.model import Layout
from mjbound.sim.batch import run_batch
from mjbound.sim.run import run
from mjbound.sim.setup import prepare

SPEEDS = (0.5, 1.0, 1.5, 2.0, 2.5)
#: The torque clip (hips, knees; N m) the builtin schedule sets at each command: the
#: 0.5 m/s set was searched under 50 / 100, the 0.75-2.5 m/s sets under 150
#: (the schedule also has points at 0.75 and 2.25 m/s).
CLIP = {0.5: (50.0, 100.0), 1.0: (150.0, 150.0), 1.5: (150.0, 150.0), 2.0: (150.0, 150.0),
        2.5: (150.0, 150.0)}


def bound_config(speed=1.0, duration=4.0, **values):
    """The `bound` scenario at a constant command, from its own start at the command's
    speed (as `mjbound run --speed V` starts)."""
    return cfg.replace(cfg.RunConfig(), {
        **SCENARIOS["bound"], "scenario.speed_command": repr(speed),
        "scenario.initial_speed": speed, "scenario.duration": duration, **values})


@pytest.fixture(scope="module")
def bounding():
    """From the scenario's start: 4 s at each of the schedule's commands to 1.5 m/s, 8 s
    at 2.0 and 2.5 m/s (their first strides accelerate from the crouch)."""
    configs = [bound_config(v, 4.0 if v <= 1.5 else 8.0) for v in SPEEDS]
    return dict(zip(SPEEDS, run_batch(configs, nthread=2)))


def _late(r, speed):
    """The strides that count: from the 6th in a 4 s run, from the 8th at 2.0 m/s and up."""
    return np.array([x["mean_speed_mps"] for x in r.strides])[5 if speed <= 1.5 else 7:]


def test_one_bound_controller_one_scenario_and_its_fields_documented():
    assert "bound" in registry.names() and registry.get("bound").uses_speed_command
    assert {n for n in SCENARIOS if n.startswith("bound")} == {"bound"}
    names = set(cfg.BoundGains.__dataclass_fields__)
    assert not names & {"switching", "thrust_onset", "touchdown_dating", "joint_pds",
                        "speed_reference", "control_period"}
    rows = {r["name"]: r for r in cfg.describe_fields() if r["name"].startswith("bound.")}
    assert set(rows) == {f"bound.{n}" for n in names}
    for row in rows.values():
        assert row["unit"] and row["source"].startswith("ours") and row["range"], row


def test_the_model_keeps_its_range_and_the_schedule_chooses_the_clip():
    from mjbound.sim.loop import Loop, SingleBackend

    config, model = prepare(bound_config(0.5, duration=0.01))
    assert config.solver.control_period == 0.0005
    assert np.allclose(Layout.of(model).torque_limit, 150.0)  # the MJCF's actuatorfrcrange
    loop = Loop([config], SingleBackend(model), model)
    loop.tick()
    # the 0.5 m/s point's clip; a start nudged off it by 1e-9 m/s reads it interpolated
    # toward the 1.0 m/s point's 150 N m, 2e-7 N m away
    assert loop.controller.lim_h[0, 0] == pytest.approx(50.0, abs=1e-5)
    assert loop.controller.lim_k[0, 0] == pytest.approx(100.0, abs=1e-5)
    plain, model = prepare(bound_config(duration=0.01, **{"bound.schedule": "none"}))
    loop = Loop([plain], SingleBackend(model), model)
    loop.tick()
    assert loop.controller.lim_h[0, 0] == 150.0 and loop.controller.lim_k[0, 0] == 150.0


def test_a_speed_command_runs_the_bound_from_its_start():
    bound = config_from_args("--speed 1.5")
    assert bound.scenario.controller == "bound" and bound.scenario.speed_command == "1.5"
    assert bound.scenario.initial_knee == SCENARIOS["bound"]["scenario.initial_knee"]
    # the start runs at the command's first speed, unless the run says otherwise
    assert bound.scenario.initial_speed == 1.5
    steps = config_from_args("--speed 0.5@0,2.0@3")
    assert steps.scenario.controller == "bound" and steps.scenario.initial_speed == 0.5
    assert config_from_args("--speed 1.5 --set scenario.initial_speed=0").scenario.initial_speed == 0
    assert config_from_args("--speed 9").scenario.initial_speed == 5.0  # the start's range
    paper = config_from_args("--scenario speed-control")
    assert paper.scenario.controller == "bound" and paper.scenario.initial_speed == 2.5
    assert config_from_args("--controller bound").scenario.initial_knee > 0
    # no command: the paper's open loop; another controller named: that one
    assert config_from_args("").scenario.controller == "open-loop"
    assert config_from_args("--speed ''").scenario.controller == "open-loop"
    pd = config_from_args("--speed 1.0 --controller paper-pd")
    assert pd.scenario.controller == "paper-pd" and pd.scenario.initial_knee == 0.0


@pytest.mark.parametrize("speed", SPEEDS)
def test_it_bounds_on_command_within_its_clip(bounding, speed):
    r = bounding[speed]
    assert r.summary["status"] == "ok"
    late = _late(r, speed)
    assert len(late) >= 3
    assert abs(late.mean() / speed - 1) <= 0.05, late
    # every cycle a true bound, the start's first too (as in all 60 s of 8 starts 1e-9
    # m/s apart: docs/bound.md)
    assert r.summary["bound_cycle_fraction"] == 1.0
    names = list(r.log["actuator_names"])
    for joint, limit in zip(("hip", "knee"), CLIP[speed]):
        motors = [i for i, n in enumerate(names) if n.endswith(f"_{joint}")]
        # the clip is the schedule's at the ramped command: a start nudged off a node
        # by 1e-9 m/s moves it by 2e-7 N m toward the next node's
        assert np.abs(r.log["ctrl"][:, motors]).max() <= limit + 1e-5
    servos = [i for i, n in enumerate(names) if "servo" in n]
    assert servos and np.all(r.log["ctrl"][:, servos] == 0.0)


@pytest.mark.parametrize("speed", (2.0, 2.5))
def test_at_2_and_2_5_every_stride_from_the_8th_is_on_command(bounding, speed):
    """The fast sets from the crouch, 8 s: every stride from the 8th within ±5 % and
    their mean within ±2 % (over 60 s from 8 starts: 150 of 150 and 127 of 127 strides,
    means 2.001 and 2.497 m/s; docs/bound.md)."""
    late = _late(bounding[speed], speed)
    assert len(late) >= 8
    assert np.abs(late / speed - 1).max() <= 0.05, late
    assert abs(late.mean() / speed - 1) <= 0.02, late


#: random starts at 1.5 m/s (scripts/docs/bound_report.py's, seed 0) that fell in the
#: first hops before the 1.5 m/s set was searched from random starts too
STARTS = ((1.61, 1.19), (1.54, 1.81), (2.00, 1.94))


@pytest.fixture(scope="module")
def disturbed():
    """6 s at 1.5 m/s from pitching starts; 7 s with a -0.5 m/s shove at 2 s."""
    configs = [bound_config(1.5, 6.0, **{"scenario.initial_speed": v0,
                                         "scenario.initial_pitch_rate": w0})
               for v0, w0 in STARTS]
    configs.append(bound_config(1.5, 7.0, **{"scenario.push_time": 2.0,
                                             "scenario.push_speed": -0.5}))
    return run_batch(configs, nthread=2)


@pytest.mark.parametrize("k", range(len(STARTS)))
def test_from_a_pitching_start_it_settles_on_command(disturbed, k):
    """Over 60 s, 15 of the report's 16 random starts run (docs/bound.md)."""
    r = disturbed[k]
    assert r.summary["status"] == "ok", STARTS[k]
    late = np.array([x["mean_speed_mps"] for x in r.strides if x["t_start"] >= 4.0])
    assert len(late) >= 3
    assert np.abs(late / 1.5 - 1).max() <= 0.05, late


def test_after_a_backward_shove_every_stride_from_the_6th_is_on_command(disturbed):
    r = disturbed[-1]
    assert r.summary["status"] == "ok"
    t, v = r.log["time"], r.log["com_vel"][:, 0]
    assert v[t > 2.0][0] - v[t < 2.0][-1] == pytest.approx(-0.5, abs=0.05)  # the shove
    after = np.array([x["mean_speed_mps"] for x in r.strides if x["t_start"] >= 2.0])
    assert len(after[5:]) >= 4
    assert np.abs(after[5:] / 1.5 - 1).max() <= 0.05, after


@pytest.fixture(scope="module")
def on_slopes():
    """7 s at 1.5 and 2.0 m/s on +0.1 and -0.1 rad, the controller told the slope."""
    cases = [(v, inc) for v in (1.5, 2.0) for inc in (0.1, -0.1)]
    configs = [bound_config(v, 7.0, **{"scenario.incline": inc}) for v, inc in cases]
    return dict(zip(cases, run_batch(configs, nthread=2)))


@pytest.mark.parametrize("case", [(1.5, 0.1), (1.5, -0.1), (2.0, 0.1), (2.0, -0.1)])
def test_on_a_slope_every_stride_from_the_8th_is_on_command(on_slopes, case):
    """The schedule's slope points: every stride from the 8th within ±5 % (over 30 s
    from 8 starts 1e-9 m/s apart, every stride and every cycle a true bound at 1.0,
    1.5 and 2.0 m/s both ways; docs/bound.md). The level sets alone fall downhill at
    1.5 m/s and uphill at 2.0 m/s."""
    speed, _ = case
    r = on_slopes[case]
    assert r.summary["status"] == "ok"
    late = np.array([x["mean_speed_mps"] for x in r.strides])[7:]
    assert len(late) >= 6
    assert np.abs(late / speed - 1).max() <= 0.05, late
    assert r.summary["bound_cycle_fraction"] == 1.0


def test_the_builtin_schedule_has_its_own_sets_on_both_slopes_at_1_5_and_2_0():
    from mjbound.control import bound_schedule

    schedule = bound_schedule.load("builtin")
    assert list(schedule.inclines) == [-0.1, 0.0, 0.1]
    level = schedule.values[1]
    for i in (0, 2):
        own = np.any(schedule.values[i] != level, axis=1)
        assert list(schedule.speeds[own]) == [1.5, 2.0]


def test_every_stance_ends_by_the_spring_or_its_backstop_and_no_leg_unloads(bounding):
    for r in bounding.values():
        ends = r.log["push_end"]
        seen = set(np.unique(ends[ends > 0]).tolist())
        assert PUSH_END_BIT["spring_extended"] in seen
        assert seen <= {PUSH_END_BIT["spring_extended"], PUSH_END_BIT["overdue"]}
        assert 2 not in set(np.unique(r.log["leg_mode"]).tolist())  # UNLOAD


def test_each_mode_change_is_dated_within_the_tick_that_saw_it():
    from mjbound.sim.loop import Loop, SingleBackend

    config, model = prepare(bound_config(duration=1.5))
    loop = Loop([config], SingleBackend(model), model)
    h = config.solver.control_period
    offsets, last = [], loop.state.mode.copy()
    while loop.k < loop.nticks:
        t = float(loop.backend.time[0])  # the tick's time (tick() steps past it)
        if not loop.tick():
            break
        for leg in np.flatnonzero(loop.state.mode[0] != last[0]):
            offsets.append(t - float(loop.state.t_switch[0, leg]))
        last = loop.state.mode.copy()
    offsets = np.array(offsets)
    assert len(offsets) >= 8
    assert np.all((offsets >= 0) & (offsets <= h + 1e-12))
    assert np.mean((offsets > 1e-9) & (offsets < h - 1e-9)) > 0.5


def _stances(log, leg):
    """(start, end) times of each complete stance of one leg in a log."""
    t, s = log["time"], (log["leg_mode"][:, leg] == 1).astype(int)
    d = np.diff(s)
    on, off = t[1:][d == 1], t[1:][d == -1]
    off = off[off > on[0]] if len(on) else off
    n = min(len(on), len(off))
    return np.column_stack([on[:n], off[:n]])


def test_a_stance_the_spring_does_not_end_ends_at_its_backstop():
    """bound.stance_limit ends a stance after that many of the leg's measured stance
    times, recorded as 'overdue'; 0 never does."""
    tight, off = run_batch([bound_config(duration=1.5, **{"bound.stance_limit": v})
                            for v in (0.6, 0.0)], nthread=2)
    h = tight.config.solver.control_period
    ts = tight.log["controller_memory"][:, 1:3]
    for leg in (0, 1):
        st = _stances(tight.log, leg)
        assert len(st) >= 3
        limit = 0.6 * np.interp(st[:, 1] - h, tight.log["time"], ts[:, leg])
        assert np.all(st[:, 1] - st[:, 0] <= limit + 2 * h), (st, limit)
    overdue = PUSH_END_BIT["overdue"]
    assert np.any(tight.log["push_end"] & overdue)
    assert not np.any(off.log["push_end"] & overdue)


def test_the_memory_is_logged_restored_and_part_of_the_return_map(bounding):
    from mjbound.analysis.periodic import Coordinates
    from mjbound.control.bound import BoundController

    r = bounding[1.0]
    co = Coordinates.of(*prepare(r.config))
    assert co.names[-len(BoundController.memory_names):] == [
        f"memory:{m}" for m in BoundController.memory_names]
    assert len(co.scale) == len(co.names)
    memory = r.log["controller_memory"]
    assert memory.shape == (len(r.log["time"]), len(BoundController.memory_names))
    assert np.isfinite(memory[1:]).all()
    assert abs(memory[-2000:, 0].mean() - 1.0) < 0.05  # the filtered speed
    i = len(memory) // 2
    short = cfg.replace(r.config, {"scenario.duration": 0.01})
    (again,) = run_batch([short], initial=[(r.log["qpos"][i], r.log["qvel"][i],
                                            r.log["leg_mode"][i], memory[i])])
    # filters, estimates, integral and ramp are held through a tick of zero length
    assert np.array_equal(again.log["controller_memory"][0][:7], memory[i][:7])


def test_the_return_map_runs_in_chunks_with_the_returns_of_one_batch(bounding, monkeypatch):
    from mjbound.analysis import periodic

    r = bounding[1.0]
    config, model = prepare(r.config)
    co = periodic.Coordinates.of(config, model)
    secs = periodic.crossings(r.log, model, after=2.0, substeps=config.substeps)[:3]
    xs = np.array([co.reduce(x.qpos, x.qvel, x.memory) for x in secs])
    xs = np.vstack([xs, xs[0] + 1e-4 * co.scale])
    one = periodic.return_map(config, xs, mode=secs[0].mode, horizon=0.6, nthread=2)
    monkeypatch.setattr(periodic, "CHUNK", 3)
    shown = []
    chunked = periodic.return_map(config, xs, mode=secs[0].mode, horizon=0.6, nthread=2,
                                  progress=shown.append)
    assert np.isfinite(one[0]).all()  # every start returned
    assert np.array_equal(one[0], chunked[0]) and np.array_equal(one[1], chunked[1])
    assert shown == sorted(shown) and shown[-1] == pytest.approx(1.0) and 0.75 in shown


def test_a_schedule_interpolates_its_fields_at_the_command(tmp_path):
    import json

    from mjbound.control import bound_schedule
    from mjbound.errors import ConfigError
    from mjbound.sim.loop import Loop, SingleBackend

    path = tmp_path / "schedule.json"
    path.write_text(json.dumps({"points": [
        {"speed": 0.5, "values": {"bound.pitch_kp": 10.0, "bound.hip_torque_limit": 40.0,
                                  "bound.speed_integral_limit": 0.1}},
        {"speed": 1.5, "values": {"bound.pitch_kp": 30.0, "bound.hip_torque_limit": 80.0,
                                  "bound.speed_integral_limit": 0.3}}]}))
    schedule = bound_schedule.load(str(path))
    assert schedule.fields == ("hip_torque_limit", "pitch_kp", "speed_integral_limit")
    table = schedule.at(np.array([0.0, 1.0, 2.0]))
    assert np.allclose(table, [[40.0, 10.0, 0.1], [60.0, 20.0, 0.2], [80.0, 30.0, 0.3]])
    assert bound_schedule.values_at(str(path), 1.0) == pytest.approx(
        {"bound.hip_torque_limit": 60.0, "bound.pitch_kp": 20.0,
         "bound.speed_integral_limit": 0.2})
    config, model = prepare(bound_config(1.0, 0.01, **{"bound.schedule": str(path)}))
    loop = Loop([config], SingleBackend(model), model)
    loop.tick()
    assert np.isclose(loop.controller.pitch_kp[0, 0], 20.0)
    assert np.isclose(loop.controller.lim_h[0, 0], 60.0)
    assert np.isclose(loop.controller.e_max[0, 0], 0.2)  # the integral's clip, scheduled too
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"points": [{"speed": 1.0, "values": {"robot.spring_k": 1.0}}]}))
    with pytest.raises(ConfigError, match="not a bound field a schedule can set"):
        prepare(bound_config(**{"bound.schedule": str(bad)}))
    with pytest.raises(ConfigError, match="no such file"):
        prepare(bound_config(**{"bound.schedule": str(tmp_path / "missing.json")}))
    with pytest.raises(ConfigError, match="'latched'"):  # one packaged schedule now
        prepare(bound_config(**{"bound.schedule": "latched"}))


def test_a_schedule_point_on_an_incline_sets_the_gains_there_and_the_level_gains_elsewhere(
        tmp_path):
    import json

    from mjbound.control import bound_schedule
    from mjbound.errors import ConfigError
    from mjbound.sim.loop import Loop, SingleBackend

    path = tmp_path / "schedule.json"
    point = lambda v, kp, **extra: {"speed": v, **extra,  # noqa: E731
                                    "values": {"bound.pitch_kp": kp}}
    path.write_text(json.dumps({"points": [point(0.5, 10.0), point(1.5, 30.0),
                                           point(1.5, 70.0, incline=-0.1)]}))
    schedule = bound_schedule.load(str(path))
    assert list(schedule.inclines) == [-0.1, 0.0]
    # downhill at 1.5 m/s its own point; at 0.5 m/s, where it has none, the level gains
    assert schedule.at(np.array([1.5, 0.5, 1.0]), -0.1)[:, 0] == pytest.approx([70, 10, 40])
    assert schedule.at(np.array([1.5]), -0.05)[0, 0] == pytest.approx(50.0)  # halfway
    assert schedule.at(np.array([1.5]), -0.3)[0, 0] == pytest.approx(70.0)  # held
    assert schedule.at(np.array([1.5, 1.5]), np.array([0.0, 0.1]))[:, 0] == pytest.approx(
        [30.0, 30.0])  # uphill has no point: the level gains
    assert bound_schedule.values_at(str(path), 1.5, -0.1) == {"bound.pitch_kp": 70.0}
    # the controller reads the scenario's incline
    for incline, kp in ((-0.1, 70.0), (0.0, 30.0)):
        config, model = prepare(bound_config(1.5, 0.01, **{"bound.schedule": str(path),
                                                           "scenario.incline": incline}))
        loop = Loop([config], SingleBackend(model), model)
        loop.tick()
        assert np.isclose(loop.controller.pitch_kp[0, 0], kp)
    for points, match in (([point(1.0, 1.0, incline=0.1)], "no level point"),
                          ([point(1.0, 1.0), point(1.0, 2.0)], "same speed and incline")):
        bad = tmp_path / "bad.json"
        bad.write_text(json.dumps({"points": points}))
        bound_schedule.load.cache_clear()
        with pytest.raises(ConfigError, match=match):
            bound_schedule.load(str(bad))


def test_the_builder_places_each_search_at_its_command_and_incline(tmp_path):
    import json
    import subprocess
    import sys
    from pathlib import Path

    from mjbound.control import bound_schedule

    root = Path(__file__).resolve().parents[1]
    level = bound_schedule.values_at("builtin", 1.5)
    files = []
    for speed, incline, kp in ((1.5, 0.0, 11.0), (2.0, 0.0, 12.0), (1.5, 0.1, 13.0)):
        values = {**level, "bound.pitch_kp": kp}
        path = tmp_path / f"search_{speed}_{incline}.json"
        path.write_text(json.dumps({"speed": speed, "incline": incline, "command": "search",
                                    "best_cost": 0.1, "best_summary": {}, "values": values,
                                    "fixed": ["bound.hip_torque_limit=150"]}))
        files.append(str(path))
    out = tmp_path / "schedule.json"
    done = subprocess.run([sys.executable, str(root / "scripts/tools/build_bound_schedule.py"),
                           *files, "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "1.5 (+0.1 rad)" in done.stdout
    points = json.loads(out.read_text())["points"]
    assert [(p["speed"], p.get("incline")) for p in points] == [(1.5, None), (2.0, None),
                                                                (1.5, 0.1)]
    schedule = bound_schedule.load(str(out))
    assert schedule.at(np.array([1.5, 2.0]), 0.1)[:, schedule.fields.index("pitch_kp")] \
        == pytest.approx([13.0, 12.0])
    # a clip the search fixed is kept; one it did not, the option's or the config's
    clips = {k: v for k, v in points[0]["values"].items() if k in (
        "bound.hip_torque_limit", "bound.knee_torque_limit", "bound.speed_integral_limit")}
    assert clips == {"bound.hip_torque_limit": 150.0, "bound.knee_torque_limit": 100.0,
                     "bound.speed_integral_limit": cfg.RunConfig().bound.speed_integral_limit}
    assert bound_schedule.held_fields(["bound.speed_integral_limit=0.2", "junk"], {
        "bound.hip_torque_limit": 60.0})["bound.speed_integral_limit"] == 0.2


def test_the_summary_reports_each_joints_peak_and_rms_torque_and_the_cost():
    r = run(bound_config(1.0, 1.0), energetics=True)
    peak, rms = r.summary["joint_torque_peak_nm"], r.summary["joint_torque_rms_nm"]
    assert list(peak) == ["back_hip", "front_hip", "back_knee", "front_knee"] == list(rms)
    for joint, limit in zip(("hip", "knee"), CLIP[1.0]):
        for leg in ("back", "front"):
            name = f"{leg}_{joint}"
            assert 0 < rms[name] <= peak[name] <= limit + 1e-6, (name, peak, rms)
    # the actuator's torque at each tick's start is the logged command (servos off)
    names = list(r.log["actuator_names"])
    hips = [i for i, n in enumerate(names) if n.endswith("_hip")]
    assert peak["back_hip"] >= np.abs(r.log["ctrl"][1:, hips[0]]).max() - 1e-9
    assert 0.05 < r.summary["cost_of_transport"] < 10
    # without energetics the figures are absent, not made up
    assert run(bound_config(1.0, 0.05)).summary["joint_torque_peak_nm"] is None


def _search_tool():
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "scripts" / "tools" / "search_bound.py"
    spec = importlib.util.spec_from_file_location("search_bound", path)
    search = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(search)
    return search


def test_the_schedule_the_search_and_the_controller_name_the_same_fields():
    from mjbound.control import bound, bound_schedule

    search = _search_tool()
    assert set(bound_schedule.SEARCHED) == set(search.BOX)
    assert set(bound_schedule.SCHEDULED) == set(bound._ATTR)
    assert set(bound_schedule.SCHEDULED) <= set(cfg.BoundGains.__dataclass_fields__)
    schedule = bound_schedule.load("builtin")
    fields, values = schedule.fields, schedule.values[list(schedule.inclines).index(0.0)]
    assert set(fields) == set(bound_schedule.SCHEDULED)
    assert list(schedule.speeds) == [0.5, 0.75, 1.0, 1.5, 2.0, 2.25, 2.5]
    # its sets run under the clip they were searched under, which the search keeps
    limits = {f: values[:, fields.index(f)] for f in ("hip_torque_limit", "knee_torque_limit")}
    assert list(limits["hip_torque_limit"]) == [50.0] + [150.0] * 6
    assert list(limits["knee_torque_limit"]) == [100.0] + [150.0] * 6
    # and the speed integral's clip: the default where a search left it
    clip = values[:, fields.index("speed_integral_limit")]
    assert list(clip) == [cfg.RunConfig().bound.speed_integral_limit] * 7
    assert search.LIMITS == {"bound.hip_torque_limit": 50.0, "bound.knee_torque_limit": 100.0}


def test_the_search_counts_strides_off_the_band_and_prices_strikes():
    search = _search_tool()
    speeds = np.full(20, 1.5)
    speeds[[3, 10, 11]] = [1.2, 1.7, 1.3]
    strides = [{"t_start": float(i), "mean_speed_mps": float(v)} for i, v in enumerate(speeds)]
    assert search.band_miss(strides, 1.5, None) == pytest.approx(2 / 13)  # from the 8th
    assert search.band_miss(strides, 1.5, 9.0) == 0.0  # a shove's 6 strides do not count
    assert search.random_starts(1.5, 8, seed=1) == search.random_starts(1.5, 8, seed=1)
    summary = {"status": "ok", "t_end_s": 30.0, "cycles": 80, "stride_period_cv": 0.003,
               "stride_speed_cv": 0.002, "mean_speed_mps": 1.0, "swing_strikes": 0,
               "bound_cycle_fraction": 1.0, "double_stance_fraction": 0.0}
    clean = search.cost(summary, 1.0, 30.0, 3.0, 5.0)
    assert clean == pytest.approx(0.005)
    struck = {**summary, "swing_strikes": 2}
    assert (search.cost(struck, 1.0, 30.0, 3.0, 5.0, strike_weight=2.0) - clean
            == pytest.approx(2.0 * 2 / 80))
    pronked = {**summary, "bound_cycle_fraction": 79 / 80}  # one cycle not a true bound
    assert (search.cost(pronked, 1.0, 30.0, 3.0, 5.0, bound_weight=5.0) - clean
            == pytest.approx(5.0 / 80))


def test_a_step_run_counts_its_strides_as_the_report_does():
    search = _search_tool()
    # 1.0 m/s strides of 0.4 s, the command stepping to 2.0 m/s at 6 s: strides 8-15
    # count before it, and from the 4th after it (the 3 between are its transition)
    strides = [{"t_start": 0.4 * i, "mean_speed_mps": 1.0 if i < 15 else 1.5 if i < 18
                else 2.0, "commanded_speed_mps": 1.0 if i < 15 else 2.0}
               for i in range(30)]
    assert search.step_miss(strides, 6.0) == 0.0
    strides[18]["mean_speed_mps"] = 1.8  # the 4th after the step counts
    assert search.step_miss(strides, 6.0) == pytest.approx(1 / 20)
    assert search.step_miss(strides[:5], 6.0) == 1.0  # a run with no counted stride


def test_the_search_prices_the_reports_ramp_and_standstill_runs_as_the_report_counts():
    from mjbound.metrics import counted

    search = _search_tool()
    (_, command, extra, pick, duration), = search.report_cases("ramp")
    assert (command, extra["bound.command_rate"], duration) == (
        repr(counted.RAMP_TO), counted.RAMP_RATE, counted.RAMP_DURATION)
    # 0.4 s strides on the ramp, each at the ramp's speed at its mid-time
    strides = [{"t_start": 0.4 * i, "t_end": 0.4 * (i + 1),
                "mean_speed_mps": counted.ramp_speed(0.4 * i + 0.2),
                "commanded_speed_mps": counted.RAMP_TO} for i in range(60)]
    assert search.report_miss(strides, pick, ramp=True) == 0.0
    strides[7]["mean_speed_mps"] *= 1.06  # the 8th counts; the 7th does not
    strides[6]["mean_speed_mps"] *= 1.5
    assert search.report_miss(strides, pick, ramp=True) == pytest.approx(1 / 53)
    # held to the logged command instead, the ramp's strides below 2.375 m/s miss
    assert search.report_miss(strides, pick, ramp=False) > 0.5
    standstill = search.report_cases("standstill")
    assert [(c, e["scenario.initial_speed"]) for _, c, e, _, _ in standstill] == [
        ("1.0", 0.0), ("2.0", 0.0), ("2.5", 0.0)]


def test_the_swing_hip_damps_its_errors_rate_by_its_gain():
    from mjbound.control import bound_tick as tick

    def swing(gain, thd):
        """The swing hip's servo torque: pitch 0.1, hip -0.2 rad at 1.5 rad/s, its
        touchdown posture 0.3 rad from vertical."""
        G = np.zeros((1, tick.NGAIN))
        G[0, [tick.SW_KP_H, tick.SW_KD_H, tick.SW_FF]] = 300.0, 10.0, gain
        return tick._law.py_func(G, 0, 0, False, False, 0.0, 0.0, 0.0, 0.0, 0.1, thd,
                                 -0.2, 1.5, 1.0, 0.0, 0.3, 0.0)[0]

    # the target (td_vert - pitch) turns at -thd: at gain 1 the hip moving with it
    # (hipd = -thd) feels no damping, at gain 0 the damping acts on the hip's rate alone
    assert swing(1.0, -1.5) == pytest.approx(300.0 * (0.3 - 0.1 + 0.2))
    assert swing(0.0, -1.5) == pytest.approx(300.0 * 0.4 - 10.0 * 1.5)
    assert swing(0.5, 2.0) - swing(0.0, 2.0) == pytest.approx(-10.0 * 0.5 * 2.0)
    assert cfg.RunConfig().bound.swing_hip_rate_gain == 0.0


def test_the_search_in_the_schedule_runs_its_candidate_in_place_of_the_point():
    import json

    from mjbound.control.bound_schedule import load, values_at

    search = _search_tool()
    held = ["bound.hip_torque_limit=150", "bound.knee_torque_limit=150"]
    candidates = search.CandidateSchedules(2.5, 0.0, held)
    builtin = values_at("builtin", 2.5)
    same = candidates.write(builtin)
    # the builtin point written back is the builtin schedule: a ramp through it runs
    # bit for bit, so a candidate's runs differ from a user's only by the candidate
    config = cfg.replace(search.start_config(2.5, 0.4), {"scenario.initial_speed": 1.0})
    a, b = run(cfg.replace(config, {"bound.schedule": same})).log, run(config).log
    assert all(np.array_equal(a[k], b[k]) for k in ("qpos", "qvel", "ctrl"))
    moved = candidates.write({**builtin, "bound.pitch_kp": 77.0})
    assert values_at(moved, 2.5)["bound.pitch_kp"] == 77.0
    assert values_at(moved, 1.5) == values_at("builtin", 1.5)  # the other points kept
    assert values_at(moved, 2.5)["bound.knee_torque_limit"] == 150.0  # the clip held
    # a speed without a point gets one; the file is a schedule the loader accepts
    beyond = search.CandidateSchedules(3.0, 0.0, held)  # its files live as long as it
    added = beyond.write(builtin)
    assert list(load(added).speeds) == [0.5, 0.75, 1.0, 1.5, 2.0, 2.25, 2.5, 3.0]
    with open(added) as fh:
        assert len(json.load(fh)["points"]) == 12


def test_the_search_sees_the_lower_link_at_its_travel_limit():
    from types import SimpleNamespace

    search = _search_tool()
    config = cfg.RunConfig()
    end = config.robot.lower_link_min_length
    free = np.full(10, config.robot.spring_free_length)
    run = lambda low: SimpleNamespace(config=config, log={  # noqa: E731
        "back_spring_length": free, "front_spring_length": np.r_[free[:-1], low]})
    assert search.at_travel_end(run(end + 0.0005))
    assert not search.at_travel_end(run(end + 0.002))


@pytest.mark.parametrize("values", [
    # a standstill start and a step of the command: the schedule moves every tick
    {"scenario.speed_command": "0.5@0,2.0@0.2", "scenario.initial_speed": 0.0},
    # a tight backstop, a shove and a slope
    {"bound.stance_limit": 0.6, "scenario.push_time": 0.2, "scenario.push_speed": -1.0,
     "scenario.incline": 0.1, "scenario.initial_pitch_rate": 0.5},
])
def test_the_compiled_tick_is_the_python_it_compiles_bit_for_bit(values, monkeypatch):
    """The kernels of `control.bound_tick` run as Python (every compiled function's
    py_func, on numpy's scalars) give the compiled run's log bit for bit: the compiler
    fused and reordered no arithmetic."""
    import numba

    from mjbound.control import bound_tick
    from mjbound.sim import compiled_loop
    from mjbound.sim.loop import simulate_one

    config = bound_config(duration=0.6, **values)
    compiled = simulate_one(config)[2]
    for name, obj in vars(bound_tick).copy().items():
        if isinstance(obj, numba.core.registry.CPUDispatcher):
            monkeypatch.setattr(bound_tick, name, obj.py_func)
    # the Python ticks, which call the module's (now Python) kernels
    monkeypatch.setattr(compiled_loop, "runs_compiled", lambda loop: False)
    python = simulate_one(config)[2]
    assert np.any(np.diff(compiled["mode"], axis=0))  # legs changed modes
    for key, value in compiled.items():
        assert value.tobytes() == python[key].tobytes(), key


def test_a_crossing_is_dated_by_linear_interpolation():
    from mjbound.control.bound_tick import _crossing

    # g went from -1 to 3 over the tick: it crossed zero a quarter in, 3/4 of a tick ago
    assert _crossing(3.0, -1.0) == (True, 0.75)
    assert _crossing(3.0, 1.0) == (True, 1.0) and _crossing(-2.0, 2.0) == (False, 0.5)
    assert _crossing(1.0, np.nan) == (True, 1.0)


def test_a_compound_condition_changes_when_its_last_part_does():
    from mjbound.control.bound_tick import _and, _or

    # true since the later part turned true; false since the first part turned false
    assert _and(True, 0.2, True, 0.6) == (True, 0.2)
    assert _and(False, 0.3, True, 1.0) == (False, 0.3)
    assert _or(False, 0.4, True, 0.7) == (True, 0.7)
    assert _or(False, 0.4, False, 0.7) == (False, 0.4)


def test_a_timer_is_dated_exactly():
    from mjbound.control.bound_tick import _timer

    value, held = _timer(0.0107, 0.01, 0.001)
    assert value and held == pytest.approx(0.7)
    assert _timer(0.009, 0.01, 0.001) == (False, 1.0)


def test_the_make_up_gives_the_impulse_of_a_switch_at_the_event():
    from mjbound.control.bound_tick import _make_up, _weight

    # law a until the event, b after; the event 0.3 of a tick before the tick that sees it
    a, b, h, late = 2.0, -5.0, 1e-3, 0.3
    exact = (1 - late) * h * a + late * h * b + h * b  # over the two ticks around it
    sampled = h * a + h * _make_up(b, a, late)
    assert abs(sampled - exact) < 1e-15
    # a condition turned true 0.3 of a tick ago weighs its law 1.3 for a tick
    assert [_weight(True, False, 0.3), _weight(False, True, 0.4), _weight(True, True, 0.9)] \
        == pytest.approx([1.3, -0.4, 1.0])


def test_the_counted_strides_follow_the_rows_rules():
    from mjbound.metrics import counted

    # 0.4 s strides; the command steps 1.0 -> 2.0 m/s at 6 s (stride 15 starts there)
    strides = [{"t_start": 0.4 * i, "mean_speed_mps": 1.0 if i < 15 else 2.0,
                "commanded_speed_mps": 1.0 if i < 15 else 2.0} for i in range(30)]
    assert counted.from_nth(8)(strides) == list(range(7, 30))
    assert counted.after(6.0, 4)(strides) == list(range(18, 30))
    assert counted.around_step(6.0)(strides) == list(range(7, 15)) + list(range(18, 30))
    # a shove at 6 s: its 6 strides are skipped, the rest of from_nth's kept
    assert counted.skipping(counted.from_nth(8), 6.0, 6)(strides) == (
        list(range(7, 15)) + list(range(21, 30)))
    assert counted.skipping(counted.from_nth(8), None, 6)(strides) == list(range(7, 30))
    strides[20]["mean_speed_mps"] = 2.11  # 5.5 % fast: off the band
    strides[21]["mean_speed_mps"] = 1.91  # 4.5 % slow: on it
    strides[22]["mean_speed_mps"] = float("nan")  # a speed that is not a number misses
    miss = counted.outside(strides, [19, 20, 21, 22])
    assert miss.tolist() == [False, True, False, True]
    assert counted.outside(strides, [3], want=1.06).tolist() == [True]  # a fixed target
    assert counted.outside(strides, [3, 4], want=[1.06, 1.04]).tolist() == [True, False]
    assert counted.outside(strides, []).shape == (0,)
