"""Validation against analytic results, and the energy bookkeeping."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from mjbound import config as cfg
from mjbound.analysis import validate as val
from mjbound.metrics.energetics import replay
from mjbound.robot.model import build_model
from mjbound.sim.run import run

REGULAR = Path(__file__).resolve().parents[1] / "docs" / "analysis" / "regular_slow_gait.json"


def test_validate_passes_every_row_and_compares_timesteps_on_a_short_ensemble(start_nudge):
    """Every analytic row passes. The gait-statistics row of record (6 starts x 60 s,
    docs/analysis/validate.txt) is run here on one 4 s start per timestep. A short run
    of the chaotic bound measures its start more than the step (over 8 starts 1e-9 m/s
    apart: 1.08-1.37 m/s and 3.2-4.6 Hz, and the two steps' frequencies up to 29 %
    apart), so only the row's bookkeeping is checked: the two ensembles' means, each a
    bound's, and their relative difference as the error. The start carries the
    suite's nudge (validate runs it in worker processes, which conftest cannot reach)."""
    rows = val.validate(starts=(1.5 + start_nudge,), duration=4.0)
    stats = [r for r in rows if r.name.startswith("gait statistics")]
    failed = [f"{r.name}: {r.quantity} error {r.error:.3g} > {r.tolerance:.3g}"
              for r in rows if not r.passed and r not in stats]
    assert not failed, failed
    assert len(rows) >= 11 and len(stats) == 2
    assert stats[0].name == "gait statistics, 1 starts x 4 s, 0.25 vs 0.125 ms"
    speed, frequency = stats
    assert (speed.quantity, frequency.quantity) == ("mean speed (m/s)", "stride frequency (Hz)")
    for r, lo, hi in ((speed, 0.8, 1.8), (frequency, 2.5, 5.5)):
        assert lo < r.measured < hi and lo < r.expected < hi, r
        assert r.error == pytest.approx(abs(r.measured / r.expected - 1), rel=1e-12), r
        assert r.tolerance == 0.03


def test_a_validation_row_fails_when_the_physics_is_off(monkeypatch):
    monkeypatch.setattr(val, "G", 9.7)  # the expected law no longer matches the engine
    assert not all(r.passed for r in val.ballistic(0.0))
    assert not val.Row("x", "y", 1.0, 0.0, 0.2, 0.1).passed
    assert not val.Row("x", "y", 1.0, 0.0, float("inf"), 0.1).passed


@pytest.fixture(scope="module")
def tracked():
    c = cfg.replace(cfg.RunConfig(), {"scenario.controller": "tracking",
                                      "scenario.speed_command": "1.6",
                                      "scenario.duration": 3.0})
    return c, run(c, energetics=True)


def test_energy_bookkeeping_closes(tracked):
    """Work in equals change in energy plus losses within 2 % of the positive work
    (the stated tolerance: the trapezoid rule across impacts at 0.5 ms; a 10 s run of
    the default gait closes to 0.2 %, see mjbound validate)."""
    c, r = tracked
    s = r.summary
    assert s["energy_balance_error"] < 0.02
    assert s["damper_loss_j"] > 0 and s["contact_loss_j"] > 0
    assert s["actuator_positive_work_j"] > 0 > s["actuator_negative_work_j"]
    # the cost of transport is the positive work per weight and distance travelled
    weight = float(sum(build_model(c).body_mass)) * 9.81
    distance = r.log["com"][-1, 0] - r.log["com"][0, 0]
    assert s["cost_of_transport"] == pytest.approx(
        s["actuator_positive_work_j"] / (weight * distance), rel=1e-6)


def test_bookkeeping_without_a_loss_term_does_not_close(tracked):
    c, r = tracked
    rep = replay(build_model(c), r.log, c.substeps)
    w, e = rep["work"], rep["energy"]
    d_e = e[-1] - e[0]
    without_dampers = d_e - (w["actuator_positive"][-1] + w["actuator_negative"][-1]
                             + w["constraint"][-1])
    assert abs(without_dampers) / w["actuator_positive"][-1] > 0.1


def test_per_stride_energetics_add_up_to_the_run(tracked):
    _, r = tracked
    rows = r.strides
    assert rows and all(row["spring_stored_j"] > 0 and row["spring_returned_j"] > 0
                        for row in rows)
    span = sum(row["actuator_positive_work_j"] for row in rows)
    assert span <= r.summary["actuator_positive_work_j"] + 1e-9


def test_run_writes_energetics_to_summary_and_strides(tmp_path):
    from mjbound.cli import main

    out = tmp_path / "r"
    assert main(["run", "--duration", "2", "--out", str(out), "--quiet"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["cost_of_transport"] > 0 and s["energy_balance_error"] < 0.02
    with open(out / "strides.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert float(rows[0]["cost_of_transport"]) > 0
    assert np.isfinite(float(rows[0]["spring_stored_j"]))


def test_section_crossings_are_interpolated_between_ticks():
    from mjbound.analysis.periodic import SECTION_HEIGHT, crossings
    from mjbound.robot.model import TOE_RADIUS

    r = run(cfg.replace(cfg.RunConfig(), {"scenario.duration": 3.0}))
    model = build_model(cfg.RunConfig())
    secs = crossings(r.log, model, after=0.05)
    assert len(secs) >= 5
    data = __import__("mujoco").MjData(model)
    for s in secs:
        data.qpos[:] = s.qpos
        __import__("mujoco").mj_kinematics(model, data)
        toe = data.site_xpos[model.site("back_toe").id][2]
        assert toe - TOE_RADIUS == pytest.approx(SECTION_HEIGHT, abs=2e-3)


def test_exact_crossings_land_on_the_section():
    """With the physics steps replayed, each crossing is on the section to 1e-9 m
    (linear interpolation between 5 ms ticks is only good to mm) and between its
    ticks in time."""
    import mujoco

    from mjbound.analysis.periodic import SECTION_HEIGHT, crossings
    from mjbound.robot.model import TOE_RADIUS

    c = cfg.replace(cfg.RunConfig(), {"scenario.duration": 2.0})
    r = run(c)
    model = build_model(c)
    exact = crossings(r.log, model, after=0.05, substeps=c.substeps)
    rough = crossings(r.log, model, after=0.05)
    assert len(exact) == len(rough) >= 3
    data = mujoco.MjData(model)
    for e, q in zip(exact, rough):
        data.qpos[:] = e.qpos
        mujoco.mj_kinematics(model, data)
        toe = data.site_xpos[model.site("back_toe").id][2]
        assert toe - TOE_RADIUS == pytest.approx(SECTION_HEIGHT, abs=1e-9)
        assert abs(e.t - q.t) < c.solver.control_period
        assert e.mode[0] == 0  # the back leg swings there


def test_a_start_on_the_section_continues_the_gait():
    """The return map's runs start mid-gait: no minimum flight time blocks the back
    toe's touchdown, and the leg modes given with the state are used."""
    from mjbound.control.base import STANCE, SWING, UNLOAD
    from mjbound.sim.batch import BatchBackend
    from mjbound.sim.loop import Loop

    c = cfg.replace(cfg.RunConfig(), {"scenario.duration": 0.1})
    model = build_model(c)
    qpos, qvel = model.keyframe("home").qpos.copy(), np.zeros(model.nv)
    qpos[model.joint("rootz").qposadr[0]] -= 0.03  # toes pressed into the ground
    loop = Loop([c, c], BatchBackend([model, model], 1), [model, model],
                initial=[(qpos, qvel, np.array([SWING, UNLOAD])), (qpos, qvel)])
    assert np.isneginf(loop.state.t_switch).all()
    assert tuple(loop.state.mode[0]) == (SWING, UNLOAD)
    assert tuple(loop.state.mode[1]) == (STANCE, STANCE)  # guessed from the loaded toes
    loop.tick()
    # the first tick already accepts the loaded swinging back toe's touchdown
    assert loop.state.mode[0, 0] == STANCE


def test_coordinates_round_trip_and_drop_the_forward_position():
    from mjbound.analysis.periodic import Coordinates

    model = build_model(cfg.RunConfig())
    co = Coordinates(model)
    qpos, qvel = np.arange(model.nq, dtype=float) + 1, np.arange(model.nv, dtype=float) + 1
    x = co.reduce(qpos, qvel)
    assert len(x) == model.nq - 1 + model.nv and "q:rootx" not in co.names
    q2, v2 = co.expand(x)
    assert q2[0] == 0 and np.array_equal(q2[1:], qpos[1:]) and np.array_equal(v2, qvel)


def test_analyze_periodic_reports_multipliers_and_a_verdict(capsys):
    """One Newton iteration on the regular slow gait, whose section state returns one
    stride later from every start (the default chaotic bound's best section state
    need not: from one of two starts 1e-9 m/s apart it never returns, and there is no
    iterate). The text report states the JSON's figures."""
    from mjbound.cli import main
    from mjbound.cli.analyze import _periodic_lines

    assert main(["analyze", "periodic", "--config", str(REGULAR), "--iterations", "1",
                 "--method", "newton", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    for key in ("method", "fixed_point", "residual", "floquet_multipliers", "stable",
                "stride_period_s", "converged", "max_abs_multiplier_upper95"):
        assert key in rep
    assert rep["method"] == "newton" and rep["max_abs_multiplier_upper95"] is None
    assert rep["iterations"] == 1 and rep["residual"] == rep["residual_history"][0]
    mags = [abs(complex(*m)) for m in rep["floquet_multipliers"]]
    assert len(mags) == len(rep["fixed_point"]) == 17 and np.all(np.isfinite(mags))
    # stability belongs to a fixed point: null unless Newton converged
    assert rep["stable"] == ((max(mags) < 1.0) if rep["converged"] else None)
    assert 0.1 < rep["stride_period_s"] < 1.0
    check = rep["jacobian_check"]
    assert check["columns"] == 17 and check["relative_step"] == 1e-3
    text = "\n".join(_periodic_lines(rep))
    assert f"{check['columns_agreeing']} of 17 columns agree" in text
    assert f"|lambda|: {max(mags):.3g}, " in text


def test_seeds_share_the_newton_step_and_each_gets_its_own_regression(monkeypatch):
    """find_periodic_seeds gives, seed by seed, what find_periodic gives with that seed,
    bit for bit, and runs the start's Newton iteration and smoothness check once. The
    stride map is a stand-in: linear about a point, rough at 1e-3 of a scale, and a
    function of the state alone (a real map's runs are too)."""
    from mjbound.analysis import periodic
    from mjbound.sim.setup import prepare

    config, model = prepare(cfg.load(str(REGULAR)))
    n = len(periodic.Coordinates.of(config, model).names)
    rng = np.random.default_rng(5)
    a = np.diag(np.linspace(0.2, 0.7, n)) + 0.01 * rng.normal(size=(n, n))
    star, w = rng.normal(size=n), rng.normal(size=n)
    scale = periodic.Coordinates.of(config, model).scale
    calls = []

    def stand_in(config, xs, *, nthread=0, mode=None, progress=None, horizon=1.0):
        calls.append(len(xs))
        rough = 1e-3 * np.sin(1e4 * (xs @ w))[:, None] * scale
        return star + (xs - star) @ a.T + rough, np.full(len(xs), 0.4)

    monkeypatch.setattr(periodic, "return_map", stand_in)
    start = dict(x0=star + 0.01 * scale, mode=np.array([0, 0]), iterations=1,
                 samples=200)
    shared = periodic.find_periodic_seeds(config, (0, 1), **start)
    runs_shared = sum(calls)
    calls.clear()
    alone = [periodic.find_periodic(config, seed=seed, **start) for seed in (0, 1)]
    assert json.dumps(shared) == json.dumps(alone)
    assert [r["method"] for r in shared] == ["regression"] * 2
    assert [r["regression"]["seed"] for r in shared] == [0, 1]
    assert shared[0]["floquet_multipliers"] != shared[1]["floquet_multipliers"]
    # Newton's step and the check once instead of twice: the second seed adds only its
    # 200 strides and its fitted point's return
    assert runs_shared == sum(calls) / 2 + 200 + 1 < sum(calls)


def _rough_map(lam, noise, seed=3):
    """A linear map about a known fixed point with the given eigenvalues, plus noise
    (scaled units) on every return: a stride map too rough for finite differences."""
    rng = np.random.default_rng(seed)
    basis = rng.normal(size=(len(lam), len(lam)))
    a = basis @ np.diag(lam) @ np.linalg.inv(basis)
    star = np.linspace(-1.0, 1.0, len(lam))
    scale = np.full(len(lam), 0.01)

    def step(xs):
        return (star + (xs - star) @ a.T + noise * scale * rng.normal(size=xs.shape),
                np.full(len(xs), 0.4))
    return step, star, scale


def test_the_regression_fits_a_rough_maps_multipliers_with_a_bound():
    from mjbound.analysis.periodic import regression

    step, star, scale = _rough_map([0.9, 0.5, -0.3, 0.2], 1e-4)
    fit = regression(step, star + 0.003 * scale, scale)
    mags = np.sort(np.abs(np.linalg.eigvals(fit["jacobian"])))[::-1]
    np.testing.assert_allclose(mags, [0.9, 0.5, 0.3, 0.2], atol=0.03)
    assert mags[0] <= fit["max_abs_multiplier_upper95"] < 0.97
    np.testing.assert_allclose(fit["x"], star, atol=0.01 * scale[0])
    assert fit["residual"] < 3 * fit["misfit"] and fit["samples"] == 200
    # an unstable direction puts the bound above 1
    step, star, scale = _rough_map([1.2, 0.5, -0.3, 0.2], 1e-4)
    assert regression(step, star, scale)["max_abs_multiplier_upper95"] > 1.0


def test_the_regression_passes_its_progress_to_the_perturbed_strides_batch():
    from mjbound.analysis.periodic import regression

    rough, star, scale = _rough_map([0.9, 0.5, -0.3, 0.2], 1e-4)
    batches, shown = [], []

    def step(xs, progress=None):
        batches.append((len(xs), progress is not None))
        if progress is not None:
            progress(1.0)
        return rough(xs)

    regression(step, star, scale, samples=250, progress=shown.append)
    assert batches[0] == (250, True) and shown == [1.0]
    assert all(not reported for _, reported in batches[1:])  # the fixed point's one run


def test_the_fit_of_strides_already_run_recovers_a_linear_map_and_skips_lost_strides():
    from mjbound.analysis.periodic import fit_map

    rough, star, scale = _rough_map([0.9, 0.5, -0.3, 0.2], 0.0)  # exactly linear
    rng = np.random.default_rng(1)
    dz = rng.normal(size=(60, 4)) * 0.2
    x0 = star + 0.01 * scale
    px, _ = rough(x0 + dz * scale)
    px[::7] = np.nan  # strides that did not return
    fit = fit_map(dz, px, x0, scale, rng=rng, resamples=50)
    assert fit["samples"] == 60 - len(range(0, 60, 7))
    assert fit["max_abs_multiplier"] == pytest.approx(0.9, abs=1e-9)
    assert fit["max_abs_multiplier_upper95"] == pytest.approx(0.9, abs=1e-9)
    np.testing.assert_allclose(x0 + fit["z_star"] * scale, star, atol=1e-9)
    assert fit["misfit"] < 1e-9 and fit["stride_misfit_max"] < 1e-9
    px[1] += 0.5 * scale  # one stride across a jump
    rough_fit = fit_map(dz, px, x0, scale, rng=rng, resamples=10)
    assert rough_fit["stride_misfit_max"] > 10 * rough_fit["stride_misfit_median"]


def test_the_regression_needs_enough_returning_strides():
    from mjbound.analysis.periodic import regression
    from mjbound.errors import ConfigError

    def lost(xs):
        return np.full_like(xs, np.nan), np.full(len(xs), np.nan)

    with pytest.raises(ConfigError, match="perturbed strides returned"):
        regression(lost, np.zeros(3), np.ones(3))


def test_analyze_periodic_refuses_too_few_samples(capsys):
    from mjbound.cli import main

    assert main(["analyze", "periodic", "--samples", "100"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--samples 100" in err[0]
    # the default the help names is the one the fit uses
    from mjbound.analysis.periodic import SAMPLES
    with pytest.raises(SystemExit):
        main(["analyze", "--help"])
    assert f"{SAMPLES} by default" in " ".join(capsys.readouterr().out.split())


def test_smooth_columns_counts_the_columns_without_a_jump_nearby():
    from mjbound.analysis.periodic import smooth_columns

    a = np.array([[0.5, 0.2], [0.1, 1.5]])
    x, scale = np.array([0.3, -0.2]), np.array([0.01, 0.1])

    def smooth(xs):
        return xs @ a.T, np.zeros(len(xs))

    def jumpy(xs):  # a jump 5e-7 above x in coordinate 0: inside a 1e-4-of-scale probe
        px = xs @ a.T
        px[xs[:, 0] > x[0] + 5e-7, 1] += 0.02
        return px, np.zeros(len(xs))

    assert smooth_columns(smooth, x, scale, a) == 2
    assert smooth_columns(jumpy, x, scale, a) == 1
    assert smooth_columns(smooth, x, scale, None) == 0


def test_jacobian_ignores_the_side_of_a_probe_that_jumps():
    from mjbound.analysis.periodic import _jacobian

    a = np.array([[2.0, 0.0], [0.0, 0.5]])
    eps = np.array([1e-6, 1e-6])
    p0 = np.zeros(2)
    plus = (a * eps).T.copy()
    minus = -(a * eps).T.copy()
    plus[0] += [0.03, 0.0]  # column 0's forward probe crossed a control tick
    jac, jumps = _jacobian(p0, plus, minus, eps)
    np.testing.assert_allclose(jac, a, rtol=1e-9)
    assert jumps == 1


def test_newton_finds_a_known_fixed_point_and_its_multipliers():
    """On a smooth map with a known fixed point (one unstable direction, a complex
    pair), Newton converges and the multipliers are the linear part's eigenvalues."""
    from mjbound.analysis.periodic import multipliers_of, newton

    rng = np.random.default_rng(3)
    lam = np.array([[1.8, 0, 0, 0], [0, 0.3, -0.4, 0], [0, 0.4, 0.3, 0], [0, 0, 0, -0.2]])
    basis = rng.normal(size=(4, 4))
    a = basis @ lam @ np.linalg.inv(basis)
    star = np.array([0.3, -1.0, 2.0, 0.5])
    scale = np.array([0.01, 0.01, 0.1, 0.1])

    def step(xs):
        d = xs - star
        return star + d @ a.T + 0.5 * d ** 2, np.full(len(xs), 0.3)

    sol = newton(step, star + 0.05 * rng.normal(size=4) * scale * 10, scale, iterations=20,
                 tol=1e-9)
    assert sol["residual_history"][-1] < 1e-9
    np.testing.assert_allclose(sol["x"], star, atol=1e-10)
    mags = np.sort(np.abs(multipliers_of(sol["jacobian"])))[::-1]
    np.testing.assert_allclose(mags, [1.8, 0.5, 0.5, 0.2], rtol=1e-5)


def test_the_periodic_report_reads_when_the_section_is_never_reached_again():
    """A start that never returns to the section has no iterate: the text report says
    so instead of failing on a missing residual."""
    from mjbound.cli.analyze import _periodic_lines

    rep = {"method": "newton", "floquet_multipliers": [], "jacobian_check":
           {"columns": 17, "columns_agreeing": 0, "relative_step": 1e-3},
           "converged": False, "iterations": 1, "residual": None, "stride_period_s": None,
           "stable": None}
    text = "\n".join(_periodic_lines(rep))
    assert "residual none (the section was not reached again)" in text
    assert "stability unknown" in text and "largest |lambda| is none" in text
