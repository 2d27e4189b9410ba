"""cosim.solvers: the tableaus, the interpreted stepper, orders of accuracy."""
from __future__ import annotations

import math

import pytest

from cosim.solvers import METHODS, RK4_FACTORED, make_stepper, tableau


def _decay_error(method, h: float, t_end: float = 1.0) -> float:
    """|x(t_end) - e^-t_end| for dx/dt = -x, x(0) = 1, with fixed step h."""
    x = [1.0]
    step = make_stepper(method, [x], [lambda t: [-x[0]]], lambda t: None)
    n = round(t_end / h)
    for k in range(n):
        step(k * h, h)
    return abs(x[0] - math.exp(-t_end))


@pytest.mark.parametrize("method,ratio", [("euler", 2.0), ("bs3", 8.0), ("rk4", 16.0)])
def test_halving_the_step_divides_the_error_by_two_to_the_order(method, ratio):
    e1, e2 = _decay_error(method, 0.1), _decay_error(method, 0.05)
    assert e1 / e2 == pytest.approx(ratio, rel=0.06)
    assert METHODS[method].order == round(math.log2(ratio))


def test_one_euler_step_is_x_plus_h_times_slope():
    x = [2.0]
    make_stepper("euler", [x], [lambda t: [-x[0]]], lambda t: None)(0.0, 0.25)
    assert x == [2.0 - 0.25 * 2.0]


def test_rk4_step_of_the_decay_is_its_taylor_polynomial_to_fourth_order():
    h = 0.1
    x = [1.0]
    make_stepper("rk4", [x], [lambda t: [-x[0]]], lambda t: None)(0.0, h)
    assert x[0] == pytest.approx(1 - h + h**2 / 2 - h**3 / 6 + h**4 / 24, abs=1e-15)


def test_stages_set_states_and_call_minor_at_the_stage_times():
    seen = []
    x = [0.0]
    step = make_stepper("rk4", [x], [lambda t: [1.0]], lambda t: seen.append((t, x[0])))
    step(1.0, 0.5)
    # stage states x0 + h*a*k with k = 1: 0.25, 0.25, 0.5; at t + c*h
    assert seen == [(1.25, 0.25), (1.25, 0.25), (1.5, 0.5)]
    assert x == pytest.approx([0.5], abs=1e-15)  # h * (1/6 + 1/3 + 1/3 + 1/6)


def test_every_state_list_moves_together_and_in_place():
    a, b = [1.0, 2.0], [3.0]
    ida, idb = id(a), id(b)
    make_stepper("bs3", [a, b], [lambda t: [0.0, 1.0], lambda t: [-1.0]], lambda t: None)(0.0, 0.1)
    assert (id(a), id(b)) == (ida, idb)
    assert a == pytest.approx([1.0, 2.1], abs=1e-15) and b == pytest.approx([2.9], abs=1e-15)


def test_factored_rk4_is_the_same_method_written_over_one_denominator():
    assert RK4_FACTORED.c == METHODS["rk4"].c and RK4_FACTORED.a == METHODS["rk4"].a
    assert [w / RK4_FACTORED.den for w in RK4_FACTORED.b] == pytest.approx(METHODS["rk4"].b)
    assert _decay_error(RK4_FACTORED, 0.1) == pytest.approx(_decay_error("rk4", 0.1), rel=1e-6)


def test_weights_sum_to_one_and_rows_to_their_node():
    for tab in METHODS.values():
        assert sum(tab.b) / tab.den == pytest.approx(1.0, abs=1e-15)
        for s in range(tab.stages):
            assert sum(tab.a[s]) == pytest.approx(tab.c[s], abs=1e-15)


def test_unknown_method_names_the_choices():
    with pytest.raises(ValueError, match="unknown solver 'rk45'.*euler, rk4, bs3"):
        tableau("rk45")
