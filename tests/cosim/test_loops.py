"""cosim.loops: the algebraic-loop solver on small loops with known fixed points."""
from __future__ import annotations

import math

import pytest

from cosim.errors import RunError
from cosim.loops import LoopSolver


def _loop(g, method="newton", tol=1e-10, max_iter=50):
    """A two-block loop u = y, y = g(u): tear variable y, fixed point y = g(y)."""
    y, u = [0.0], [0.0]

    def a(t):
        u[0] = y[0]

    def b(t):
        y[0] = g(u[0], t)
    return LoopSolver("a, b", [a, b], [y], tol, max_iter, method), y


@pytest.mark.parametrize("method", ["newton", "anderson"])
def test_linear_loop_converges_to_the_analytic_fixed_point(method):
    solver, y = _loop(lambda u, t: 2.0 - 0.5 * u + t, method)  # y = 2 - y/2 + t
    for t in (0.0, 1.0, 3.0):
        solver(t)
        assert y[0] == pytest.approx((2.0 + t) / 1.5, abs=1e-9)
    assert solver.solves == 3


def test_newton_solves_a_linear_loop_with_one_jacobian():
    solver, y = _loop(lambda u, t: 2.0 - 0.5 * u + t)
    for k in range(10):
        solver(0.1 * k)
    assert solver.jacobians == 1
    assert solver.iterations / solver.solves <= 2.5  # G(z) and one Newton update per step


@pytest.mark.parametrize("method", ["newton", "anderson"])
def test_nonlinear_loop_converges_to_the_fixed_point_of_cosine(method):
    solver, y = _loop(lambda u, t: math.cos(u), method)
    solver(0.0)
    assert y[0] == pytest.approx(0.7390851332151607, abs=1e-9)  # the Dottie number


def test_vector_tear_values_are_solved_together():
    y, z = [0.0], [0.0, 0.0]

    def f(t):  # y = 1 + (z0 + z1)/4, z = [y/2, 1 - y/2]
        y[0] = 1.0 + 0.25 * (z[0] + z[1])

    def g(t):
        z[:] = [0.5 * y[0], 1.0 - 0.5 * y[0]]
    solver = LoopSolver("f, g", [f, g], [y, z], 1e-12, 20)
    solver(0.0)
    assert y[0] == pytest.approx(1.25, abs=1e-12)
    assert z == pytest.approx([0.625, 0.375], abs=1e-12)


@pytest.mark.parametrize("method", ["newton", "anderson"])
def test_a_loop_without_fixed_point_raises_run_error(method):
    solver, _ = _loop(lambda u, t: u * u + 1.0, method, max_iter=20)  # y = y^2 + 1: no real root
    with pytest.raises(RunError, match=r"algebraic loop \[a, b\] did not converge in 20 "
                                       r"iterations") as e:
        solver(0.5)
    assert e.value.time == 0.5


def test_a_loop_producing_nan_raises_run_error():
    solver, _ = _loop(lambda u, t: math.nan)
    with pytest.raises(RunError, match="did not converge"):
        solver(0.0)
