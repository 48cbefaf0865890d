"""One run, end to end: simulate a config, derive its log, strides and summary, and
write them out."""

from __future__ import annotations

import csv
import json
import shutil
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from . import energetics as energy
from .config import RunConfig
from .metrics import derive_log, strides, summarize
from .model import Layout
from .simulation import simulate_one
from .speed import parse
from .stride_map import push_end_events, push_ends, rule_consistency, stride_push_ends


@dataclass
class RunResult:
    config: RunConfig
    log: dict[str, np.ndarray]
    strides: list[dict[str, float]]
    summary: dict


def run(config: RunConfig, *, progress: Callable[[float], None] | None = None,
        energetics: bool = False) -> RunResult:
    """Simulate one configuration and reduce it to log, strides and summary.

    energetics: also replay the log for the energy bookkeeping (energetics.py; about
    0.07 s per simulated second), filling its summary keys and stride columns.
    """
    from .gait_library import resolve

    config = resolve(config)
    model, raw, outcome = simulate_one(config, progress=progress)
    return reduce_run(config, model, raw, outcome, 0, energetics=energetics)


def reduce_run(config: RunConfig, model, raw: dict, outcome, i: int, *,
               energetics: bool = False) -> RunResult:
    """Log, strides and summary of simulation i of an outcome (single run or batch)."""
    log = derive_log(model, raw, touch_on=config.gait.touch_on, touch_off=config.gait.touch_off)
    schedule = parse(config.scenario.speed_command, name="scenario.speed_command")
    log["speed_command"] = (schedule.at(log["time"]) if schedule is not None
                            else np.full(log["time"].shape, np.nan))
    rows = strides(log)
    layout = Layout.of(model)
    events = push_end_events(log, config, layout)
    stride_push_ends(rows, events)
    # after the first quarter, as the summary's other regularity figures: the start's
    # stances end however the drop makes them
    consistency = rule_consistency(push_ends(log, config, layout, events=events,
                                             after=float(outcome.t_end[i]) / 4))
    summary = summarize(config, log, rows, status=outcome.status[i], reason=outcome.reason[i],
                        t_end=outcome.t_end[i], sim_steps=outcome.sim_steps[i],
                        wall_time_s=outcome.wall_time_s,
                        push_end_consistency=None if np.isnan(consistency) else consistency)
    summary.update({k: None for k in energy.SUMMARY_KEYS})
    if energetics and len(log["time"]) > 1:
        totals, per_stride = energy.summarize(model, log, rows, config.substeps)
        summary.update(totals)
        for row, extra in zip(rows, per_stride):
            row.update(extra)
    return RunResult(config, log, rows, summary)


STRIDE_COLUMNS = ("cycle", "t_start", "t_end", "duration_s", "distance_m", "mean_speed_mps",
                  "back_touchdown_angle_cmd", "front_touchdown_angle_cmd",
                  "back_touchdown_angle", "front_touchdown_angle", "back_stance_s",
                  "front_stance_s", "double_stance_s", "flight_s", "max_abs_pitch_rad",
                  "commanded_speed_mps", "speed_error_mps", "back_push_end",
                  "front_push_end", *energy.STRIDE_KEYS)


def write_outputs(result: RunResult, out: str | Path) -> Path:
    """Write summary.json, log.npz and strides.csv into out, all or nothing.

    The files are written into a temporary sibling folder that replaces out only when
    complete, so an interrupted write never leaves a half-written output folder.
    """
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        (tmp / "summary.json").write_text(json.dumps(result.summary, indent=2) + "\n")
        save_npz(tmp / "log.npz", result.log)
        with open(tmp / "strides.csv", "w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=STRIDE_COLUMNS)
            writer.writeheader()
            writer.writerows(result.strides)
        if out.exists():
            shutil.rmtree(out)
        tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out


def save_npz(path: str | Path, arrays: dict[str, np.ndarray]) -> None:
    """np.savez_compressed with fixed zip timestamps, so equal logs are equal files."""
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, array in arrays.items():
            info = zipfile.ZipInfo(f"{name}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            with zf.open(info, "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, np.asanyarray(array), allow_pickle=False)


def read_log(path: str | Path) -> dict[str, np.ndarray]:
    """log.npz (or a run folder holding it) as a dict of arrays."""
    path = Path(path)
    if path.is_dir():
        path = path / "log.npz"
    with np.load(path, allow_pickle=False) as npz:
        return {k: npz[k] for k in npz.files}
