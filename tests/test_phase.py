import numpy as np

from mjbound.control.phase import (
    BACK_STANCE,
    DOUBLE_STANCE,
    FLIGHT,
    FRONT_STANCE,
    PhaseDetector,
    episodes,
    phase_code,
)

DT = 0.002


def detector(nsim=1, on=20.0, off=5.0, min_stance=0.04, min_flight=0.04, td_debounce=0.004,
             lo_debounce=0.010):
    ones = np.ones(nsim)
    return PhaseDetector.create(on * ones, off * ones, min_stance * ones, min_flight * ones,
                                td_debounce * ones, lo_debounce * ones,
                                initial_contact=np.zeros((nsim, 2), bool))


def feed(det, forces):
    """forces: (n, nsim, 2); returns the (n, nsim, 2) contact states."""
    out = []
    for k, f in enumerate(forces):
        out.append(det.update(np.full(f.shape[0], k * DT), f).copy())
    return np.array(out)


def test_hysteresis_ignores_forces_inside_the_band():
    f = np.zeros((200, 1, 2))
    f[10:100, 0, 0] = 100.0   # a clean stance
    f[100:150, 0, 0] = 10.0   # inside the band (5..20 N): still in contact
    c = feed(detector(), f)
    assert not c[:12, 0, 0].any() and c[20:150, 0, 0].all()
    assert not c[:, 0, 1].any()


def test_debounce_rejects_a_short_bounce_and_dwell_rejects_early_liftoff():
    f = np.zeros((200, 1, 2))
    f[10:11, 0, 1] = 500.0    # a 2 ms spike: shorter than the debounce
    f[50:150, 0, 1] = 300.0
    f[60:65, 0, 1] = 0.0      # a 10 ms bounce right after touchdown: within min_stance
    f[100:103, 0, 1] = 0.0    # 6 ms of chatter mid-stance: shorter than the lift-off debounce
    c = feed(detector(), f)
    assert not c[:50, 0, 1].any()
    assert c[55:150, 0, 1].all()
    assert not c[160:, 0, 1].any()


def test_cycles_count_back_touchdowns_per_simulation():
    n = 1000
    f = np.zeros((n, 2, 2))
    for start in range(0, n, 100):       # sim 0: a back touchdown every 0.2 s
        f[start:start + 30, 0, 0] = 300.0
    for start in range(0, n, 250):       # sim 1: every 0.5 s
        f[start:start + 30, 1, 0] = 300.0
    det = detector(nsim=2)
    feed(det, f)
    np.testing.assert_array_equal(det.cycles, [9, 3])


def test_phase_codes_and_contact_episodes():
    contact = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0], [1, 0]], bool)
    np.testing.assert_array_equal(phase_code(contact), [FLIGHT, BACK_STANCE, DOUBLE_STANCE,
                                                        FRONT_STANCE, FLIGHT, BACK_STANCE])
    starts, ends = episodes(contact[:, 0])
    np.testing.assert_array_equal(starts, [1, 5])
    np.testing.assert_array_equal(ends, [3, 6])  # the last lasts to the end
    assert [a.tolist() for a in episodes(contact[:, 1])] == [[2], [4]]
    assert [a.tolist() for a in episodes(np.zeros(3, bool))] == [[], []]


def test_physical_contact_is_the_force_against_the_thresholds_with_no_debounce():
    from mjbound.control.phase import hysteresis

    f = np.zeros((12, 2))
    f[2:9, 0] = 100.0   # a stance
    f[5, 0] = 10.0      # between touch_off and touch_on: still in contact
    f[6, 0] = 2.0       # below touch_off for one sample: a bounce, off at once
    f[10, 1] = 25.0     # one sample above touch_on: a strike, on at once
    f[11, 1] = 10.0     # and it stays on between the thresholds
    out = hysteresis(f, 20.0, 5.0)
    np.testing.assert_array_equal(np.flatnonzero(out[:, 0]), [2, 3, 4, 5, 7, 8])
    np.testing.assert_array_equal(np.flatnonzero(out[:, 1]), [10, 11])
    start = np.full((3, 1), 10.0)  # between the thresholds from the first sample: off
    assert not hysteresis(start, 20.0, 5.0).any()


def test_the_compiled_filter_is_the_python_it_compiles_on_chattering_forces(monkeypatch):
    """Forces that chatter across both thresholds, a NaN among them, through the
    compiled update and through its py_func: the same contact, events and times."""
    from mjbound.control import phase, phase_tick

    rng = np.random.default_rng(3)
    f = rng.choice([0.0, 3.0, 10.0, 25.0, 300.0], size=(400, 3, 2))
    f[50, 1, 0] = np.nan
    compiled = detector(nsim=3)
    a = feed(compiled, f)
    assert a.any() and not a.all()
    monkeypatch.setattr(phase, "_update", phase_tick.update.py_func)
    python = detector(nsim=3)
    b = feed(python, f)
    np.testing.assert_array_equal(a, b)
    for name in ("t_change", "t_pending", "touchdowns", "liftoffs", "cycles", "touch"):
        np.testing.assert_array_equal(getattr(compiled, name), getattr(python, name), name)
