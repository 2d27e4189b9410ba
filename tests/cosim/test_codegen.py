"""cosim.codegen: the generated step loop computes exactly what the interpreted one does."""
from __future__ import annotations

import math

import pytest

from cosim.codegen import UNROLL_MAX, compile_chunk
from cosim.solvers import METHODS, RK4_FACTORED, make_stepper


def _system(n: int):
    """A nonlinear chain: x' = -sin(x) * y + cos(t) with y, a 'minor' output, = x shifted."""
    x = [0.1 * (i + 1) for i in range(n)]
    y = [0.0] * n

    def minor(t):
        y[:] = [x[(i + 1) % n] * 0.5 + t for i in range(n)]

    def deriv(t):
        return [-math.sin(a) * b + math.cos(t + i) for i, (a, b) in enumerate(zip(x, y))]
    return x, y, minor, deriv


def _bits(values):
    return [float(v).hex() for v in values]


@pytest.mark.parametrize("method", [*METHODS, RK4_FACTORED])
@pytest.mark.parametrize("n", [1, 3, UNROLL_MAX, UNROLL_MAX + 5])
def test_generated_chunk_equals_the_interpreted_stepper_to_the_last_bit(method, n):
    h, steps = 0.013, 200
    xa, ya, minor_a, deriv_a = _system(n)
    stepper = make_stepper(method, [xa], [deriv_a], minor_a)
    for k in range(steps):
        t = k * h
        minor_a(t)
        stepper(t, h)

    xb, yb, minor_b, deriv_b = _system(n)
    now = [0]
    run = compile_chunk(h=h, outputs=[(minor_b,)], updates=[()], minor=(minor_b,), states=[xb],
                        derivs=[deriv_b], method=method, check=lambda: True, report=None,
                        captures=[], every=1, now=now)
    run(0, steps + 1, steps)   # step `steps` only computes outputs
    minor_a(steps * h)
    assert _bits(xb) == _bits(xa)
    assert _bits(yb) == _bits(ya)
    assert now == [steps]
    assert ("for a, q0" in run.__source__) == (n > UNROLL_MAX)


def test_phases_captures_and_updates_run_in_the_master_order():
    log = []
    outs = [(lambda t: log.append(("o0", t)),), (lambda t: log.append(("o1", t)),)]
    upds = [(lambda t: log.append(("u0", t)),), ()]
    run = compile_chunk(h=0.5, outputs=outs, updates=upds, minor=(), states=[], derivs=[],
                        method="rk4", check=lambda: True, report=None,
                        captures=[lambda k: log.append(("c", k))], every=2, now=[0])
    run(0, 3, 2)
    assert log == [("o0", 0.0), ("c", 0), ("u0", 0.0), ("o1", 0.5), ("o0", 1.0), ("c", 2)]


def test_a_failed_check_reports_the_time():
    seen = []
    run = compile_chunk(h=0.25, outputs=[()], updates=[()], minor=(), states=[], derivs=[],
                        method="euler", check=lambda: False, report=seen.append,
                        captures=[], every=1, now=[0])
    run(0, 2, 5)
    assert seen == [0.0, 0.25]
