import numpy as np

from mjbound.control.phase import (
    BACK_STANCE,
    DOUBLE_STANCE,
    FLIGHT,
    FRONT_STANCE,
    PhaseDetector,
    contact_events,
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


def test_phase_codes_and_events():
    contact = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0], [1, 0]], bool)
    np.testing.assert_array_equal(phase_code(contact), [FLIGHT, BACK_STANCE, DOUBLE_STANCE,
                                                        FRONT_STANCE, FLIGHT, BACK_STANCE])
    ev = contact_events(np.arange(6.0), contact)
    np.testing.assert_array_equal(ev["touchdown"][0], [1.0, 5.0])
    np.testing.assert_array_equal(ev["touchdown"][1], [2.0])
    np.testing.assert_array_equal(ev["liftoff"][0], [3.0])


def test_backdate_moves_accepted_changes_to_the_crossing():
    from mjbound.control.phase import backdate
    f = np.zeros((40, 2))
    f[10:30, 0] = 100.0
    f[31, 0] = 2.0           # a tail below touch_off: the lift-off began at sample 30
    online = np.zeros((40, 2), bool)
    online[12:35, 0] = True  # accepted 2 samples late, lift-off accepted 5 samples late
    out = backdate(f, online, 20.0, 5.0)
    np.testing.assert_array_equal(np.flatnonzero(out[:, 0]), np.arange(10, 30))
    assert not out[:, 1].any()
