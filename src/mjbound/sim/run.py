"""One run, end to end: simulate a config and reduce it to its log, strides and
summary (`output` writes them)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..config import RunConfig
from ..config.commands import parse
from ..metrics import energetics as energy
from ..metrics.contact import contacts, swings
from ..metrics.log import derive_log
from ..metrics.push_ends import (
    push_end_events,
    push_ends,
    rule_consistency,
    stride_push_ends,
)
from ..metrics.strides import strides
from ..metrics.summary import summarize
from .loop import simulate_one
from .setup import ControllerSpec


@dataclass
class RunResult:
    config: RunConfig
    log: dict[str, np.ndarray]
    strides: list[dict[str, float]]
    summary: dict


def run(config: RunConfig, *, progress: Callable[[float], None] | None = None,
        energetics: bool = False, controller: ControllerSpec = None) -> RunResult:
    """Simulate one configuration and reduce it to log, strides and summary.

    energetics: also replay the log for the energy bookkeeping (metrics.energetics,
    compiled: about 0.1 s per simulated second, less than the simulation's own time),
    filling its summary keys and stride columns.
    controller: as for `Loop`; default the controller the config names.
    """
    config, model, raw, outcome = simulate_one(config, progress=progress,
                                               controller=controller)
    return reduce_run(config, model, raw, outcome, 0, energetics=energetics)


def reduce_run(config: RunConfig, model, raw: dict, outcome, i: int, *,
               energetics: bool = False) -> RunResult:
    """Log, strides and summary of simulation i of an outcome (single run or batch)."""
    log = derive_log(model, raw, touch_on=config.gait.touch_on, touch_off=config.gait.touch_off)
    schedule = parse(config.scenario.speed_command, name="scenario.speed_command")
    log["speed_command"] = (schedule.at(log["time"]) if schedule is not None
                            else np.full(log["time"].shape, np.nan))
    found, swing_list = contacts(log), swings(log)
    rows = strides(log, found=found, swing_list=swing_list)
    events = push_end_events(log)
    stride_push_ends(rows, events)
    # after the first quarter, as the summary's other regularity figures: the start's
    # stances end however the drop makes them
    consistency = rule_consistency(push_ends(log, events=events,
                                             after=float(outcome.t_end[i]) / 4))
    summary = summarize(config, log, rows, status=outcome.status[i], reason=outcome.reason[i],
                        t_end=outcome.t_end[i], sim_steps=outcome.sim_steps[i],
                        wall_time_s=outcome.wall_time_s,
                        push_end_consistency=None if np.isnan(consistency) else consistency,
                        found=found, swing_list=swing_list)
    summary.update({k: None for k in energy.SUMMARY_KEYS})
    if energetics and len(log["time"]) > 1:
        totals, per_stride = energy.summarize(model, log, rows, config.substeps)
        summary.update(totals)
        for row, extra in zip(rows, per_stride):
            row.update(extra)
    return RunResult(config, log, rows, summary)
