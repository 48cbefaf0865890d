"""The batch engine and sweeps: equal to single runs, thread-count invariant, a
diverging member isolated, resumable, and the same on a Dask cluster."""

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

from mjbound import config as cfg
from mjbound.scale.sweep import define, run_sweep
from mjbound.sim.batch import run_batch
from mjbound.sim.run import run

DIVERGING = {"robot.spring_damping": 1e5}  # RK4 at 0.5 ms cannot integrate this damper


def short(**values):
    return cfg.replace(cfg.RunConfig(), {"scenario.duration": 1.5, **values})


def same_result(a, b) -> bool:
    sa = {k: v for k, v in a.summary.items() if k != "wall_time_s"}
    sb = {k: v for k, v in b.summary.items() if k != "wall_time_s"}
    logs = all(np.array_equal(a.log[k], b.log[k], equal_nan=a.log[k].dtype.kind == "f")
               for k in a.log)
    # json turns NaN (no command) into a comparable token
    return sa == sb and logs and json.dumps(a.strides) == json.dumps(b.strides)


@pytest.fixture(scope="module")
def configs():
    return [short(**{"robot.spring_k": 3000.0}), short(),
            short(**{"scenario.controller": "paper-pd", "scenario.speed_command": "1.6"}),
            short(**DIVERGING), short(**{"scenario.incline": 0.1})]


@pytest.fixture(scope="module")
def batch_results(configs):
    return run_batch(configs, nthread=2)


def test_batch_member_equals_single_run_even_beside_a_diverging_one(configs, batch_results):
    assert [r.summary["status"] for r in batch_results] == ["ok", "ok", "ok", "diverged", "ok"]
    for c, r in zip(configs, batch_results):
        assert same_result(r, run(c)), c.scenario
    assert batch_results[3].summary["t_end_s"] < 0.01


@pytest.mark.parametrize("name", __import__("mjbound.control.registry",
                                             fromlist=["NAMES"]).NAMES)
def test_every_registered_controller_gives_the_same_run_in_a_batch(name):
    """A batch member equals the single run of its config, for each controller of the
    registry (two members with different robots, so the batch mixes models)."""
    values = {"scenario.controller": name, "scenario.duration": 1.0}
    from mjbound.control.registry import get

    if get(name).uses_speed_command:
        values["scenario.speed_command"] = "1.5"
    cs = [short(**values), short(**values, **{"robot.spring_k": 3300.0})]
    for c, r in zip(cs, run_batch(cs, nthread=2)):
        assert r.config.scenario.controller == name
        assert same_result(r, run(c)), name


def test_results_do_not_depend_on_the_thread_count(configs, batch_results):
    for a, b in zip(run_batch(configs, nthread=1), batch_results):
        assert same_result(a, b)


def test_members_with_different_durations_run_in_separate_batches():
    cs = [short(), cfg.replace(short(), {"scenario.duration": 0.5})]
    rs = run_batch(cs, nthread=1)
    assert [r.summary["duration_s"] for r in rs] == pytest.approx([1.5, 0.5])


def rows(path):
    with open(path, newline="") as fh:
        return sorted(csv.DictReader(fh), key=lambda r: int(r["index"]))


def test_sweep_marks_the_diverging_row_and_keeps_the_rest(tmp_path):
    sweep = define(short(), ["robot.spring_damping=30:100000:2", "robot.spring_k=3000:4000:2"])
    summary = run_sweep(sweep, tmp_path / "s", chunk=4, nthread=2)
    got = rows(tmp_path / "s" / "results.csv")
    assert [r["status"] for r in got] == ["ok", "ok", "diverged", "diverged"]
    assert summary["diverged"] == 2 and summary["ok"] == 2
    assert list(got[0])[:3] == ["index", "robot.spring_damping", "robot.spring_k"]
    single = run(cfg.replace(short(), {"robot.spring_damping": 30.0, "robot.spring_k": 4000.0}))
    assert float(got[1]["mean_speed_mps"]) == single.summary["mean_speed_mps"]
    definition = json.loads((tmp_path / "s" / "sweep.json").read_text())
    assert definition["shape"] == [2, 2] and len(definition["points"]) == 4


def test_interrupted_sweep_resumes_without_recomputing(tmp_path):
    sweep = define(short(), ["robot.friction=0.3:0.5:3"])
    full = tmp_path / "full"
    run_sweep(sweep, full, chunk=1, nthread=1)

    class Stop(Exception):
        pass

    def stop_after_first(fraction):
        raise Stop

    part = tmp_path / "part"
    with pytest.raises(Stop):
        run_sweep(sweep, part, chunk=1, nthread=1, progress=stop_after_first)
    assert len(rows(part / "results.csv")) == 1
    summary = run_sweep(sweep, part, chunk=1, nthread=1)
    assert summary["reused"] == 1 and summary["computed"] == 2
    assert rows(part / "results.csv") == rows(full / "results.csv")


def test_random_sample_is_seeded_and_in_range():
    a = define(short(), ["robot.spring_k=2000:6000"], samples=5, seed=3)
    b = define(short(), ["robot.spring_k=2000:6000"], samples=5, seed=3)
    assert a.points == b.points
    assert all(2000 <= p["robot.spring_k"] <= 6000 for p in a.points)


@pytest.mark.parametrize("argv, message", [
    (["--grid", "robot.bogus=1:2:3"], "unknown config field 'robot.bogus'"),
    (["--grid", "robot.spring_k=1:2"], "N must be a whole number >= 1"),
    (["--grid", "robot.spring_k=-5:10:2"], "robot.spring_k = -5.0 is out of range"),
    ([], "nothing to sweep"),
])
def test_bad_sweep_exits_2_and_writes_nothing(tmp_path, argv, message):
    out = tmp_path / "s"
    proc = subprocess.run([sys.executable, "-m", "mjbound", "sweep", "--out", str(out),
                           "--duration", "0.5", *argv], capture_output=True, text=True)
    assert proc.returncode == 2
    assert message in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_a_different_sweep_in_the_same_folder_is_refused(tmp_path):
    run_sweep(define(short(), ["robot.friction=0.3:0.4:2"]), tmp_path / "s", nthread=1)
    with pytest.raises(cfg.ConfigError, match="holds a different sweep"):
        run_sweep(define(short(), ["robot.friction=0.3:0.5:2"]), tmp_path / "s", nthread=1)


def test_sweep_command_writes_csv_json_and_plot(tmp_path, capsys):
    from mjbound.cli import main

    out = tmp_path / "s"
    assert main(["sweep", "--duration", "1", "--grid", "robot.spring_k=3000:4000:2",
                 "--out", str(out), "--json", "--threads", "2"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["points"] == 2 and (out / "mean_speed_mps.png").stat().st_size > 1000


def test_dask_local_cluster_gives_the_local_results(tmp_path):
    distributed = pytest.importorskip("distributed")
    sweep = define(short(), ["robot.spring_k=3000:4000:3"])
    run_sweep(sweep, tmp_path / "local", chunk=1, nthread=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  host="127.0.0.1", protocol="tcp",
                                  dashboard_address=None) as cluster:
        run_sweep(sweep, tmp_path / "dask", chunk=1, nthread=1,
                  scheduler=cluster.scheduler_address)
    assert rows(tmp_path / "dask" / "results.csv") == rows(tmp_path / "local" / "results.csv")


def test_batched_candidate_scores_equal_the_process_pool_ones():
    from mjbound.analysis.gait_search import _evaluate, evaluate_batch

    base = cfg.replace(cfg.RunConfig(), {"scenario.duration": 2.0})
    candidates = [{"gait.back_touchdown_angle": 0.0}, {"gait.front_touchdown_knee": 0.7}]
    batched = evaluate_batch(base, candidates, nthread=2)
    for values, (v, s, summary) in zip(candidates, batched):
        v1, s1, summary1 = _evaluate((base, values))
        assert v == v1 and (s == s1 or (np.isinf(s) and np.isinf(s1)))
        assert summary["mean_speed_mps"] == summary1["mean_speed_mps"]


def test_calibrate_writes_a_config_that_reruns_its_best(tmp_path, capsys):
    pytest.importorskip("cma")
    from mjbound.cli import main

    out = tmp_path / "cal.json"
    assert main(["calibrate", "--duration", "2", "--samples", "3", "--rounds", "1",
                 "--space", "library", "--write", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["evaluated"] == 4 and report["method"] == "cma-batch"
    assert main(["run", "--config", str(out), "--json"]) == 0
    rerun = json.loads(capsys.readouterr().out)
    assert rerun["mean_speed_mps"] == report["best_summary"]["mean_speed_mps"]


def test_a_member_that_starts_fallen_is_recorded_not_a_crash():
    from mjbound.robot.model import build_model, initial_state

    c = short()
    qpos, qvel = initial_state(build_model(c), c)
    tipped = qpos.copy()
    tipped[2] = 2.0  # pitch beyond scenario.max_pitch at t = 0
    rs = run_batch([c, c], nthread=1, initial=[(qpos, qvel), (tipped, qvel)])
    assert rs[0].summary["status"] == "ok"
    assert rs[1].summary["status"] == "fell" and rs[1].summary["cycles"] == 0
    assert "pitch" in rs[1].summary["reason"]


def test_sweep_with_energetics_reports_the_cost_of_transport(tmp_path):
    sweep = define(short(), ["robot.spring_k=3000:4000:2"])
    run_sweep(sweep, tmp_path / "s", nthread=2, energetics=True)
    got = rows(tmp_path / "s" / "results.csv")
    assert all(float(r["cost_of_transport"]) > 0 for r in got)
    assert all(float(r["energy_balance_error"]) < 0.05 for r in got)
