"""The loop solver is one algorithm in both modes: cosim.loops.make_solver run as Python
over lists (LoopSolver) and compiled with numba (cosim.accel.loopsolve) take the same
sweeps, keep the same Jacobians, reach the same bits and fail with the same residual."""
from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("numba")

from numba import njit  # noqa: E402
from numba.extending import register_jitable  # noqa: E402

import cosim  # noqa: E402
from cosim.accel import AcceleratedSimulation, program  # noqa: E402
from cosim.accel.loopsolve import solver, tear_source, work_size  # noqa: E402
from cosim.errors import RunError  # noqa: E402
from cosim.loops import (HEAD, JACOBIANS, MAX_ITER, METHOD, NEWTON, RESIDUAL,  # noqa: E402
                         SOLVES, SWEEPS, TOL, LoopSolver, work_sizes)
from test_accel_core import assert_same, run_both  # noqa: E402


# -- the same loop, G(z) written once, solved by both forms of the solver ------------------
@register_jitable
def g_linear(v, t):       # y = 1 + (z0 + z1)/4, z = [y/2, 1 - y/2 + t/10]
    v[0] = 1.0 + 0.25 * (v[1] + v[2])
    v[1] = 0.5 * v[0]
    v[2] = 1.0 - 0.5 * v[0] + 0.1 * t


@register_jitable
def g_cosine(v, t):       # y = cos(y) + t/5: nonlinear, the chord Jacobian goes stale
    v[0] = math.cos(v[0]) + 0.2 * t


@register_jitable
def g_saturating(v, t):   # e = r - sat(4 e): the slope changes from -4 to 0 on the way
    v[0] = (2.0 + t) - min(0.5, max(-0.5, 4.0 * v[0]))


@register_jitable
def g_no_root(v, t):      # y = y^2 + 1: no real fixed point
    v[0] = v[0] * v[0] + 1.0


@register_jitable
def g_nan(v, t):
    v[0] = math.nan


CASES = {"linear": (g_linear, 3), "cosine": (g_cosine, 1), "saturating": (g_saturating, 1),
         "no_root": (g_no_root, 1), "nan": (g_nan, 1)}
TIMES = (0.0, 0.5, 1.0, 1.5, 3.0)


def interpreted(g, n, method):
    v = [0.0] * n
    return LoopSolver("a, b", [lambda t: g(v, t)], [v], 1e-10, 30, method), v


COMPILED: dict = {}


def compiled(g, n, method):
    """(call, S, st, w); the method is a value of st, so both methods share one compile."""
    if g not in COMPILED:
        COMPILED[g] = _compile(g, n)
    st = np.zeros(HEAD + n * n)
    st[TOL], st[MAX_ITER], st[METHOD] = 1e-10, 30, NEWTON if method == "newton" else 0.0
    return COMPILED[g], np.zeros(n), st, np.zeros(work_size(n))


def _compile(g, n):
    ns: dict = {}
    exec(tear_source(0, [(0, n)]), ns)  # noqa: S102 - the generated read0/write0

    @njit
    def sweep(env, t):
        g(env[0], t)
    solve = solver(sweep, ns["read0"], ns["write0"])
    ntmp, nhist = work_sizes(n)

    @njit
    def call(S, t, st, w):
        return solve((S,), t, st, w[:n], w[n:2 * n], w[2 * n:2 * n + ntmp],
                     w[2 * n + ntmp:2 * n + ntmp + nhist])
    return call


@pytest.mark.parametrize("method", ["newton", "anderson"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_interpreted_and_compiled_solvers_take_the_same_path(case, method):
    g, n = CASES[case]
    loop, v = interpreted(g, n, method)
    call, S, st, w = compiled(g, n, method)
    for t in TIMES:
        try:
            loop(t)
            ok_a = True
        except RunError:
            ok_a = False
        ok_b = call(S, t, st, w)
        assert ok_a == ok_b, t
        for field in (SWEEPS, SOLVES, JACOBIANS):
            assert loop.state[field] == st[field], (t, field)
        if case == "no_root" and method == "anderson":
            # 30 Anderson steps of a map without fixed point: numpy and numba run lstsq and
            # dG @ gamma in different LAPACK/BLAS builds, and the map amplifies their
            # last-bit difference (docs/accelerated.md): the same failure, not the same bits.
            # Every converging case is bit for bit.
            assert st[RESIDUAL] > 1e-6 and loop.state[RESIDUAL] > 1e-6
            continue
        assert np.array_equal(np.array(v), S, equal_nan=True), t   # bit for bit
        assert np.array_equal(loop.state[RESIDUAL], st[RESIDUAL], equal_nan=True), t
        if loop.get_state() is not None:                            # the same inverse
            assert np.array_equal(np.ravel(loop.get_state()), st[HEAD:])
        if not ok_a:
            break
    converges = case in ("linear", "cosine", "saturating")
    assert ok_a is converges
    if converges:
        assert loop.solves == len(TIMES)
        assert loop.iterations > loop.solves      # the Newton/Anderson steps were taken
    if case == "saturating" and method == "newton":
        assert loop.jacobians >= 2                # the chord Jacobian was refreshed


def test_the_linear_case_reaches_its_analytic_fixed_point():
    loop, v = interpreted(g_linear, 3, "newton")
    loop(2.0)  # y = 1 + (y/2 + 1 - y/2 + 0.2)/4 = 1.3
    assert v == pytest.approx([1.3, 0.65, 0.55], abs=1e-12)
    assert loop.jacobians == 1 and loop.iterations == 1 + 6 + 1 + 1


# -- diagrams: both modes, a nonlinear loop, counters, non-convergence ----------------------
SAT = """
name: loop_sat
simulation: {step: 0.01, stop_time: 0.3, solver: rk4, algebraic_loops: solve}
blocks:
  hold: {type: unit_delay, params: {initial: 0.25}}
  ref:  {type: step, params: {time: 0.1, after: 2.0}}
  err:  {type: sum, params: {signs: "+-"}}
  k:    {type: gain, params: {k: 4.0}}
  sat:  {type: saturation, params: {lower: -0.5, upper: 0.5}}
  lag:  {type: transfer_fn, params: {num: [1.0], den: [0.2, 1.0]}}
connections: [ref.y -> err.u1, sat.y -> err.u2, err.y -> k.u, k.y -> sat.u,
              err.y -> lag.u, lag.y -> hold.u]
record: {every: 0.01, signals: [err.y, sat.y, lag.y, hold.y]}
"""


@pytest.fixture(autouse=True)
def _cache(tmp_path_factory, monkeypatch):
    monkeypatch.setenv("COSIM_ACCEL_CACHE", str(tmp_path_factory.getbasetemp() / "accel"))


def diagram_file(tmp_path, text: str) -> str:
    """A file, not a spec: ``cosim.run`` applies its overrides (the mode) to a path only."""
    path = tmp_path / "loop.yaml"
    path.write_text(text)
    return str(path)


def test_saturating_loop_matches_interpreted_with_a_stateful_first_block(tmp_path):
    """Block 0 (hold) has a discrete state: the loop's work space must not take its name."""
    a, b = run_both(diagram_file(tmp_path, SAT), tmp_path)
    assert a["/err/y"]["value"][-1] == pytest.approx(1.5, abs=1e-9)   # e = 2 - 0.5
    assert a["/hold/y"]["value"][0] == 0.25
    assert_same(a, b, rel=0.0)


def test_compiled_loop_counters_equal_the_interpreted_solvers(monkeypatch):
    progs = []
    build = program.build_program
    monkeypatch.setattr(program, "build_program", lambda sim: progs.append(build(sim)) or
                        progs[-1])
    interp = cosim.Simulation(cosim.check(cosim.loads(SAT)))
    interp.run()
    AcceleratedSimulation(cosim.check(cosim.loads(SAT)), announce=False).run()
    (prog,) = progs
    solvers = {s.label: s for s in interp.schedule.loops}
    assert sorted(solvers) == sorted(lp.label for lp in prog.loops) and prog.loops
    for lp in prog.loops:
        s, row = solvers[lp.label], prog.loop_state[lp.index]
        assert (s.iterations, s.solves, s.jacobians) == (row[SWEEPS], row[SOLVES],
                                                         row[JACOBIANS]), lp.label
        assert s.solves > 0
    main = solvers["err, k, sat"]
    assert main.jacobians == 1 and main.iterations > main.solves   # Newton steps were taken


def test_non_convergence_names_the_loop_alike_in_both_modes(tmp_path):
    """The saturating loop from a Jacobian taken where the gain is unsaturated (r = 0.05
    before the step): at the step (t = 0.1) the chord updates are slow, two are not enough."""
    spec = (SAT.replace("algebraic_loops: solve", "algebraic_loops: {mode: solve, "
                                                  "max_iterations: 2}")
            .replace("time: 0.1, after: 2.0", "time: 0.1, before: 0.05, after: 2.0"))
    errors, path = {}, diagram_file(tmp_path, spec)
    for mode in ("interpreted", "accelerated"):
        sim = (cosim.Simulation if mode == "interpreted" else AcceleratedSimulation)(
            cosim.check(path, ["record.enabled=false"]))
        with pytest.raises(RunError) as e:
            sim.run()
        errors[mode] = e.value
    assert not getattr(sim, "warnings", []) and sim.accelerated
    a, b = errors["interpreted"], errors["accelerated"]
    assert "algebraic loop [err, k, sat] did not converge in 2 iterations (residual" in str(a)
    assert str(a) == str(b)              # the same loop, time and residual
    assert a.time == b.time == pytest.approx(0.1)
