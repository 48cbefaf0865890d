"""The bound controller's compiled ticks (`sim.compiled_loop`) against the Python ticks
they replace: the same log and the same end, bit for bit, through a schedule's steps,
a fall, a blow-up and MuJoCo's own divergence warnings."""

import numpy as np
import pytest

from mjbound.config import RunConfig, replace
from mjbound.config.scenarios import SCENARIOS
from mjbound.sim import compiled_loop
from mjbound.sim.loop import Loop, SingleBackend, run_loop
from mjbound.sim.setup import prepare


def bound(duration, **values):
    return prepare(replace(RunConfig(), {**SCENARIOS["bound"], "scenario.duration": duration,
                                         **values}))


def both(config, model, before=None):
    """(compiled, python) loops run to the end; before(loop) acts at tick 300."""
    out = []
    for compiled in (True, False):
        loop = Loop([config], SingleBackend(model), model)
        assert compiled_loop.runs_compiled(loop)
        loop._compiled = compiled_loop if compiled else False
        if before is not None:
            loop.advance(300)
            before(loop)
        loop.advance(loop.nticks + 1)
        out.append(loop)
    return out


def assert_same(a, b):
    ra, rb = a.rec.raw(0), b.rec.raw(0)
    for key in ra:
        assert ra[key].tobytes() == rb[key].tobytes(), key
    assert (a.status.tolist(), a.reasons, a.steps.tolist(), a.k) == (
        b.status.tolist(), b.reasons, b.steps.tolist(), b.k)
    assert np.array_equal(a.t_end, b.t_end, equal_nan=True)
    for name in ("contact", "t_change", "cycles"):
        assert getattr(a.detector, name).tobytes() == getattr(b.detector, name).tobytes()


@pytest.mark.parametrize("values, status", [
    # a standstill start and a step: the schedule moves at most ticks (reschedules)
    ({"scenario.speed_command": "0.5@0,2.0@0.2", "scenario.initial_speed": 0.0}, 0),
    # a shove forward and up at 0.3 s, on a slope
    ({"scenario.push_time": 0.3, "scenario.push_speed": 0.5,
     "scenario.push_vertical_speed": 0.3, "scenario.incline": 0.1}, 0),
    # a fall: the guard stops it, its reason in words
    ({"scenario.initial_pitch_rate": 5.0, "scenario.min_height": 0.45}, 1),
    # a blow-up at the first tick
    ({"robot.spring_damping": 1e5}, 2),
], ids=["steps", "shove", "fall", "blow-up"])
def test_the_compiled_ticks_give_the_python_ticks_log_and_end(values, status):
    config, model = bound(0.6, **values)
    compiled, python = both(config, model)
    assert_same(compiled, python)
    assert compiled.status.tolist() == [status]
    assert compiled.pushed.tolist() == [values.get("scenario.push_time", 0) > 0]


def test_a_divergence_warning_within_a_tick_stops_both_at_the_same_step():
    def blow(loop):
        loop.backend.data.qfrc_applied[:] = 1e300  # MuJoCo warns at the next step

    config, model = bound(0.3)
    compiled, python = both(config, model, blow)
    assert compiled.status.tolist() == [2] and "unstable" in compiled.reasons[0]
    assert_same(compiled, python)


def test_run_loop_reports_progress_at_the_same_ticks_as_before():
    config, model = bound(0.2)
    seen = []
    rec, outcome = run_loop([config], SingleBackend(model), model, progress=seen.append)
    every = max(1, 400 // 100)
    assert seen == [k / 400 for k in range(0, 401, every)]
    assert outcome.status == ["ok"] and rec.n[0] == 401


def test_the_logs_compiled_kinematics_are_the_python_loops():
    from mjbound.metrics.log import derive_log
    from mjbound.sim.loop import simulate_one

    config, model, raw, _ = simulate_one(bound(0.3, **{"scenario.incline": 0.1})[0])
    on, off = config.gait.touch_on, config.gait.touch_off
    compiled = derive_log(model, raw, touch_on=on, touch_off=off)
    python = derive_log(model, raw, touch_on=on, touch_off=off, compiled=False)
    assert compiled["com_vel"][:, 0].std() > 0  # the trunk moved
    for key in compiled:
        assert compiled[key].tobytes() == python[key].tobytes(), key


def test_a_batch_of_bound_runs_is_the_same_compiled_on_threads_or_on_mujoco_batch(
        monkeypatch):
    """The bound's batch runs each member compiled on a thread; where MuJoCo's C
    functions are not found it steps them on `mujoco.batch`: the same results, a fall
    among them, and progress reported as members end."""
    from mjbound.sim import batch

    configs = [bound(0.4, **values)[0] for values in (
        {}, {"scenario.speed_command": "1.0", "scenario.initial_speed": 0.0},
        {"scenario.initial_pitch_rate": 5.0, "scenario.min_height": 0.45})]
    seen = []
    threads = batch.run_batch(configs, nthread=2, progress=seen.append)
    assert seen == sorted(seen) and seen[-1] == 1.0 and len(seen) >= 3
    monkeypatch.setattr(batch, "_compiled", lambda group, controller: False)
    stepped = batch.run_batch(configs, nthread=2)
    assert [r.summary["status"] for r in threads] == ["ok", "ok", "fell"]
    for a, b in zip(threads, stepped):
        for key in a.log:
            assert np.array_equal(a.log[key], b.log[key], equal_nan=a.log[key].dtype.kind == "f"), key
        assert {k: v for k, v in a.summary.items() if k != "wall_time_s"} == {
            k: v for k, v in b.summary.items() if k != "wall_time_s"}


@pytest.mark.parametrize("incline", [0.0, 0.05, -0.1])
def test_the_compiled_reschedule_gives_the_schedules_numpy_interpolation(incline):
    """Commands below, between and beyond the schedule's sets, on and between its
    slopes: the gains `bound_schedule.interpolate` gives and the posture
    `leg_reach`/`leg_offset` give at them, bit for bit."""
    from mjbound.control import bound_schedule, bound_tick
    from mjbound.robot.model import leg_offset, leg_reach

    config, model = bound(0.1, **{"scenario.incline": incline})
    ctl = Loop([config], SingleBackend(model), model).controller
    speeds, values, cols = ctl.schedule_of(0)
    assert len(speeds) >= 2 and len(cols) == values.shape[1]
    G = ctl._G
    for v in (0.1, 0.5, 0.73, 1.5, 2.2, 2.5, 3.4):
        ctl.v_s[:] = v
        bound_tick.reschedule(0, speeds, values, cols, G, ctl._M)
        table = bound_schedule.interpolate(speeds, values, np.array([v]))
        assert G[0, cols].tobytes() == table[0].tobytes(), v
        knee, thigh, free = (G[:, [c]].copy() for c in (
            bound_tick.TD_KNEE, bound_tick.THIGH, bound_tick.FREE))
        assert G[0, bound_tick.R_TD] == leg_reach(knee, thigh, free)[0, 0], v
        assert G[0, bound_tick.TD_OFFSET] == leg_offset(knee, thigh, free)[0, 0], v
        assert ctl._applied[0] == v
