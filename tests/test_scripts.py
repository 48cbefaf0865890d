"""The maintainer scripts (scripts/docs, scripts/tools): each answers --help at once,
loads no simulator to do so, and every docs script is listed in scripts/README.md."""

import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = ROOT / "scripts"
PYTHON_SCRIPTS = sorted(SCRIPTS.rglob("*.py"))
SHELL_SCRIPTS = sorted(SCRIPTS.rglob("*.sh"))

# Runs a script's --help in this interpreter and reports which heavy modules it loaded.
_PROBE = """
import contextlib, io, runpy, sys
sys.argv = [sys.argv[1], "--help"]
code = "no exit"
with contextlib.redirect_stdout(io.StringIO()):
    try:
        runpy.run_path(sys.argv[0], run_name="__main__")
    except SystemExit as exc:
        code = exc.code
print(code, *[m for m in ("mujoco", "matplotlib") if m in sys.modules])
"""


def _name(path: Path) -> str:
    return str(path.relative_to(SCRIPTS))


def test_scripts_are_found():
    assert PYTHON_SCRIPTS, f"no scripts under {SCRIPTS}"


@pytest.mark.parametrize("script", PYTHON_SCRIPTS, ids=_name)
def test_help_returns_at_once(script):
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, str(script), "--help"], capture_output=True,
                         text=True, timeout=30, cwd=ROOT, check=False)
    elapsed = time.perf_counter() - t0
    assert out.returncode == 0, out.stderr
    assert "usage" in out.stdout
    assert elapsed < 10, f"--help took {elapsed:.1f} s"


@pytest.mark.parametrize("script", PYTHON_SCRIPTS, ids=_name)
def test_help_loads_neither_mujoco_nor_matplotlib(script):
    out = subprocess.run([sys.executable, "-c", _PROBE, str(script)], capture_output=True,
                         text=True, timeout=30, cwd=ROOT, check=False)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["0"], f"exit code and modules loaded: {out.stdout}"


@pytest.mark.parametrize("script", SHELL_SCRIPTS, ids=_name)
def test_shell_script_help(script):
    out = subprocess.run(["bash", str(script), "--help"], capture_output=True, text=True,
                         timeout=30, cwd=ROOT, check=False)
    assert out.returncode == 0, out.stderr
    assert "usage" in out.stdout


def test_every_docs_script_is_in_the_readme_table():
    readme = (SCRIPTS / "README.md").read_text()
    rows = [line for line in readme.splitlines() if line.startswith("|")]
    listed = set(re.findall(r"[\w-]+\.(?:py|sh)", "\n".join(rows)))
    for script in sorted((SCRIPTS / "docs").iterdir()):
        if script.suffix in (".py", ".sh"):
            assert script.name in listed, f"{_name(script)} is not in scripts/README.md's table"


def test_every_tools_script_is_in_the_readme():
    readme = (SCRIPTS / "README.md").read_text()
    for script in sorted((SCRIPTS / "tools").iterdir()):
        if script.suffix in (".py", ".sh"):
            assert script.name in readme, f"{_name(script)} is not in scripts/README.md"


@pytest.mark.parametrize("script", ["tools/search_bound.py", "docs/bound_basin.py",
                                    "docs/bound_windup.py", "docs/bound_spread.py",
                                    "docs/bound_friction.py"])
def test_a_bad_out_is_refused_before_any_run(script, tmp_path):
    """A folder given as --out: exit 2 and one line naming it, before the search or
    the runs begin."""
    args = ["--speed", "1.5"] if "search" in script else []
    out = subprocess.run([sys.executable, str(SCRIPTS / script), *args, "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=30, cwd=ROOT, check=False)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and str(tmp_path) in lines[0] and "is a folder" in lines[0]


@pytest.mark.parametrize("base, words", [
    (None, "--base-schedule needs --in-schedule"),
    ("missing.json", "No such file"),
    ("stale.json", "do not set the searched and held fields")])
def test_the_search_refuses_a_base_schedule_it_cannot_use(base, words, tmp_path):
    """A base schedule without --in-schedule, missing, or whose points lack a field the
    candidate sets: exit 2 and one line naming it, before the search begins."""
    (tmp_path / "stale.json").write_text(
        '{"points": [{"speed": 1.0, "values": {"bound.pitch_kp": 1.0}}]}')
    args = (["--base-schedule", str(tmp_path / "builtin.json")] if base is None else
            ["--base-schedule", str(tmp_path / base), "--in-schedule"])
    out_file = tmp_path / "search.json"
    out = subprocess.run([sys.executable, str(SCRIPTS / "tools" / "search_bound.py"),
                          "--speed", "2.5", *args, "--out", str(out_file)],
                         capture_output=True, text=True, timeout=30, cwd=ROOT, check=False)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0], lines
    assert base is None or base in lines[0]
    assert not out_file.exists()


@pytest.mark.parametrize("script", ["docs/bound_windup.py", "docs/bound_spread.py",
                                    "docs/bound_friction.py"])
def test_a_replot_of_a_missing_file_is_refused(script, tmp_path):
    missing = tmp_path / "scan.json"
    out = subprocess.run([sys.executable, str(SCRIPTS / script), "--replot",
                          "--out", str(missing)],
                         capture_output=True, text=True, timeout=30, cwd=ROOT, check=False)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "scan.json" in lines[0] and "no such file" in lines[0]
    assert not missing.exists()


def _spread():
    sys.path.insert(0, str(SCRIPTS / "docs"))
    try:
        import bound_spread
    finally:
        sys.path.pop(0)
    return bound_spread


def test_the_windup_scan_refuses_a_clip_out_of_range(tmp_path):
    out_file = tmp_path / "windup.json"
    out = subprocess.run([sys.executable, str(SCRIPTS / "docs" / "bound_windup.py"),
                          "--limits", "0.1", "-1", "--out", str(out_file)],
                         capture_output=True, text=True, timeout=60, cwd=ROOT, check=False)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "bound.speed_integral_limit = -1.0" in lines[0], lines
    assert not out_file.exists()


def test_the_windup_scan_clips_the_scheduled_integral(tmp_path):
    """The clip is a scheduled field: the scan's schedule copy clips the integral of a
    shoved run at its limit, where the builtin schedule (0.12 m) lets it past."""
    import numpy as np

    from mjbound.config import RunConfig, replace
    from mjbound.config.scenarios import SCENARIOS
    from mjbound.control.bound import BoundController
    from mjbound.sim.batch import run_batch

    sys.path.insert(0, str(SCRIPTS / "docs"))
    try:
        import bound_windup
    finally:
        sys.path.pop(0)
    base = replace(RunConfig(), {**SCENARIOS["bound"], "scenario.speed_command": "1.5",
                                 "scenario.initial_speed": 1.5, "scenario.duration": 3.0,
                                 "scenario.push_time": 1.0, "scenario.push_speed": 0.5})
    clipped = bound_windup.clipped_schedule(0.03, str(tmp_path))
    runs = run_batch([base, replace(base, {"bound.schedule": clipped})], nthread=1)
    col = BoundController.memory_names.index("speed_integral")
    builtin, scan = (np.abs(r.log["controller_memory"][:, col]).max() for r in runs)
    assert builtin > 0.05 and scan == pytest.approx(0.03, abs=1e-12)


def test_the_spread_scores_a_run_against_every_criterion_of_the_period_row():
    misses = _spread().misses
    met = {"status": "ok", "t_end_s": 60.0, "command": "1.0", "strides_counted": 150,
           "within_5pct": 150, "mean_counted_mps": 1.01, "period_cv": 0.019,
           "speed_cv": 0.004, "bound_cycle_fraction": 1.0, "swing_strikes": 0,
           "median_swing_clearance_m": 0.021, "min_lower_link_m": 0.127}
    assert misses(met, 0.125) == []
    cases = {"within_5pct": (149, "149 of 150"), "mean_counted_mps": (1.021, "±2 %"),
             "period_cv": (0.0201, "period_cv 0.0201"), "speed_cv": (None, "speed_cv none"),
             "bound_cycle_fraction": (0.99, "true bound"), "swing_strikes": (1, "1 strikes"),
             "median_swing_clearance_m": (0.019, "clearance"),
             "min_lower_link_m": (0.1255, "travel limit")}
    for key, (value, words) in cases.items():
        found = misses({**met, key: value}, 0.125)
        assert len(found) == 1 and words in found[0], (key, found)
    assert misses({**met, "status": "fell", "t_end_s": 8.5}, 0.125) == ["fell at 8.5 s"]


def test_the_speed_curve_draws_the_highest_bound_of_the_seeds_fits():
    import importlib.util
    import math

    path = SCRIPTS / "docs" / "bound_speed_curve.py"
    spec = importlib.util.spec_from_file_location("bound_speed_curve", path)
    curve = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(curve)
    seeds = {"max_abs_multiplier_upper95": 0.7, "by_seed": [
        {"seed": 0, "max_abs_multiplier_upper95": 0.7},
        {"seed": 1, "max_abs_multiplier_upper95": 1.1}]}
    assert curve._highest_bound(seeds) == 1.1
    assert curve._highest_bound({"max_abs_multiplier_upper95": 0.8}) == 0.8  # one fit
    assert math.isnan(curve._highest_bound({"max_abs_multiplier_upper95": None}))  # Newton


def test_the_speed_curve_keeps_a_speeds_fits_only_for_the_same_gait(tmp_path):
    import importlib.util
    import json
    from types import SimpleNamespace

    path = SCRIPTS / "docs" / "bound_speed_curve.py"
    spec = importlib.util.spec_from_file_location("bound_speed_curve", path)
    curve = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(curve)
    row = {**{k: 0.25 for k in curve.GAIT_KEYS}, "speed_mps": 1.5000000000000002,
           "strides": 40, "torque_peak_nm": {"a": 1.0}}
    fits = {"stable": True, "samples": 2000, "by_seed": [{"seed": 0}, {"seed": 1}]}
    out = tmp_path / "curve.json"
    out.write_text(json.dumps({"duration_s": 20.0, "speeds": [1.5],
                               "bound": [{**row, "stability": fits}]}))
    # read back through JSON, the row is the run's to the last bit
    old = curve._previous(SimpleNamespace(out=str(out), duration=20.0, seeds=[0, 1],
                                          samples=None))
    assert curve._same_gait(row, old["bound"][0])
    assert not curve._same_gait({**row, "speed_mps": 1.5}, old["bound"][0])  # one bit
    assert not curve._same_gait(row, None)
    # a figure that does not name the gait (the toes' touchdown speed) may be new; a
    # row without the gait's figures names no gait
    assert curve._same_gait({**row, "toe_touchdown_speed_mps": {"back": 2.0}},
                            old["bound"][0])
    assert not curve._same_gait(row, {"speed_mps": row["speed_mps"]})
    # fits made with other seeds, samples or durations are not kept
    for other in ({"seeds": [0, 1, 2]}, {"samples": 600}, {"duration": 10.0}):
        args = {"out": str(out), "duration": 20.0, "seeds": [0, 1], "samples": None, **other}
        assert curve._previous(SimpleNamespace(**args)) is None, other


@pytest.mark.parametrize("script, args, words", [
    ("docs/regression_samples.py", ["--sizes", "100"], "--sizes 100"),
    ("docs/regression_samples.py", ["--pool", "500", "--sizes", "600"], "--sizes 600"),
    ("docs/regression_samples.py", ["--subsets", "0"], "--subsets 0"),
    ("docs/regression_samples.py", ["--spread", "0.9"], "--spread 0.9"),
    ("docs/bound_speed_curve.py", ["--samples", "50"], "--samples 50"),
    ("docs/bound_report.py", ["--copies", "0"], "--copies 0"),
    ("docs/bound_report.py", ["--eps", "0.1"], "--eps 0.1")])
def test_the_stability_scripts_refuse_an_option_out_of_range_before_any_run(
        script, args, words, tmp_path):
    out_file = tmp_path / "out.json"
    out = subprocess.run([sys.executable, str(SCRIPTS / script), *args, "--out",
                          str(out_file)], capture_output=True, text=True, timeout=30,
                         cwd=ROOT, check=False)
    assert out.returncode == 2, out.stderr
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0]
    assert not out_file.exists()


def test_the_report_runs_a_transient_row_from_nudged_starts_and_gives_their_range():
    import importlib.util

    from mjbound.config import RunConfig

    path = SCRIPTS / "docs" / "bound_report.py"
    spec = importlib.util.spec_from_file_location("bound_report", path)
    report = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(report)
    base = RunConfig()
    plain = [base, replace_speed(base, 0.0)]
    runs = report.nudged(plain, 3, 1e-9)
    # each case's plain start first (the same config), then its copies k·eps faster
    assert runs[0] is plain[0] and runs[3] is plain[1]
    assert [r.scenario.initial_speed - plain[0].scenario.initial_speed
            for r in runs[:3]] == pytest.approx([0.0, 1e-9, 2e-9], abs=1e-15)
    assert [r.scenario.initial_speed for r in runs[3:]] == [0.0, 1e-9, 2e-9]
    assert report.nudged(plain, 1, 1e-9) == plain
    row = {"copies": [{"status": "ok", "t_end_s": 12.0, "within_5pct": w, "strides_counted": n}
                      for w, n in ((14, 18), (11, 17), (12, 19))]}
    assert report.spread(row) == "; 3 starts: 11–14 of 17–19"
    row["copies"][1] = {"status": "fell", "t_end_s": 3.0, "within_5pct": 0, "strides_counted": 0}
    assert report.spread(row) == "; 3 starts: 0–14 of 0–19, 1 not ok"
    assert report.spread({"within_5pct": 3}) == ""  # a row of one start


def replace_speed(config, v):
    from mjbound.config import replace

    return replace(config, {"scenario.initial_speed": v})
