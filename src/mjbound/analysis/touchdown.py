"""How well a controller dates its touchdowns: each touchdown it records, against the
true time found by replaying the tick it happened in one physics step at a time."""

from __future__ import annotations

import mujoco
import numpy as np

from ..config import RunConfig
from ..control.base import STANCE, SWING
from ..sim.loop import Loop, SingleBackend
from ..sim.setup import prepare


def touchdown_errors(config: RunConfig) -> np.ndarray:
    """(k,) s: |dated - true| for each swing-to-stance change of the run, the true time
    the first physics step of that tick whose touch force exceeds gait.touch_on.

    A change seen at a tick happened within the last one: that tick is replayed from
    its start with its own commands (MuJoCo is deterministic, so the replay is the
    run's own trajectory)."""
    config, model = prepare(config)
    loop = Loop([config], SingleBackend(model), model, record=False)
    data, ly = loop.backend.data, loop.layout
    on = config.gait.touch_on
    last, last_ctrl, errors = None, None, []
    while loop.k < loop.nticks:
        start = mujoco.MjData(model)
        mujoco.mj_copyData(start, model, data)
        mode = loop.state.mode[0].copy()
        if not loop.tick():
            break
        landed = (loop.state.mode[0] == STANCE) & (mode == SWING)
        if landed.any() and last is not None:
            last.ctrl[:] = last_ctrl
            for _ in range(config.substeps):
                mujoco.mj_step(model, last)
                for leg in np.flatnonzero(landed & (last.sensordata[ly.touch] > on)):
                    errors.append(abs(loop.state.t_switch[0, leg] - last.time))
                    landed[leg] = False
        last, last_ctrl = start, data.ctrl.copy()
    return np.array(errors)
