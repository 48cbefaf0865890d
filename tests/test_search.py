import numpy as np
import pytest

from mjbound import config as cfg
from mjbound.analysis.gait_search import SPACE, score, search


def test_score_prefers_the_paper_speed_and_refuses_falls():
    base = {"status": "ok", "cycles": 30, "mean_speed_mps": 1.5, "double_stance_fraction": 0.05,
            "bound_cycle_fraction": 1.0, "stride_frequency_hz": 1.6, "swing_strikes": 0,
            "median_swing_clearance_m": 0.03}
    periods = np.full(30, 0.3)
    assert score(base, periods) == pytest.approx(0.0, abs=1e-12)
    # swing strikes and a low swing clearance cost only when weighted
    struck = {**base, "swing_strikes": 15, "median_swing_clearance_m": 0.01}
    assert score(struck, periods) == pytest.approx(0.0, abs=1e-12)
    assert score(struck, periods, strike_weight=2.0) == pytest.approx(1.0)
    assert score(struck, periods, clearance_weight=2.0) == pytest.approx(1.0)
    assert score({**base, "mean_speed_mps": 1.0}, periods) > 0.3
    assert score({**base, "status": "fell"}, periods) == float("inf")
    assert score(base, np.r_[np.full(15, 0.3), np.tile([0.2, 0.4], 8)]) > 0.3  # irregular


def test_search_is_seeded_and_stays_in_its_box():
    """A tiny search runs twice to the same answer, within SPACE."""
    base = cfg.apply_overrides(cfg.RunConfig(), ["scenario.duration=0.6"])
    a = search(base, samples=2, rounds=2, seed=3, workers=1)
    b = search(base, samples=2, rounds=2, seed=3, workers=1)
    assert a["best_values"] == b["best_values"] and a["evaluated"] == 4
    for name, value in a["best_values"].items():
        lo, hi = SPACE[name]
        assert lo <= value <= hi
    assert cfg.from_dict(a["best_config"]).scenario.duration == 0.6
