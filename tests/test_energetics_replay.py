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
