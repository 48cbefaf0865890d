"""The energetics replay compiled (`metrics.energetics_replay`) against its Python
form through the bindings: the same works, energies, penetrations and torques, bit for
bit, on RK4 (a shove on a slope) and on the trapezoid of the other integrators."""

import numpy as np
import pytest

from mjbound.config import RunConfig, replace
from mjbound.config.scenarios import SCENARIOS
from mjbound.metrics import energetics
from mjbound.errors import UsageError
from mjbound.metrics.log import derive_log
from mjbound.robot.mujoco_c import functions
from mjbound.sim.loop import simulate_one

needs_c = pytest.mark.skipif(functions() is None,
                             reason="MuJoCo's C library not found: the replay runs in Python")


def replays(values):
    config, model, raw, _ = simulate_one(replace(RunConfig(), values))
    log = derive_log(model, raw, touch_on=config.gait.touch_on,
                     touch_off=config.gait.touch_off)
    return [energetics.replay(model, log, config.substeps, compiled=c) for c in (True, False)]


def flat(result):
    out = {}
    for key, value in result.items():
        if isinstance(value, dict):
            out.update({f"{key}.{k}": v for k, v in value.items()})
        else:
            out[key] = value
    return out


@needs_c
@pytest.mark.parametrize("values", [
    {**SCENARIOS["bound"], "scenario.duration": 0.8, "scenario.incline": 0.1,
     "scenario.push_time": 0.5, "scenario.push_speed": 0.5},
    {"scenario.duration": 0.4, "solver.integrator": "implicitfast"},
], ids=["rk4-shove-slope", "trapezoid"])
def test_the_compiled_replay_gives_the_python_replays_bits(values):
    compiled, python = (flat(r) for r in replays(values))
    assert compiled.keys() == python.keys()
    for key in compiled:
        assert np.ascontiguousarray(compiled[key]).tobytes() == \
            np.ascontiguousarray(python[key]).tobytes(), key
    # it measured something: the motors worked and the toes touched the ground
    assert compiled["work.actuator_positive"][-1] > 1.0
    assert compiled["penetration"].max() > 0.0
    if "scenario.push_speed" in values:
        # the shove's work is the kinetic energy it added, at one tick
        jumps = np.flatnonzero(np.diff(compiled["work.external"]))
        assert len(jumps) == 1 and compiled["work.external"][-1] > 5.0


def test_a_landing_is_the_toes_velocity_over_the_physics_step_before_it_touched():
    """Each landing the replay finds, checked against MuJoCo stepping the log's ticks
    again (each from its recorded state, with its controls): the toe's exact velocity
    (`mj_objectVelocity`) at the two physics steps before the step where it entered the
    ground, averaged, along the slope's normal and along the slope. And every stance
    of the gait begins with one landing."""
    import mujoco

    from mjbound.robot.model import INTEGRATION_STATE, TOE_RADIUS

    values = {**SCENARIOS["bound"], "scenario.duration": 1.2, "scenario.incline": 0.1}
    config, model, raw, _ = simulate_one(replace(RunConfig(), values))
    log = derive_log(model, raw, touch_on=config.gait.touch_on,
                     touch_off=config.gait.touch_off)
    landing = energetics.replay(model, log, config.substeps)["landing"]
    data = mujoco.MjData(model)
    slope = model.body("slope").id
    checked = 0
    for leg in (0, 1):
        site = model.site(("back_toe", "front_toe")[leg]).id
        ticks = np.flatnonzero(~np.isnan(landing[:, leg, 0]))
        # one landing per stance but the first (the start's drop is not one), each
        # before the controller's touchdown
        stances = np.flatnonzero(np.diff(log["leg_mode"][:, leg]) == 1) + 1
        assert len(ticks) >= 2 and len(ticks) == len(stances) - 1, (leg, ticks, stances)
        assert np.all(ticks <= stances[1:]) and np.all(stances[1:] - ticks < 40)
        for k in ticks:
            seen, touched = [], False
            for tick in (k - 2, k - 1):  # the steps of the two ticks that end at sample k
                mujoco.mj_setState(model, data, log["state"][tick], INTEGRATION_STATE)
                for _ in range(config.substeps):
                    mujoco.mj_forward(model, data)
                    rot, origin = data.xmat[slope].reshape(3, 3), data.xpos[slope]
                    depth = TOE_RADIUS - (data.site_xpos[site] - origin) @ rot[:, 2]
                    if depth > 0 and len(seen) >= 2:
                        touched = True
                        break
                    v = np.zeros(6)
                    mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_SITE, site, v,
                                             0)
                    seen.append(v[3:] @ rot[:, [2, 0]])
                    mujoco.mj_step(model, data)
                if touched:
                    break
            if not touched:  # it touched at the end of tick k - 1: sample k's state
                mujoco.mj_setState(model, data, log["state"][k], INTEGRATION_STATE)
                mujoco.mj_forward(model, data)
                rot, origin = data.xmat[slope].reshape(3, 3), data.xpos[slope]
                touched = TOE_RADIUS - (data.site_xpos[site] - origin) @ rot[:, 2] > 0
            assert touched, (leg, k)
            want = 0.5 * (seen[-2] + seen[-1])
            assert np.abs(landing[k, leg] - want).max() < 2e-4, (leg, k)
            assert want[0] < -0.3  # it moved into the ground
            checked += 1
    assert checked >= 4


def test_a_log_of_another_model_is_refused_in_one_line():
    config, model, raw, _ = simulate_one(replace(RunConfig(), {"scenario.duration": 0.05}))
    log = derive_log(model, raw, touch_on=config.gait.touch_on,
                     touch_off=config.gait.touch_off)
    log["state"] = log["state"][:, :-1]
    with pytest.raises(UsageError, match="a log of another model"):
        energetics.replay(model, log, config.substeps)
