"""The energetics replay compiled (`metrics.energetics_replay`) against its Python
form through the bindings: the same works, energies, penetrations and torques, bit for
bit, on RK4 (a shove on a slope) and on the trapezoid of the other integrators."""

import numpy as np
import pytest

from mjbound.config import RunConfig, replace
from mjbound.config.scenarios import SCENARIOS
from mjbound.metrics import energetics
from mjbound.metrics.log import derive_log
from mjbound.sim.loop import simulate_one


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
    """Each landing the replay finds, checked against MuJoCo stepping the log's state
    again: the toe's exact velocity (`mj_objectVelocity`) at the two physics steps
    before the step where it entered the ground, averaged, along the slope's normal and
    along the slope."""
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
        assert len(ticks) >= 2  # a stance or more per leg in 1.2 s
        for k in ticks[1:]:  # the first: the start's drop
            mujoco.mj_setState(model, data, log["state"][k - 2], INTEGRATION_STATE)
            seen, touched = [], False
            for _ in range(3 * config.substeps):
                mujoco.mj_forward(model, data)
                rot, origin = data.xmat[slope].reshape(3, 3), data.xpos[slope]
                depth = TOE_RADIUS - (data.site_xpos[site] - origin) @ rot[:, 2]
                if depth > 0 and len(seen) >= 2:
                    touched = True
                    break
                v = np.zeros(6)
                mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_SITE, site, v, 0)
                seen.append(v[3:] @ rot[:, [2, 0]])
                mujoco.mj_step(model, data)
            want = 0.5 * (seen[-2] + seen[-1])
            assert touched, (leg, k)
            assert np.abs(landing[k, leg] - want).max() < 2e-4, (leg, k)
            assert want[0] < -0.3  # it moved into the ground
            checked += 1
    assert checked >= 2
