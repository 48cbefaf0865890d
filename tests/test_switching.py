"""Switching dated within the tick (control/switching.py): the algebra of dated
conditions, and the impulse a late switch makes up."""

import numpy as np

from mjbound.control import switching as sw


def test_a_crossing_is_dated_by_linear_interpolation():
    # g went from -1 to 3 over the tick: it crossed zero a quarter in, 3/4 of a tick ago
    c = sw.crossing(np.array([3.0, 3.0, -2.0]), np.array([-1.0, 1.0, 2.0]))
    assert c.value.tolist() == [True, True, False]
    assert np.allclose(c.held, [0.75, 1.0, 0.5])
    assert sw.crossing(np.array([1.0]), np.array([np.nan])).held[0] == 1.0


def test_a_compound_condition_changes_when_its_last_part_does():
    a = sw.Timed(np.array([True, True, False]), np.array([0.2, 1.0, 0.3]))
    b = sw.Timed(np.array([True, True, True]), np.array([0.6, 1.0, 1.0]))
    both = a & b
    assert both.value.tolist() == [True, True, False]
    # true since the later part turned true; false since the first part turned false
    assert np.allclose(both.held, [0.2, 1.0, 0.3])
    either = sw.Timed(np.array([False]), np.array([0.4])) | sw.Timed(np.array([True]),
                                                                     np.array([0.7]))
    assert either.value.tolist() == [True] and np.allclose(either.held, [0.7])
    assert (~a).value.tolist() == [False, False, True]


def test_a_timer_is_dated_exactly():
    t = sw.timer(np.array([[0.0107, 0.009]]), np.array([[0.01]]), np.array([[0.001]]))
    assert t.value.tolist() == [[True, False]]
    assert np.allclose(t.held, [[0.7, 1.0]])


def test_the_make_up_gives_the_impulse_of_a_switch_at_the_event():
    # law a until the event, b after; the event 0.3 of a tick before the tick that sees it
    a, b, h, late = 2.0, -5.0, 1e-3, 0.3
    exact = (1 - late) * h * a + late * h * b + h * b  # over the two ticks around it
    sampled = h * a + h * float(sw.make_up(np.array(b), np.array(a), np.array(late)))
    assert abs(sampled - exact) < 1e-15
    # weights: a condition turned true 0.3 of a tick ago weighs its law 1.3 for a tick
    w = sw.weight(np.array([True, False, True]), np.array([False, True, True]),
                  np.array([0.3, 0.4, 0.9]))
    assert np.allclose(w, [1.3, -0.4, 1.0])
    assert np.allclose(sw.mix(w, np.array(1.0), np.array(0.0)), w)
