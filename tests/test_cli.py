import json
import re
import subprocess
import sys

import numpy as np
import pytest

from mjbound import config as cfg
from mjbound.cli import main
from mjbound.metrics.log import LOG_KEYS
from mjbound.metrics.strides import STRIDE_COLUMNS
from mjbound.sim.output import read_log

SUMMARY_KEYS = {"status", "duration_s", "distance_m", "mean_speed_mps", "cycles",
                "stride_frequency_hz", "max_abs_pitch_rad", "incline_rad", "sim_steps",
                "wall_time_s", "config"}


def test_run_json_prints_one_object_with_every_key(capsys):
    assert main(["run", "--duration", "1", "--json"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1
    s = json.loads(out[0])
    assert SUMMARY_KEYS <= set(s)
    assert s["duration_s"] == pytest.approx(1.0)
    assert s["sim_steps"] == round(1.0 / cfg.RunConfig().solver.timestep)
    assert s["config"]["robot"]["spring_k"] == 3600.0


@pytest.mark.parametrize("speed, noted", [("3.0", "3"), ("0.2@0,1.5@1", "0.2"),
                                           ("1.5", None), ("0.5@0,2.5@1", None)])
def test_a_command_beyond_the_schedules_sets_is_noted_once_and_still_runs(capsys, speed,
                                                                          noted):
    from mjbound.control import bound_schedule

    assert main(["run", "--speed", speed, "--duration", "0.02", "--json"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["status"] == "ok"
    lo, hi = (float(x) for x in (bound_schedule.load("builtin").speeds[[0, -1]]))
    notes = [line for line in captured.err.splitlines() if "note:" in line]
    if noted is None:
        assert notes == []
    else:
        assert notes == [f"mjbound: note: speed command {noted} m/s lies beyond the "
                         f"bound's sets ({lo:g}-{hi:g} m/s, bound.schedule): there it "
                         "holds the nearest set, where no regular bound was shown"]
    assert main(["run", "--speed", speed, "--duration", "0.02", "--quiet"]) == 0
    assert capsys.readouterr().err == ""  # --quiet: no note either


def test_run_out_writes_summary_log_and_strides(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "--duration", "2", "--out", str(out), "--quiet",
                 "--set", "robot.spring_k=3700"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["config"]["robot"]["spring_k"] == 3700.0
    log = read_log(out)
    assert set(LOG_KEYS) <= set(log)
    n = log["time"].shape[0]
    assert log["com"].shape == (n, 2) and log["contact"].shape == (n, 2)
    assert log["contact"].dtype == bool and log["phase"].dtype == np.int8
    header = (out / "strides.csv").read_text().splitlines()[0].split(",")
    assert header == list(STRIDE_COLUMNS)
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temp left


def test_same_command_gives_bit_identical_log(tmp_path):
    for name in ("a", "b"):
        assert main(["run", "--duration", "1.5", "--out", str(tmp_path / name), "--quiet"]) == 0
    assert (tmp_path / "a" / "log.npz").read_bytes() == (tmp_path / "b" / "log.npz").read_bytes()


@pytest.mark.parametrize("argv, message", [
    (["run", "--set", "robot.spring_k=-1"], "robot.spring_k = -1.0 is out of range"),
    (["run", "--set", "robot.bogus=1"], "unknown config field 'robot.bogus'"),
    (["run", "--duration", "abc"], "argument --duration: invalid float value: 'abc'"),
    (["run", "--scenario", "moonwalk"], "argument --scenario: invalid choice: 'moonwalk'"),
    (["run", "--incline", "2"], "scenario.incline = 2.0 is out of range"),
    (["run", "--config", "/nonexistent.json"], "no such file"),
])
def test_bad_input_exits_2_with_one_line_and_no_output(tmp_path, argv, message):
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "mjbound.cli", *argv, "--out", str(out)],
                          capture_output=True, text=True)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr
    assert not out.exists()


def test_a_fall_still_ends_with_status_and_outputs(tmp_path, capsys):
    out = tmp_path / "fall"
    # no stance torques and a limp swing: the robot collapses
    argv = ["run", "--duration", "5", "--json", "--out", str(out), "--set",
            "scenario.controller=passive"]
    assert main(argv) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["status"] == "fell" and "below scenario.min_height" in s["reason"]
    # the height is shown with the digits it takes to be below its limit
    height, limit = re.search(r"trunk height (\S+) m below scenario.min_height (\S+)$",
                              s["reason"]).groups()
    assert float(height) < float(limit), s["reason"]
    assert 0 < s["t_end_s"] < 5
    assert json.loads((out / "summary.json").read_text())["status"] == "fell"


def test_a_diverging_run_is_recorded_not_crashed(capsys):
    argv = ["run", "--duration", "2", "--json", "--set", "robot.spring_k=9000000",
            "--set", "solver.timestep=0.005", "--set", "solver.floor_timeconst=0.015",
            "--set", "solver.integrator=euler"]
    assert main(argv) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["status"] == "diverged", s["reason"]


def test_fields_lists_every_config_field_as_json(capsys):
    assert main(["fields", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    names = {r["name"] for r in rows}
    assert {"robot.spring_k", "robot.spring_damping", "robot.body_mass", "robot.friction",
            "scenario.speed_command", "speed.kd"} <= names


def test_search_gait_writes_a_config_that_run_accepts(tmp_path, capsys):
    best = tmp_path / "best.json"
    assert main(["search-gait", "--samples", "2", "--rounds", "1", "--duration", "0.5",
                 "--workers", "1", "--json", "--write", str(best)]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["evaluated"] == 2 and "best_values" in report
    assert main(["run", "--config", str(best), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    for dotted, value in report["best_values"].items():
        section, name = dotted.split(".")
        assert s["config"][section][name] == value


def test_config_from_args_builds_what_the_options_say():
    from mjbound.cli import config_from_args
    from mjbound.errors import UsageError

    c = config_from_args("--scenario speed-control --speed 1.6 --set robot.spring_k=4000")
    assert c.scenario.controller == "bound" and c.scenario.speed_command == "1.6"
    assert c.robot.spring_k == 4000.0
    with pytest.raises(UsageError, match="--nope"):
        config_from_args("--nope")


def test_the_progress_bar_draws_on_a_terminal_and_stays_silent_when_unused():
    import io

    from mjbound.cli.progress import Progress

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    used, unused = Terminal(), Terminal()
    with Progress("strides", stream=used) as bar:
        bar.update(0.5)
    assert "strides" in used.getvalue() and " 50%" in used.getvalue()
    assert used.getvalue().rstrip().split("\r")[-1].split("]")[1].strip().startswith("100%")
    with Progress("strides", stream=unused):
        pass
    assert unused.getvalue() == ""
