"""Parameter sweeps: a grid or a random sample over any config fields, run in
batches (`mjbound.sim.batch`), locally or on a Dask cluster, resumable.

A sweep folder holds `sweep.json` (the full definition: base config, varied fields,
points; rerunning it reproduces the sweep), `results.csv` (one row per point,
appended as chunks finish: `index`, a column per varied field under its dotted
name, `status`, then the summary figures under their summary.json names) and a plot.
An interrupted sweep continues where it stopped: rows already in results.csv are
not recomputed.
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from .. import config as cfg
from ..config import paths
from ..config.io import read_json
from ..config.stamp import save_figure
from ..sim.setup import configure
from .chunk import run_chunk
from .distributed import client, run_chunks

#: The summary figures written to results.csv, in order.
FIGURES = ("status", "reason", "t_end_s", "duration_s", "distance_m", "mean_speed_mps",
           "cycles", "stride_frequency_hz", "bound_cycle_fraction", "double_stance_fraction",
           "flight_fraction", "max_abs_pitch_rad", "stride_period_cv", "stride_speed_cv",
           "push_end_consistency", "incline_rad", "settle_strides",
           "speed_rms_error_mps", "cost_of_transport", "energy_balance_error", "sim_steps")
MAX_POINTS = 100_000
#: The statuses a run ends with (sim.loop).
STATUSES = ("ok", "fell", "diverged")
#: Figures that are shares (0 to 1), whole counts, and never negative: what a row of
#: results.csv is checked against on resume.
_SHARES = ("bound_cycle_fraction", "double_stance_fraction", "flight_fraction")
_COUNTS = ("cycles", "settle_strides", "sim_steps")
_NON_NEGATIVE = ("t_end_s", "duration_s", "stride_frequency_hz", "max_abs_pitch_rad",
                 "stride_period_cv", "stride_speed_cv", "speed_rms_error_mps")
#: Units of the summary figures, for plot axes.
FIGURE_UNITS = {"t_end_s": "s", "duration_s": "s", "distance_m": "m", "mean_speed_mps": "m/s",
                "stride_frequency_hz": "Hz", "max_abs_pitch_rad": "rad",
                "incline_rad": "rad", "speed_rms_error_mps": "m/s"}
#: How a figure is named on a plot's axis (its unit follows in brackets).
FIGURE_LABELS = {"t_end_s": "time survived", "duration_s": "duration",
                 "distance_m": "distance", "mean_speed_mps": "mean speed",
                 "cycles": "bounding cycles", "stride_frequency_hz": "stride frequency",
                 "bound_cycle_fraction": "share of true-bound cycles",
                 "double_stance_fraction": "share of double stance",
                 "flight_fraction": "share of flight", "max_abs_pitch_rad": "peak |pitch|",
                 "stride_period_cv": "stride period CV", "stride_speed_cv": "stride speed CV",
                 "push_end_consistency": "push-end consistency", "incline_rad": "incline",
                 "settle_strides": "strides to settle", "speed_rms_error_mps": "speed RMS error",
                 "cost_of_transport": "cost of transport",
                 "energy_balance_error": "energy balance error", "sim_steps": "physics steps"}


def axis_label(name: str) -> str:
    """A figure or config field as a plot names it: words and unit, e.g. "time
    survived (s)", "back touchdown angle (rad)" for gait.back_touchdown_angle."""
    if name in FIGURES:
        words, unit = FIGURE_LABELS.get(name, name.replace("_", " ")), FIGURE_UNITS.get(name, "")
    else:
        words = name.rpartition(".")[2].replace("_", " ")
        unit = cfg.field_of(name)[1].metadata.get("unit", "")
    return f"{words} ({unit})" if unit and unit != "-" else words


class SweepError(cfg.ConfigError):
    """A bad sweep definition (exit status 2)."""


def parse_grid(item: str, *, need_count: bool = True) -> tuple[str, float, float, int | None]:
    """`FIELD=START:STOP:N` (or `FIELD=LO:HI` for random sampling)."""
    name, eq, spec = item.partition("=")
    name = name.strip()
    parts = spec.split(":")
    if not eq or len(parts) not in (2, 3):
        raise SweepError(f"--grid {item!r} is not FIELD=START:STOP:N")
    section, f = cfg.field_of(name)
    if isinstance(f.default, str):
        raise SweepError(f"--grid {item!r}: {name} is not a number field")
    try:
        start, stop = float(parts[0]), float(parts[1])
        n = int(parts[2]) if len(parts) == 3 else None
    except ValueError:
        raise SweepError(f"--grid {item!r}: START and STOP must be numbers and N a whole "
                         "number") from None
    if need_count and (n is None or n < 1):
        raise SweepError(f"--grid {item!r}: N must be a whole number >= 1")
    if not (math.isfinite(start) and math.isfinite(stop)):
        raise SweepError(f"--grid {item!r}: START and STOP must be finite")
    return name, start, stop, n


@dataclass
class Sweep:
    base: cfg.RunConfig
    fields: list[str]
    points: list[dict[str, float]]
    mode: str  # "grid" or "random"
    seed: int | None
    shape: list[int] | None  # grid sizes per field

    def configs(self) -> list[cfg.RunConfig]:
        return [cfg.replace(self.base, p) for p in self.points]

    def to_dict(self) -> dict:
        return {"base": self.base.to_dict(), "fields": self.fields, "mode": self.mode,
                "seed": self.seed, "shape": self.shape, "points": self.points}

    @classmethod
    def from_dict(cls, d: dict) -> "Sweep":
        return cls(cfg.from_dict(d["base"]), list(d["fields"]), [dict(p) for p in d["points"]],
                   d["mode"], d.get("seed"), d.get("shape"))


def _is_int(name: str) -> bool:
    _, f = cfg.field_of(name)
    kind = f.type if isinstance(f.type, type) else {"int": int}.get(str(f.type), float)
    return kind is int


def _typed(name: str, value: float):
    return int(round(value)) if _is_int(name) else float(value)


def _check_whole(item: str, name: str, values) -> None:
    """A whole-number field swept only over whole numbers (no silent rounding)."""
    if not _is_int(name):
        return
    bad = [v for v in values if abs(v - round(v)) > 1e-9]
    if bad:
        raise SweepError(f"--grid {item!r}: {name} takes whole numbers, and this grid has "
                         f"{', '.join(f'{v:g}' for v in bad[:3])}: choose START, STOP and N "
                         "so that every value is whole")


def define(base: cfg.RunConfig, grids: Sequence[str], *, samples: int | None = None,
           seed: int = 0) -> Sweep:
    """A sweep over the product of the grids, or `samples` random points in their
    ranges; every point is validated here, before anything runs or is written."""
    if not grids:
        raise SweepError("nothing to sweep: give at least one --grid FIELD=START:STOP:N")
    specs = [parse_grid(g, need_count=samples is None) for g in grids]
    names = [s[0] for s in specs]
    if len(set(names)) != len(names):
        raise SweepError(f"--grid names a field twice: {', '.join(names)}")
    if samples is None:
        axes = [np.linspace(a, b, n) for _, a, b, n in specs]
        for item, (name, *_), axis in zip(grids, specs, axes):
            _check_whole(item, name, axis)
        total = math.prod(len(ax) for ax in axes)
        if total > MAX_POINTS:
            raise SweepError(f"the grid has {total} points, more than {MAX_POINTS}")
        mesh = np.meshgrid(*axes, indexing="ij")
        points = [{n: _typed(n, m.flat[i]) for n, m in zip(names, mesh)} for i in range(total)]
        mode, shape = "grid", [len(ax) for ax in axes]
    else:
        if not 1 <= samples <= MAX_POINTS:
            raise SweepError(f"--samples {samples} is out of range: valid is [1, {MAX_POINTS}]")
        ints = [g for g, (name, *_) in zip(grids, specs) if _is_int(name)]
        if ints:
            raise SweepError(f"--grid {ints[0]!r}: a whole-number field cannot be sampled at "
                             "random (draws would be rounded): sweep it as a grid "
                             "without --samples")
        rng = np.random.default_rng(seed)
        draws = rng.uniform([s[1] for s in specs], [s[2] for s in specs],
                            size=(samples, len(specs)))
        points = [{n: _typed(n, v) for n, v in zip(names, row)} for row in draws]
        mode, shape = "random", None
    sweep = Sweep(base, names, points, mode, seed if samples is not None else None, shape)
    for i, p in enumerate(points):  # refuse a bad point now, naming it
        try:
            cfg.replace(base, p)
        except cfg.ConfigError as exc:
            raise SweepError(f"sweep point {i} ({', '.join(f'{k}={v:g}' for k, v in p.items())}): "
                             f"{exc}") from None
    configure(base)  # the controller and its command (no grid field can change them)
    return sweep


def columns(sweep: Sweep) -> list[str]:
    return ["index", *sweep.fields, *FIGURES]


def row_of(sweep: Sweep, index: int, summary: dict) -> dict:
    row = {"index": index, **sweep.points[index]}
    row.update({k: summary.get(k) for k in FIGURES})
    return row


def _number(text: str, *, count: bool = False) -> float | None:
    if text in ("", "None"):
        return None
    value = float(text)  # ValueError: not a number
    if count and value != int(value):
        raise ValueError(text)
    return value


def _row_ok(sweep: Sweep, row: dict) -> bool:
    """Whether a results.csv row is whole and consistent with its sweep point (a torn
    or garbled row is not)."""
    if None in row or any(v is None for v in row.values()):  # too many or too few fields
        return False
    try:
        index = int(row["index"])
        if not 0 <= index < len(sweep.points) or row["status"] not in STATUSES:
            return False
        for name, value in sweep.points[index].items():
            if float(row[name]) != float(value):
                return False
        numbers = {k: _number(row[k], count=k in _COUNTS) for k in FIGURES
                   if k not in ("status", "reason")}
    except (ValueError, KeyError, TypeError, OverflowError):
        return False
    if any(v is not None and not math.isfinite(v) for k, v in numbers.items()
           if k not in ("cost_of_transport", "energy_balance_error")):
        return False
    if any(numbers[k] is not None and not 0.0 <= numbers[k] <= 1.0 for k in _SHARES):
        return False
    return not any(numbers[k] is not None and numbers[k] < 0
                   for k in (*_COUNTS, *_NON_NEGATIVE))


def read_done(path: Path, sweep: Sweep | None = None) -> dict[int, dict]:
    """The rows of results.csv by index. With the sweep, every row is checked
    (`_row_ok`) and a torn or corrupt one dropped (its point is computed again); if
    any is dropped the file is rewritten, atomically, without it."""
    if not path.is_file():
        return {}
    try:
        with open(path, encoding="utf-8", newline="") as fh:
            text = fh.read()
    except UnicodeDecodeError:
        text = ""
    except OSError as exc:
        raise SweepError(f"{str(path)!r} cannot be read ({exc.strerror or exc})") from None
    rows = list(csv.DictReader(io.StringIO(text)))
    if sweep is None:
        return {int(r["index"]): r for r in rows}
    header = next(csv.reader(io.StringIO(text)), [])
    torn_end = bool(text) and not text.endswith("\n")  # a write stopped mid-row
    if torn_end and rows:
        rows = rows[:-1]
    good: dict[int, dict] = {}
    if header == columns(sweep):
        for r in rows:
            if _row_ok(sweep, r) and int(r["index"]) not in good:
                good[int(r["index"])] = r
    if header != columns(sweep) or torn_end or len(good) != len(rows):
        tmp = path.with_name(path.name + ".partial")
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            writer = csv.DictWriter(fh, fieldnames=columns(sweep))
            writer.writeheader()
            writer.writerows(good.values())
        tmp.replace(path)
    return good


def _read_definition(spec: Path, out: Path) -> dict:
    data = read_json(spec, f"--out {str(out)!r}: sweep.json")
    if not isinstance(data, dict) or not {"base", "fields", "points", "mode"} <= set(data):
        raise SweepError(f"--out {str(out)!r}: sweep.json is not a sweep definition (delete "
                         "the folder to start over)")
    return data


def prepare(out: Path, sweep: Sweep) -> dict[int, dict]:
    """Create out with sweep.json, or check that it holds this same sweep; the rows
    already done (torn or corrupt ones dropped). Only a new or empty folder, or
    mjbound's own sweep folder, is accepted (`paths.check_output_folder`)."""
    definition = sweep.to_dict()
    resuming = paths.check_output_folder(out, paths.SWEEP_OUTPUTS)
    spec = out / "sweep.json"
    if resuming:
        if _read_definition(spec, out) != json.loads(json.dumps(definition)):
            raise SweepError(f"{out} holds a different sweep (its sweep.json differs): choose "
                             "another --out, or delete it to start over")
        if paths.read_marker(out) is None:  # written before the marker existed
            paths.write_marker(out, "sweep")
        return read_done(out / "results.csv", sweep)
    out.mkdir(parents=True, exist_ok=True)
    paths.write_marker(out, "sweep")
    tmp = spec.with_suffix(".json.partial")
    tmp.write_text(json.dumps(definition, indent=1) + "\n")
    tmp.replace(spec)
    return {}


def run_sweep(sweep: Sweep, out: str | Path, *, chunk: int = 32, nthread: int = 0,
              scheduler: str | None = None, energetics: bool = False,
              progress: Callable[[float], None] | None = None) -> dict:
    """Run the sweep's missing points into out; returns a summary of the sweep."""
    out = Path(out)
    if chunk < 1:
        raise SweepError(f"--chunk {chunk} must be at least 1")
    # connect first: a sweep that cannot start leaves no folder behind
    dask = client(scheduler) if scheduler is not None else None
    try:
        return _run(sweep, out, chunk, nthread, dask, energetics, progress)
    finally:
        if dask is not None:
            dask.close()


def _run(sweep: Sweep, out: Path, chunk: int, nthread: int, dask, energetics: bool,
         progress: Callable[[float], None] | None) -> dict:
    done = prepare(out, sweep)
    todo = [i for i in range(len(sweep.points)) if i not in done]
    chunks = [todo[k:k + chunk] for k in range(0, len(todo), chunk)]
    configs = sweep.configs()
    results_path = out / "results.csv"
    new_file = not results_path.is_file()
    finished = len(done)
    with open(results_path, "a", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns(sweep))
        if new_file:
            writer.writeheader()
            fh.flush()

        def write(ix: list[int], summaries: list[dict]) -> None:
            nonlocal finished
            for i, s in zip(ix, summaries):
                writer.writerow(row_of(sweep, i, s))
            fh.flush()  # a row on disk is a row that a resumed sweep skips
            finished += len(ix)
            if progress is not None:
                progress(finished / len(sweep.points))

        payload = [[configs[i].to_dict() for i in ix] for ix in chunks]
        if dask is None:
            for ix, p in zip(chunks, payload):
                write(ix, run_chunk(p, nthread, energetics))
        else:
            run_chunks(dask, chunks, payload, nthread, write, energetics)
    rows = read_done(results_path)
    statuses = [rows[i]["status"] for i in sorted(rows)]
    return {"points": len(sweep.points), "computed": len(todo), "reused": len(done),
            "ok": statuses.count("ok"), "fell": statuses.count("fell"),
            "diverged": statuses.count("diverged"), "out": str(out)}


def load_results(out: str | Path) -> tuple[Sweep, list[dict]]:
    out = Path(out)
    sweep = Sweep.from_dict(_read_definition(out / "sweep.json", out))
    rows = read_done(out / "results.csv")
    return sweep, [rows[i] for i in sorted(rows)]


def plot(out: str | Path, figure: str = "mean_speed_mps", path: str | Path | None = None) -> Path:
    """A line plot (one varied field) or heatmap (two, grid) of a summary figure; a
    scatter for random samples. Failed runs are shown as gaps (NaN)."""
    # matplotlib takes half a second to load: only when a sweep is plotted
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # after the Agg backend is chosen

    if figure not in FIGURES or figure in ("status", "reason"):
        raise SweepError(f"--plot {figure!r} is not a numeric summary figure: choose one of "
                         f"{', '.join(f for f in FIGURES if f not in ('status', 'reason'))}")
    sweep, rows = load_results(out)
    path = Path(path) if path else Path(out) / f"{figure}.png"

    survival = figure == "t_end_s"  # how long each run lasted: failures are the point

    def value(r):
        v = r.get(figure)
        usable = v not in (None, "", "None") and (survival or r["status"] == "ok")
        return float(v) if usable else np.nan

    label = axis_label
    by_index = {int(r["index"]): r for r in rows}
    vals = np.array([value(by_index[i]) if i in by_index else np.nan
                     for i in range(len(sweep.points))])
    fig, ax = plt.subplots(figsize=(7, 5))
    f0 = sweep.fields[0]
    x = np.array([p[f0] for p in sweep.points])
    if len(sweep.fields) == 1:
        order = np.argsort(x)
        ax.plot(x[order], vals[order], "o-")
        ax.set_xlabel(label(f0))
        ax.set_ylabel(label(figure))
        bad = np.isnan(vals)
        if bad.any():
            ax.plot(x[bad], np.full(bad.sum(), np.nanmin(vals) if (~bad).any() else 0), "rx",
                    label="not ok")
            ax.legend()
    elif sweep.mode == "grid" and len(sweep.fields) == 2:
        f1 = sweep.fields[1]
        grid = vals.reshape(sweep.shape)
        xs = sorted({p[f0] for p in sweep.points})
        ys = sorted({p[f1] for p in sweep.points})
        im = ax.pcolormesh(*_edges(xs, ys), grid.T, shading="flat", cmap="viridis")
        fig.colorbar(im, ax=ax, label=label(figure) + ("" if survival else
                                                " (blank: fell or diverged)"))
        ax.set_xlabel(label(f0))
        ax.set_ylabel(label(f1))
    else:
        f1 = sweep.fields[1]
        y = np.array([p[f1] for p in sweep.points])
        sc = ax.scatter(x, y, c=vals, cmap="viridis")
        fig.colorbar(sc, ax=ax, label=label(figure))
        ax.set_xlabel(label(f0))
        ax.set_ylabel(label(f1))
    ax.set_title(f"{label(figure).partition(' (')[0]} over {len(sweep.points)} runs")
    fig.tight_layout()
    save_figure(fig, path)
    plt.close(fig)
    return path


def _edges(xs, ys):
    def edges(v):
        v = np.asarray(v, dtype=float)
        if len(v) == 1:
            return np.array([v[0] - 0.5, v[0] + 0.5])
        mid = 0.5 * (v[1:] + v[:-1])
        return np.r_[v[0] - (mid[0] - v[0]), mid, v[-1] + (v[-1] - mid[-1])]
    return edges(xs), edges(ys)
