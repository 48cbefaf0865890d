import copy

import mujoco
import numpy as np
import pytest

from mjbound import config as cfg
from mjbound.metrics.energy import mechanical_energy
from mjbound.robot.model import build_model
from mjbound.sim.run import run

G = 9.81


def _flight_fit(t, y):
    """Least-squares parabola y = a + b t + c t^2; returns (c, max residual)."""
    coef = np.polyfit(t - t[0], y, 2)
    return coef[0], np.abs(np.polyval(coef, t - t[0]) - y).max()


@pytest.mark.parametrize("incline", [0.0, 0.1])
def test_drop_follows_the_ballistic_law_of_eqs_2_3(incline):
    """Before the first touchdown the CoM moves as x = x0 + vx t, y = y0 + vy t - g t^2/2,
    with gravity resolved along and normal to the tilted ground."""
    c = cfg.apply_overrides(cfg.RunConfig(), [
        "scenario.controller=passive", "scenario.initial_height=0.5", "scenario.duration=0.25",
        f"scenario.incline={incline}", "scenario.initial_pitch_rate=0.5"])
    log = run(c).log
    assert not log["contact"].any()
    t = log["time"]
    ax, res_x = _flight_fit(t, log["com"][:, 0])
    az, res_z = _flight_fit(t, log["com"][:, 1])
    np.testing.assert_allclose(2 * ax, -G * np.sin(incline), atol=2e-3)
    np.testing.assert_allclose(2 * az, -G * np.cos(incline), atol=2e-3)
    assert res_x < 1e-4 and res_z < 1e-4, (res_x, res_z)
    # the initial forward speed is carried through the flight unchanged on flat ground
    if incline == 0.0:
        np.testing.assert_allclose(log["com_vel"][:, 0], log["com_vel"][0, 0], atol=1e-6)


def _flights(log, margin=0, shortest=0.04):
    """Index slices of the samples well inside each flight: no toe in contact at any
    physics step of the intervals on either side of a sample (the log's per-step
    record), so a central difference there spans no impact."""
    free = (np.nan_to_num(log["contact_time"]) == 0).all(axis=1)  # interval k -> k + 1
    airborne = np.r_[False, free[:-2] & free[1:-1], False] & (log["touch"] == 0).all(axis=1)
    edges = np.flatnonzero(np.diff(np.r_[0, airborne.astype(int), 0]))
    for start, stop in zip(edges[::2], edges[1::2]):
        start, stop = start + margin, stop - margin
        if stop > start and log["time"][stop - 1] - log["time"][start] >= shortest:
            yield slice(start, stop)


def test_flight_phases_of_the_bound_are_ballistic(flat_run):
    """Every flight of the paper's gait longer than 40 ms is a parabola with g (eq. 3)."""
    log = flat_run.log
    checked = 0
    for sl in _flights(log):
        az, res = _flight_fit(log["time"][sl], log["com"][sl, 1])
        np.testing.assert_allclose(2 * az, -G, rtol=1e-3)
        assert res < 1e-4
        checked += 1
    assert checked >= 5, f"only {checked} flights long enough to check"


def test_energy_is_conserved_with_damping_and_actuators_off(monkeypatch):
    """Legs swinging and springs ringing in the air, no damper, no motor: kinetic plus
    gravitational plus spring energy stays constant within 0.1 % (mjbound validate's
    row, which is void if a toe touches the ground). The springs' share is enough to
    fail it: summed without their energy, the same motion drifts 0.28 %."""
    from mjbound.analysis import validate as val

    (row,) = val.energy_conservation()
    assert row.error < 1e-3, row

    def without_springs(model, qpos, qvel):
        model = copy.copy(model)
        model.jnt_stiffness[:] = 0.0
        return mechanical_energy(model, qpos, qvel)

    monkeypatch.setattr(val, "mechanical_energy", without_springs)
    (springless,) = val.energy_conservation()
    assert springless.error > 2 * row.tolerance, springless


def test_damping_dissipates_energy():
    """The same motion with Table 2's damper loses energy: the check above can fail."""
    model = build_model(cfg.RunConfig())
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    data.joint("rootz").qpos = 2.0
    data.joint("back_spring").qpos = -0.03
    e0 = mechanical_energy(model, data.qpos[None].copy(), data.qvel[None].copy())[0]
    for _ in range(int(0.3 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    e1 = mechanical_energy(model, data.qpos[None].copy(), data.qvel[None].copy())[0]
    assert e0 - e1 > 0.5


def test_reported_speed_is_the_finite_difference_of_position(flat_run):
    log, s = flat_run.log, flat_run.summary
    t, x = log["time"], log["com"][:, 0]
    fd = np.gradient(x, t)
    # central differences against the engine's CoM velocity inside flights, where the
    # velocity is smooth (at an impact a 5 ms difference cannot follow it)
    for sl in _flights(log):
        np.testing.assert_allclose(fd[sl], log["com_vel"][sl, 0], atol=1e-3)
    np.testing.assert_allclose(s["mean_speed_mps"], (x[-1] - x[0]) / (t[-1] - t[0]), rtol=1e-12)
    np.testing.assert_allclose(s["distance_m"], x[-1] - x[0], rtol=1e-12)
    v = log["com_vel"][:, 0]
    for row in flat_run.strides:
        # a stride runs from touchdown to touchdown, dated to the physics step between
        # two samples: its distance is the CoM's, interpolated there ...
        t0, t1 = row["t_start"], row["t_end"]
        np.testing.assert_allclose(row["mean_speed_mps"],
                                   (np.interp(t1, t, x) - np.interp(t0, t, x)) / (t1 - t0),
                                   rtol=1e-9)
        # ... and the engine's CoM velocity, integrated over the stride, agrees with it
        # (to the samples' 5 ms resolution of the impacts: at most 0.22 % over 3 s from
        # three starts 1e-9 m/s apart)
        inside = (t > t0) & (t < t1)
        ts = np.concatenate([[t0], t[inside], [t1]])
        vs = np.concatenate([[np.interp(t0, t, v)], v[inside], [np.interp(t1, t, v)]])
        mean_v = np.sum(np.diff(ts) * (vs[1:] + vs[:-1]) / 2) / (t1 - t0)
        assert mean_v == pytest.approx(row["mean_speed_mps"], rel=0.01)


def test_a_push_changes_the_trunk_velocity_at_its_time_and_nothing_before():
    base = cfg.replace(cfg.RunConfig(), {"scenario.duration": 3.0})
    pushed = cfg.replace(base, {"scenario.push_time": 2.0, "scenario.push_speed": 0.4,
                                "scenario.push_vertical_speed": -0.1})
    a, b = run(base).log, run(pushed, energetics=False).log
    k = int(np.searchsorted(a["time"], 2.0 - 1e-9))
    assert np.array_equal(a["qvel"][:k], b["qvel"][:k])  # nothing changes before
    jump = b["qvel"][k] - a["qvel"][k]
    np.testing.assert_allclose(jump[[0, 1]], [0.4, -0.1], atol=1e-12)  # rootx, rootz dofs
    assert np.allclose(jump[2:], 0.0)
    zero = cfg.replace(base, {"scenario.push_time": 2.0})
    assert np.array_equal(run(zero).log["qvel"], a["qvel"])  # push_speed 0 is no push


def test_energy_bookkeeping_counts_the_push():
    c = cfg.replace(cfg.RunConfig(), {"scenario.duration": 3.0, "scenario.push_time": 1.5,
                                      "scenario.push_speed": 0.4})
    s = run(c, energetics=True).summary
    assert s["push_work_j"] > 5.0  # about M v dv for a 30 kg robot at 1.4 m/s
    assert s["energy_balance_error"] < 0.02


def test_batch_members_get_their_own_pushes():
    from mjbound.sim.batch import run_batch

    cs = [cfg.replace(cfg.RunConfig(), {"scenario.duration": 2.0, "scenario.push_time": 1.0,
                                        "scenario.push_speed": v}) for v in (0.0, 0.3)]
    rs = run_batch(cs, nthread=2)
    for c, r in zip(cs, rs):
        assert np.array_equal(r.log["qvel"], run(c).log["qvel"])
