import json

import pytest

from mjbound import config as cfg


@pytest.mark.parametrize("assignment, pattern", [
    ("robot.spring_k=-5", r"robot\.spring_k = -5\.0 is out of range: valid is \(0\.0, 10000000\.0\] N/m"),
    ("robot.body_mass=0", r"robot\.body_mass = 0\.0 is out of range"),
    ("robot.friction=abc", r"robot\.friction = 'abc' is not a number"),
    ("robot.legs_per_lumped_leg=1.5", r"robot\.legs_per_lumped_leg = '1\.5' must be a whole number"),
    ("scenario.incline=0.9", r"scenario\.incline = 0\.9 is out of range: valid is \[-0\.4, 0\.4\] rad"),
    ("solver.integrator=leapfrog", r"solver\.integrator = 'leapfrog' is not valid: choose one of"),
    ("robot.nonsense=1", r"unknown config field 'robot\.nonsense'"),
    ("nosection.x=1", r"unknown config field 'nosection\.x'"),
    ("robot.spring_k", r"not of the form section\.field=value"),
    ("robot.spring_k=nan", r"robot\.spring_k = nan is not finite"),
    ("robot.lower_link_min_length=0.3", r"robot\.lower_link_min_length = 0\.3 must be below "
     r"robot\.spring_free_length"),
])
def test_bad_values_are_refused_with_field_value_and_range(assignment, pattern):
    with pytest.raises(cfg.ConfigError, match=pattern):
        cfg.apply_overrides(cfg.RunConfig(), [assignment])


def test_control_period_must_be_a_multiple_of_the_timestep():
    with pytest.raises(cfg.ConfigError, match="whole multiple of solver.timestep"):
        cfg.apply_overrides(cfg.RunConfig(), ["solver.control_period=0.0012"])


def test_required_sweep_fields_exist_and_apply():
    c = cfg.apply_overrides(cfg.RunConfig(), ["robot.spring_k=4000", "robot.spring_damping=10",
                                              "robot.body_mass=20", "robot.friction=0.5"])
    assert (c.robot.spring_k, c.robot.spring_damping, c.robot.body_mass, c.robot.friction) == \
        (4000.0, 10.0, 20.0, 0.5)


def test_config_round_trips_through_json(tmp_path):
    c = cfg.apply_overrides(cfg.RunConfig(), ["gait.back_touchdown_angle=0.2",
                                              "scenario.duration=3"])
    path = tmp_path / "c.json"
    path.write_text(json.dumps({"config": c.to_dict()}))
    assert cfg.load(path) == c


def test_every_field_has_unit_source_and_range():
    rows = cfg.describe_fields()
    assert len(rows) > 30
    for row in rows:
        assert row["unit"] and row["source"] and row["range"], row


MASS_FIELDS = ("robot.body_mass", "robot.thigh_mass", "robot.shank_mass",
               "robot.body_inertia", "robot.thigh_inertia", "robot.shank_inertia")


def _ends(name: str) -> tuple[float, float]:
    _, f = cfg.field_of(name)
    return f.metadata["lo"], f.metadata["hi"]


@pytest.mark.parametrize("corner", ["low", "high", "light trunk, heavy legs",
                                    "heavy trunk, light legs", "one leg per lumped leg"])
def test_every_mass_and_inertia_the_config_accepts_compiles(corner):
    """The ends of the mass and inertia ranges (and mixes of them) all compile: what
    MuJoCo refuses, the config refuses first, with the reason."""
    from mjbound.robot.model import build_model

    low = {n: _ends(n)[0] for n in MASS_FIELDS}
    high = {n: _ends(n)[1] for n in MASS_FIELDS}
    trunk = ("robot.body_mass", "robot.body_inertia")
    values = {"low": low, "high": high,
              "light trunk, heavy legs": {**high, **{n: low[n] for n in trunk}},
              "heavy trunk, light legs": {**low, **{n: high[n] for n in trunk}},
              "one leg per lumped leg": {**low, "robot.legs_per_lumped_leg": 1}}[corner]
    config = cfg.replace(cfg.RunConfig(), values)
    model, r = build_model(config), config.robot
    n = r.legs_per_lumped_leg
    for body, mass, pitch_inertia in (("trunk", r.body_mass, r.body_inertia),
                                      ("back_thigh", n * r.thigh_mass, n * r.thigh_inertia),
                                      ("front_shank", n * r.shank_mass, n * r.shank_inertia)):
        assert model.body(body).mass[0] == pytest.approx(mass, rel=1e-12), body
        assert model.body(body).inertia[1] == pytest.approx(pitch_inertia, rel=1e-12), body


@pytest.mark.parametrize("name, value, reason", [
    ("robot.body_inertia", 1e-9, "triangle inequality"),
    ("robot.body_inertia", 0.0049, "triangle inequality"),
    ("robot.thigh_inertia", 1e-16, "singular"),
    ("robot.shank_mass", 1e-16, "singular"),
])
def test_what_mujoco_cannot_compile_is_refused_with_the_reason(name, value, reason):
    with pytest.raises(cfg.ConfigError, match=reason):
        cfg.replace(cfg.RunConfig(), {name: value})
