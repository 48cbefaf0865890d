"""The floor: toes that do not sink, the friction of Table 2 on real contacts, phases
from physical contact, and swing strikes seen by the log and the summary."""

from pathlib import Path

import mujoco
import numpy as np
import pytest

from mjbound import config as cfg
from mjbound.control.base import STANCE, SWING
from mjbound.metrics.contact import contacts, strikes, swings, toe_height
from mjbound.metrics.contact_steps import reduce_steps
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
    # between the thresholds a sample keeps its physics steps' state, not its neighbours'
    steps = log["contact_time"][:-1] > 0
    assert np.all(steps[contact[1:]])
    # the controller's filtered view is kept beside it: it turns on only on a physical
    # contact and off only off one, and filters out bounces, so it switches less often
    online = log["contact_online"]
    rise, fall = online[1:] & ~online[:-1], ~online[1:] & online[:-1]
    assert np.all(contact[1:][rise]) and not np.any(contact[1:][fall])
    physical_rises = np.count_nonzero(contact[1:] & ~contact[:-1], axis=0)
    assert np.all(np.count_nonzero(rise, axis=0) < physical_rises)
    assert 0.8 < np.mean(online == contact) < 1.0


def test_a_strike_is_seen_by_the_log_and_the_summary(drop):
    log, s = drop.log, drop.summary
    found = strikes(log)
    assert len(found) >= 2 and s["swing_strikes"] == len(found)
    t = log["time"]
    for k in found:
        inside = (t >= k["t_start"]) & (t < k["t_end"])
        first = np.searchsorted(t, k["t_start"], side="right") - 1
        assert log["contact_starts"][first, k["leg"]] > 0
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
    """One leg's stance ends at sample 5 (its mode swings from there); one physics step
    per sample: the toe is on the ground over intervals 0-2 and comes back down for the
    interval `back_down` - 1, which sample `back_down` is the first to see."""
    n = 12
    force = np.zeros((n, 1, 2))
    force[:3, 0, 0] = 800.0
    force[back_down - 1, 0, 0] = 800.0
    mode = np.full((n, 2), SWING)
    mode[:5, 0] = STANCE
    t = np.arange(n) * 0.005
    return {"time": t, "leg_mode": mode, **reduce_steps(force, t, 0.005, 20.0, 5.0)}


def test_a_toe_back_down_before_the_stance_ends_is_a_bounce_not_a_strike():
    # a contact that begins between two ticks began under the earlier tick's mode: one
    # the sample that ends the stance is the first to see began while the stance was on
    assert strikes(_lift_off_log(back_down=5)) == []
    assert strikes(_lift_off_log(back_down=4)) == []
    # one sample later it began in swing: a strike, dated to its physics steps, with its
    # impulse and peak
    found = strikes(_lift_off_log(back_down=6))
    assert [(k["leg"], k["t_start"], k["t_end"]) for k in found] == [(0, 0.025, 0.03)]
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
    # a stride begins where a stance's physical contact began, at a physics step
    starts = np.array([r["t_start"] for r in rows])
    assert np.all(np.isin(starts, contacts(log).episodes[0]["start"]))
    i = np.searchsorted(log["time"], starts)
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
    """The paper's open loop lands hardest of the reproduce experiments on the foot pad
    (2.4 mm over 10 s, flat and up the paper's incline; the bound at 2.5 m/s 1.4 mm);
    up the incline its first 4 s stay within 3 mm."""
    c = cfg.replace(cfg.RunConfig(), {"scenario.incline": 0.1, "scenario.duration": 4.0})
    s = run(c, energetics=True).summary
    assert s["status"] == "ok"
    assert 0 < s["max_toe_penetration_m"] <= 0.003


def test_the_toe_contact_converges_with_the_step():
    """The default open loop on the foot pad, its ticks replayed at 0.25, 0.125 and
    0.0625 ms: the same contact episodes per stance and median peak touchdown force
    within 10 %, a stance one episode and a few bounces, no toe deeper than 3 mm
    (mjbound validate's row); docs/analysis/foot_pad.json is that pad."""
    import json

    from mjbound.analysis.contact_convergence import FOOT_PAD
    from mjbound.analysis.validate import contact_convergence

    pad = json.loads(open("docs/analysis/foot_pad.json").read())["solver"]
    assert {f"solver.{k}": v for k, v in pad.items()} == FOOT_PAD
    defaults = cfg.RunConfig().solver
    assert {k: getattr(defaults, k.split(".")[1]) for k in FOOT_PAD} == FOOT_PAD  # the default
    rows = contact_convergence()
    assert [r.passed for r in rows] == [True] * 3, rows
    assert 1.0 <= rows[0].measured <= 4.0  # episodes per stance


def test_mujocos_default_impedance_chatters_at_the_steps_scale():
    """On MuJoCo's default impedance (0.9 at zero distance) a stance's episodes grow
    as the step shrinks: the contact does not converge."""
    from mjbound.analysis.contact_convergence import convergence

    c = cfg.replace(cfg.RunConfig(), {"scenario.duration": 0.6,
                                      "solver.contact_impedance": "mujoco"})
    coarse, fine = convergence(c, refinements=(1, 2))["steps"]
    assert coarse["episodes_per_stance"] > 5
    assert fine["episodes_per_stance"] > 1.5 * coarse["episodes_per_stance"]


def test_the_bare_model_stands_on_the_default_floor():
    """The MJCF alone (python -m mujoco.viewer) has the config's default contact."""
    from mjbound.robot.model import model_path

    built, bare = build_model(cfg.RunConfig()), mujoco.MjModel.from_xml_path(str(model_path()))
    for geom in ("back_toe", "front_toe", "trunk_collision"):
        np.testing.assert_allclose(bare.geom(geom).solref, built.geom(geom).solref)
        np.testing.assert_allclose(bare.geom(geom).solimp, built.geom(geom).solimp)
    for joint in ("back_knee", "front_spring"):
        np.testing.assert_allclose(bare.joint(joint).solimp, built.joint(joint).solimp)
    assert bare.opt.timestep == built.opt.timestep


@pytest.mark.parametrize("limits, expected", [("contact", "continuous"), ("mujoco", "mujoco"),
                                              ("continuous", "continuous")])
def test_the_joint_limits_impedance_follows_the_contacts_or_its_own_field(limits, expected):
    from mjbound.robot.model import MUJOCO_SOLIMP, solimp

    c = cfg.replace(cfg.RunConfig(), {"solver.contact_impedance": "continuous",
                                      "solver.limit_impedance": limits})
    m = build_model(c)
    width = c.solver.contact_width
    np.testing.assert_allclose(m.geom("back_toe").solimp, solimp("continuous", width))
    want = solimp(expected, width)
    np.testing.assert_allclose(m.joint("back_knee").solimp, want)
    np.testing.assert_allclose(m.joint("front_spring").solimp, want)
    assert m.geom("back_toe").solimp[0] < 0.01 < MUJOCO_SOLIMP[0]


def test_the_hard_floor_files_hold_the_hard_floor():
    """docs/analysis/hard_floor.json is HARD_FLOOR, and hard_floor_gait.json is it with
    the open-loop gait of docs/gait_search/true_bound_10s.json (the set-up the docs
    scripts pin)."""
    import json

    from mjbound.analysis.contact_convergence import HARD_FLOOR

    floor = json.loads((ANALYSIS / "hard_floor.json").read_text())
    assert {f"{s}.{k}": v for s, d in floor.items() for k, v in d.items()} == HARD_FLOOR
    gait = json.loads((ANALYSIS.parent / "gait_search" / "true_bound_10s.json").read_text())
    both = json.loads((ANALYSIS / "hard_floor_gait.json").read_text())
    assert ({f"{s}.{k}": v for s, d in both.items() for k, v in d.items()}
            == {**HARD_FLOOR, **gait["best_values"]})


def test_impratio_reaches_the_engine_within_its_range():
    """solver.impratio is MuJoCo's opt.impratio (what it does to the pad's loaded toe,
    median slide 30 mm/s at 1 and 5.5 mm/s at 100, is measured by
    scripts/docs/toe_slip.py, docs/analysis/toe_slip.json)."""
    assert build_model(cfg.RunConfig()).opt.impratio == 1.0
    stiff = cfg.replace(cfg.RunConfig(), {"solver.impratio": 100.0})
    assert build_model(stiff).opt.impratio == 100.0
    with pytest.raises(cfg.ConfigError, match="solver.impratio"):
        cfg.replace(cfg.RunConfig(), {"solver.impratio": 0.5})
