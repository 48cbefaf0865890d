"""`mjbound reproduce`: the paper's experiments with their defaults, their videos,
filmstrips and figures, and `report.md` comparing the paper's numbers with ours.

Each experiment is a normal run whose outputs (summary.json, log.npz, strides.csv) go
to `runs/<name>/`; every figure and video is then drawn from the log read back from
disk, as `mjbound render` / `mjbound plot` would. `reproduce.json` is the
machine-readable summary.

Call `mjbound.viz.gl.ensure()` before this module is imported (it renders).
"""

from __future__ import annotations

import json
import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .. import config as cfg
from ..analysis.contact_convergence import HARD_FLOOR
from ..config import paths
from ..config.commands import parse
from ..config.scenarios import PAPER_SCHEDULE, SCENARIOS
from ..metrics.strides import cycle_with_flight
from ..metrics.summary import TRACKING_TOLERANCE, tracking_summary
from ..robot.model import build_model
from ..scale.sweep import define, load_results, plot, run_sweep
from ..sim.output import read_log, write_outputs
from ..sim.run import run
from ..viz import figures
from ..viz.render import VideoOptions, filmstrip, write_video


@dataclass(frozen=True)
class Experiment:
    name: str
    title: str
    values: dict
    video: bool
    strip: bool


EXPERIMENTS = (
    Experiment("flat_open_loop", "Open loop, flat ground",
               {"scenario.controller": "open-loop", "scenario.duration": 10.0}, True, True),
    # the speed rows run the speed commands' controller, ours, beyond the paper's law
    # (docs/bound.md), from its start; the paper's own law is the next row
    Experiment("flat_speed_control", "Speed control (our bound controller), paper's schedule",
               {**SCENARIOS["speed-control"]}, True, False),
    Experiment("flat_paper_pd", "Speed control (paper's eq. 9), paper's schedule",
               {"scenario.controller": "paper-pd", "scenario.speed_command": PAPER_SCHEDULE,
                "scenario.duration": 12.0}, False, False),
    Experiment("incline_open_loop", "Open loop, 0.1 rad incline",
               {"scenario.controller": "open-loop", "scenario.duration": 10.0,
                "scenario.incline": 0.1}, True, True),
    Experiment("incline_speed_control", "Speed control (our bound controller), paper's "
               "schedule, 0.1 rad incline",
               {**SCENARIOS["speed-control"], "scenario.incline": 0.1}, False, False),
    # our gait-library tracking controller, which the bound does not yet match uphill;
    # its library and gains were searched on the hard floor and it falls on the foot pad
    # (docs/tracking/README.md), so it runs there
    Experiment("flat_tracking", "Speed control (our tracking controller, on the hard "
               "floor), paper's schedule",
               {"scenario.controller": "tracking", "scenario.speed_command": PAPER_SCHEDULE,
                "scenario.duration": 12.0, **HARD_FLOOR}, False, False),
    Experiment("incline_tracking", "Speed control (our tracking controller, on the hard "
               "floor), paper's schedule, 0.1 rad incline",
               {"scenario.controller": "tracking", "scenario.speed_command": PAPER_SCHEDULE,
                "scenario.duration": 12.0, "scenario.incline": 0.1, **HARD_FLOOR},
               False, False),
)

#: The paper's reported results (its section 5 and Figs. 4-9).
PAPER = {
    "flat_open_loop": {"distance_m": "≈ 16", "mean_speed_mps": "≈ 1.5", "cycles": "16"},
    "flat_speed_control": {"tracking": "settles \"in a few running cycles\"",
                           "command": "2.5 from 0 s, 1.6 from 6.2 s"},
    "flat_paper_pd": {"tracking": "settles \"in a few running cycles\"",
                      "command": "2.5 from 0 s, 1.6 from 6.2 s"},
    "incline_open_loop": {"note": "bounds uphill (snapshots only)"},
    "incline_speed_control": {"note": "not reported"},
    "flat_tracking": {"tracking": "settles \"in a few running cycles\"",
                      "command": "2.5 from 0 s, 1.6 from 6.2 s"},
    "incline_tracking": {"note": "not reported"},
}


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def reproduce(out: str | Path = "renders", *, fast: bool = False, base: cfg.RunConfig | None = None,
              quality: str = "standard", progress: Callable[[str, float], None] | None = None
              ) -> dict:
    """Run every experiment, render and plot it, write report.md; returns the summary.

    fast: 2 s runs and small, short videos (for tests and smoke checks).
    Files are built in a temporary folder and moved into out only when all are done.
    """
    base = base or cfg.RunConfig()
    out = Path(out)
    # only a new or empty folder or an earlier reproduction is written (never a user's)
    paths.check_output_folder(out, paths.REPRODUCE_OUTPUTS)
    out.mkdir(parents=True, exist_ok=True)
    for leftover in out.glob(".reproduce.*"):  # of a killed reproduction
        if leftover.is_dir() and not leftover.is_symlink():
            shutil.rmtree(leftover, ignore_errors=True)
    tmp = paths.make_temp_folder(out, ".reproduce.")
    video = (VideoOptions(width=320, height=240, fps=15, quality="fast") if fast
             else VideoOptions(quality=quality))
    t0 = time.perf_counter()
    results = {}
    try:
        for k, exp in enumerate(EXPERIMENTS):
            tag = f"[{k + 1}/{len(EXPERIMENTS)}] {exp.name}"
            values = dict(exp.values)
            if fast:
                values["scenario.duration"] = 2.0
            config = cfg.replace(base, values)
            _log(f"{tag}: simulating {config.scenario.duration:g} s")
            result = run(config, energetics=True)
            run_dir = write_outputs(result, tmp / "runs" / exp.name)
            log = read_log(run_dir)  # figures and videos come from the log on disk
            entry = {"title": f"{exp.title}, {config.scenario.duration:g} s", "run": f"runs/{exp.name}",
                     "summary": {k2: v for k2, v in result.summary.items() if k2 != "config"},
                     "files": {}}
            if parse(config.scenario.speed_command) is not None:
                entry["command"] = config.scenario.speed_command
                entry["tracking"] = tracking_summary(result.strides,
                                                     config.scenario.speed_command)
            model = build_model(result.config)
            if exp.video:
                _log(f"{tag}: rendering video")
                info = write_video(model, log, tmp / f"{exp.name}.mp4", options=video,
                                   progress=(lambda f, n=exp.name: progress(n, f))
                                   if progress else None)
                entry["files"]["video"] = Path(info["path"]).name
            if exp.strip and result.strides:
                # the paper's cycle 10, or the next one with a flight phase
                k = cycle_with_flight(result.strides, 10)
                row = result.strides[min(len(result.strides) - 1, 10) if k is None else k]
                info = filmstrip(model, log, tmp / f"{exp.name}_filmstrip.png",
                                 t_start=row["t_start"], t_end=row["t_end"],
                                 width=200 if fast else 320, height=200 if fast else 320)
                entry["files"]["filmstrip"] = Path(info["path"]).name
            _log(f"{tag}: figures")
            for fig, path in figures.plot_all(log, tmp, prefix=f"{exp.name}_").items():
                entry["files"][fig] = path.name
            entry["files"]["energy"] = figures.energy(
                model, log, tmp / f"{exp.name}_energy.png", result.config.substeps).name
            results[exp.name] = entry
        _log("[map] survival over the touchdown angles (batched sweep)")
        survival = survival_map(base, tmp, fast=fast)
        summary = {"fast": fast, "wall_time_s": time.perf_counter() - t0,
                   "experiments": results, "survival_map": survival}
        (tmp / "report.md").write_text(report_markdown(summary))
        (tmp / "reproduce.json").write_text(json.dumps(summary, indent=2) + "\n")
        names = [item.name for item in tmp.iterdir()]
        for item in tmp.iterdir():  # move everything in, replacing older outputs
            target = out / item.name
            if target.is_dir():  # an earlier reproduction's (checked above)
                shutil.rmtree(target)
            item.replace(target)
        paths.write_marker(out, "reproduce", names)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return summary


#: A run whose late stride periods scatter less than this counts as regular (docs/analysis).
REGULAR_PERIOD_CV = 0.1


def survival_map(base: cfg.RunConfig, out: Path, *, fast: bool) -> dict:
    """How long the open-loop bound survives over the two touchdown angles (+-0.1 rad
    around the defaults), one batched sweep; its heatmap goes into the report."""
    g = base.gait
    n, duration = (3, 2.0) if fast else (7, 10.0)
    grids = [f"gait.back_touchdown_angle={g.back_touchdown_angle - 0.1}:"
             f"{g.back_touchdown_angle + 0.1}:{n}",
             f"gait.front_touchdown_angle={g.front_touchdown_angle - 0.1}:"
             f"{g.front_touchdown_angle + 0.1}:{n}"]
    sweep = define(cfg.replace(base, {"scenario.duration": duration}), grids)
    folder = out / "survival_map"
    summary = run_sweep(sweep, folder, chunk=64)
    png = plot(folder, "t_end_s", out / "survival_map.png")
    # the same runs coloured by how regular their strides are: where a period-one gait
    # (and so a fixed point of the return map) could be
    regularity = plot(folder, "stride_period_cv", out / "regularity_map.png")
    _, rows = load_results(folder)
    cvs = [float(r["stride_period_cv"]) for r in rows
           if r["status"] == "ok" and r.get("stride_period_cv") not in (None, "", "None")]
    return {**summary, "out": "survival_map", "figure": png.name,
            "regularity_figure": regularity.name,
            "regular": int(sum(cv < REGULAR_PERIOD_CV for cv in cvs)),
            "min_stride_period_cv": min(cvs) if cvs else None,
            "duration_s": duration, "grid": grids}


def _fmt(x, digits=2) -> str:
    if isinstance(x, float):
        return "—" if not np.isfinite(x) else f"{x:.{digits}f}"
    return "—" if x is None else str(x)


def _command_text(command: str) -> str:
    """A speed command in words: '1.8' -> '1.8', '2.5@0,1.6@6.2' -> '2.5 from 0 s, 1.6
    from 6.2 s'."""
    schedule = parse(command) if command else None
    if schedule is None:
        return "—"
    if len(schedule.times) == 1:
        return f"{schedule.speeds[0]:g}"
    return ", ".join(f"{v:g} from {t:g} s" for t, v in zip(schedule.times, schedule.speeds))


def report_markdown(summary: dict) -> str:
    ex = summary["experiments"]
    lines = ["# mjbound reproduction of Ganesh Kumar & Pathak (2013)", "",
             "Generated by `mjbound reproduce`" + (" (fast mode: 2 s runs)" if summary["fast"]
                                                   else "") + f" in {summary['wall_time_s']:.0f} s.",
             "Every number below comes from the run folders under `runs/`.", "",
             "## Paper against ours", "",
             "| experiment | quantity | paper | ours |", "|---|---|---|---|"]
    for name, entry in ex.items():
        s, paper = entry["summary"], PAPER.get(name, {})
        lines.append(f"| {entry['title']} | status | — | {s['status']}"
                     + (f" ({s['reason']})" if s["reason"] else "") + " |")
        lines.append(f"| | distance (m) | {paper.get('distance_m', '—')} | {_fmt(s['distance_m'])} |")
        lines.append(f"| | mean speed (m/s) | {paper.get('mean_speed_mps', '—')} | "
                     f"{_fmt(s['mean_speed_mps'])} |")
        lines.append(f"| | bounding cycles | {paper.get('cycles', '—')} | {s['cycles']} "
                     f"({_fmt(s['stride_frequency_hz'])} Hz) |")
        lines.append(f"| | double stance / true-bound cycles | — | "
                     f"{100 * s['double_stance_fraction']:.1f} % / "
                     f"{100 * s['bound_cycle_fraction']:.0f} % |")
        clearance = s.get("median_swing_clearance_m")
        lines.append(f"| | swing strikes (impulse) / swing clearance² | — | "
                     f"{s['swing_strikes']} ({s['swing_strike_impulse_ns']:.0f} N s) / "
                     + ("—" if clearance is None else f"{1000 * clearance:.0f} mm") + " |")
        if s.get("max_toe_penetration_m") is not None:
            lines.append(f"| | peak toe penetration² | — | "
                         f"{1000 * s['max_toe_penetration_m']:.1f} mm |")
        if s.get("cost_of_transport") is not None:
            lines.append(f"| | cost of transport¹ (energy balance error) | — | "
                         f"{s['cost_of_transport']:.2f} ({100 * s['energy_balance_error']:.2f} %) |")
        if "tracking" in entry:
            tr = entry["tracking"]
            tol = f"±{100 * TRACKING_TOLERANCE:.0f} %"
            lines.append(f"| | speed command (m/s) | {paper.get('command', '—')} | "
                         f"{_command_text(entry.get('command', ''))}; measured mean "
                         f"{_fmt(s['mean_speed_mps'])} |")
            settle = (f"never settles within {tol}" if tr["settle_strides"] is None else
                      f"settles in {tr['settle_strides']} strides, RMS error after settling "
                      f"{_fmt(tr['speed_rms_error_mps'])} m/s")
            lines.append(f"| | tracking | {paper.get('tracking', '—')} | {settle} |")
            for seg in tr["segments"]:
                share = seg["on_command_share"]
                ours = ("— (fewer than 5 strides)" if share is None else
                        f"{100 * share:.0f} % of strides from the 5th within {tol} "
                        f"({seg['strides']} strides)")
                lines.append(f"| | on command, {seg['speed_mps']:g} m/s from "
                             f"{seg['t_start']:g} s | — | {ours} |")
        if "note" in paper:
            lines.append(f"| | note | {paper['note']} | |")
    lines += ["", "¹ Cost of transport: the actuators' positive work W+ (motors and leg "
              "servos, J) over m g d, with m the robot's total mass (kg), g = 9.81 m/s² and "
              "d the distance the centre of mass moved along the ground (m); dimensionless. "
              "The energy balance error is the residual of E(end) - E(start) = W_actuators + "
              "W_dampers + W_contact over W+ (`metrics/energetics.py`).", "",
              "² A swing strike is a ground contact the controller did not take for a "
              "touchdown (a toe stub after lift-off, a scuff); the swing clearance is the "
              "worse leg's median over its swings of the toe's highest point above the "
              "ground; the peak penetration is the deepest any toe went into the ground at "
              "any physics step (the foot pad: a toe's contact force rises from zero over "
              "2 mm, a 0.5 ms contact time constant beyond, at a 0.25 ms step). The floor, "
              "and why the paper's law strikes: docs/floor.md."]
    sm = summary.get("survival_map")
    if sm:
        lines += ["", "## Survival over the touchdown angles", "",
                  f"{sm['points']} open-loop runs of {sm['duration_s']:g} s, one batched sweep "
                  f"(`survival_map/results.csv`): {sm['ok']} ran to the end, {sm['fell']} fell. "
                  "Colour: seconds survived.", "", f"![survival map]({sm['figure']})"]
        if sm.get("regularity_figure"):
            lines += ["", f"The same runs coloured by the stride period's coefficient of "
                      f"variation after the first quarter (0: period one): "
                      f"{sm['regular']} of them below {REGULAR_PERIOD_CV:g}, the lowest "
                      f"{_fmt(sm['min_stride_period_cv'], 3)}. The bounds around the "
                      "default gait are chaotic (docs/analysis).", "",
                      f"![regularity map]({sm['regularity_figure']})"]
    lines += ["", "## Figures and videos", ""]
    for name, entry in ex.items():
        lines += [f"### {entry['title']}", ""]
        for kind, fname in entry["files"].items():
            if fname.endswith(".mp4"):
                lines.append(f"- video: [{fname}]({fname})")
            else:
                lines += [f"![{name} {kind}]({fname})", ""]
        lines.append("")
    return "\n".join(lines) + "\n"
