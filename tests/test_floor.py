"""The floor: toes that do not sink, the friction of Table 2 on real contacts, phases
from physical contact, and swing strikes seen by the log and the summary."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from mjbound import config as cfg
from mjbound.control.base import STANCE, SWING
from mjbound.control.phase import hysteresis
from mjbound.metrics.contact import strikes, swings, toe_height
from mjbound.robot.model import INTEGRATION_STATE, build_model
from mjbound.sim.run import run

GRAVITY = 9.81
ANALYSIS = Path(__file__).resolve().parents[1] / "docs" / "analysis"


@pytest.fixture(scope="module")
def gait():
    return run(cfg.replace(cfg.RunConfig(), {"scenario.duration": 6.0}), energetics=True)


@pytest.fixture(scope="module")
def pad():
    """The default gait on the soft pad the floor replaced (docs/analysis/pad_floor.json)."""
    return run(cfg.replace(cfg.load(ANALYSIS / "pad_floor.json"),
                           {"scenario.duration": 4.0}), energetics=True)


@pytest.fixture(scope="module")
def drop():
    """The passive robot dropped from rest: every ground contact is a swing strike (the
    controller never leaves swing), so the strikes' impulse must carry the weight."""
    c = cfg.replace(cfg.RunConfig(), {"scenario.duration": 1.0, "scenario.controller":
                                      "passive", "scenario.initial_speed": 0.0,
                                      "scenario.initial_pitch_rate": 0.0})
    return run(c)


def test_on_the_default_floor_toes_do_not_sink_more_than_three_millimetres(gait, pad):
    s = gait.summary
    assert s["status"] == "ok"
    # at every physics step (the energetics replay), landings included
    assert 0 < s["max_toe_penetration_m"] <= 0.003
    assert -toe_height(gait.log).min() <= s["max_toe_penetration_m"] + 1e-12
    # and the energy bookkeeping still closes there (a floor this stiff needs the step)
    assert s["energy_balance_error"] < 0.01
    # the soft pad lets them sink: the figure says so
    assert pad.summary["max_toe_penetration_m"] > 0.01


@pytest.mark.parametrize("which", ["gait", "pad"])
def test_a_real_contact_has_the_table_2_friction_and_the_floor_solref(which, request):
    run_ = request.getfixturevalue(which)
    c, log = run_.config, run_.log
    model = build_model(c)
    data = mujoco.MjData(model)
    i = int(np.flatnonzero(log["contact"][:, 0] & (log["touch"][:, 0] > 200))[3])
    mujoco.mj_setState(model, data, log["state"][i], INTEGRATION_STATE)
    mujoco.mj_forward(model, data)
    ground, toe = model.geom("ground").id, model.geom("back_toe").id
    found = [data.contact[k] for k in range(data.ncon)
             if {data.contact[k].geom1, data.contact[k].geom2} == {ground, toe}]
    assert found
    assert found[0].friction[0] == pytest.approx(c.robot.friction)  # mixed: max of equals
    assert tuple(found[0].solref) == pytest.approx((c.solver.floor_timeconst,
                                                    c.solver.floor_dampratio))


def test_the_logged_contact_is_the_force_against_the_thresholds(gait):
    log, g = gait.log, gait.config.gait
    contact, touch = log["contact"], log["touch"]
    assert np.all(contact[touch > g.touch_on])
    assert not np.any(contact[touch < g.touch_off])
    np.testing.assert_array_equal(contact, hysteresis(touch, g.touch_on, g.touch_off))
    # the controller's filtered view is kept beside it: it turns on only on a physical
    # contact and off only off one, and filters out bounces, so it switches less often
    # (over 8 starts 1e-9 m/s apart: half as often or less; agreeing on 88-90 % of samples)
    online = log["contact_online"]
    rise, fall = online[1:] & ~online[:-1], ~online[1:] & online[:-1]
    assert np.all(contact[1:][rise]) and not np.any(contact[1:][fall])
    physical_rises = np.count_nonzero(contact[1:] & ~contact[:-1], axis=0)
    assert np.all(np.count_nonzero(rise, axis=0) < 0.75 * physical_rises)
    assert 0.8 < np.mean(online == contact) < 1.0


def test_a_strike_is_seen_by_the_log_and_the_summary(drop):
    log, s = drop.log, drop.summary
    found = strikes(log)
    assert len(found) >= 2 and s["swing_strikes"] == len(found)
    t = log["time"]
    for k in found:
        inside = (t >= k["t_start"]) & (t < k["t_end"])
        assert np.all(log["contact"][inside, k["leg"]])
        assert np.all(log["leg_mode"][inside, k["leg"]] == SWING)
    # the strikes carry the robot: impulse = weight x time + momentum change (to the
    # control period's sampling of the force)
    model = build_model(drop.config)
    mass = float(sum(model.body_mass))
    expected = mass * GRAVITY * s["t_end_s"] + mass * (log["com_vel"][-1, 1]
                                                       - log["com_vel"][0, 1])
    assert s["swing_strike_impulse_ns"] == pytest.approx(expected, rel=0.05)
    assert s["swing_strike_impulse_ns"] == pytest.approx(sum(k["impulse_ns"] for k in found))


def _lift_off_log(back_down: int) -> dict:
    """One leg's stance ends at sample 5 (its mode swings from there); the toe leaves
    at sample 3 and comes back down at `back_down` for one sample."""
    n = 12
    contact = np.zeros((n, 2), dtype=bool)
    contact[:3, 0] = True
    contact[back_down, 0] = True
    mode = np.full((n, 2), SWING)
    mode[:5, 0] = STANCE
    return {"time": np.arange(n) * 0.005, "leg_mode": mode, "contact": contact,
            "touch": np.where(contact, 800.0, 0.0)}


def test_a_toe_back_down_before_the_stance_ends_is_a_bounce_not_a_strike():
    # a sample's mode is the controller's choice from that sample's state: a contact
    # first seen at the sample that ends the stance began while the stance was on
    assert strikes(_lift_off_log(back_down=5)) == []
    assert strikes(_lift_off_log(back_down=4)) == []
    # one sample later it began in swing: a strike, with its impulse and peak
    found = strikes(_lift_off_log(back_down=6))
    assert [(k["leg"], k["t_start"], k["t_end"]) for k in found] == [(0, 0.03, 0.035)]
    assert found[0]["impulse_ns"] == pytest.approx(800.0 * 0.005)
    assert found[0]["peak_n"] == 800.0


def test_strides_count_their_strikes_and_clearance(gait):
    rows, log = gait.strides, gait.log
    found = strikes(log)
    spanned = [k for k in found if rows[0]["t_start"] <= k["t_start"] < rows[-1]["t_end"]]
    assert sum(r["swing_strikes"] for r in rows) == len(spanned)
    flights = swings(log)
    assert all(f["clearance_m"] > -0.003 for f in flights)
    per_leg = [np.median([f["clearance_m"] for f in flights if f["leg"] == leg])
               for leg in range(2)]
    assert gait.summary["median_swing_clearance_m"] == pytest.approx(min(per_leg))
    for r in rows:
        for leg in ("back", "front"):
            v = r[f"{leg}_clearance_m"]
            assert np.isnan(v) or v > -0.003
    # a stride begins where a stance's physical contact began
    starts = [r["t_start"] for r in rows]
    i = np.searchsorted(log["time"], starts)
    assert np.all(log["contact"][i, 0]) and not np.any(log["contact"][i - 1, 0])
    assert np.all(np.any(log["leg_mode"][i[:, None] + np.arange(10), 0] == STANCE, axis=1))


def test_the_floor_time_constant_is_at_least_two_timesteps():
    with pytest.raises(cfg.ConfigError, match="solver.floor_timeconst .* at least two"):
        cfg.replace(cfg.RunConfig(), {"solver.floor_timeconst": 0.0004})
    cfg.replace(cfg.RunConfig(), {"solver.floor_timeconst": 0.002, "solver.timestep": 0.001})


def test_the_filmstrip_cycle_has_a_flight_and_a_frame_in_it(gait):
    from mjbound.control.phase import FLIGHT
    from mjbound.metrics.strides import cycle_with_flight
    from mjbound.viz.render import _strip_times

    rows, log = gait.strides, gait.log
    k = cycle_with_flight(rows, 10)
    assert k is not None and k >= min(10, len(rows) - 1) and rows[k]["flight_s"] > 0
    assert all(r["flight_s"] == 0 for r in rows[min(10, len(rows) - 1):k])
    times = _strip_times(log, rows[k]["t_start"], rows[k]["t_end"], 6)
    assert len(times) == 6 and np.all(np.diff(times) > 0)
    phase = log["phase"][np.searchsorted(log["time"], times).clip(0, len(log["time"]) - 1)]
    assert np.any(phase == FLIGHT)
    no_flight = [dict(r, flight_s=0.0) for r in rows]
    assert cycle_with_flight(no_flight, 10) is None


def test_the_toes_stay_within_three_millimetres_where_they_go_deepest():
    """The tracking controller up the paper's incline lands hardest of the reproduce
    experiments (2.5 mm over 10 s, docs/floor.md); its first 4 s stay within 3 mm."""
    c = cfg.replace(cfg.RunConfig(), {"scenario.controller": "tracking",
                                      "scenario.speed_command": "1.8",
                                      "scenario.incline": 0.1, "scenario.duration": 4.0})
    s = run(c, energetics=True).summary
    assert s["status"] == "ok"
    assert 0 < s["max_toe_penetration_m"] <= 0.003
