"""Whole-diagram tests of the master algorithm: accuracy, rates, loops, determinism."""
from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.block import BASE, Block, Port
from cosim.diagram import loads
from cosim.elaborate import elaborate
from cosim.errors import DiagramError, RunError
from cosim.master import Simulation
from cosim.probe import Probe
from cosim.registry import default_registry


def run(text: str, signals: list[str], overrides=None, registry=None, generated=True):
    model = elaborate(loads(text, "test.yaml", overrides or []), registry)
    sim = Simulation(model, generated=generated)
    probe = Probe(sim, signals)
    sim.add_recorder(probe)
    result = sim.run()
    return probe, result, sim


SINE_INT = """
name: sine-integral
simulation: {step: 0.01, stop_time: 3.0, solver: rk4}
blocks:
  src: {type: sine, params: {amplitude: 2.0, frequency: 1.5, phase: 0.3}}
  int: {type: integrator, params: {initial: 0.5}}
connections: [src.y -> int.u]
"""


def _sine_int_error(solver: str, h: float) -> float:
    p, _, _ = run(SINE_INT, ["int.y"], [f"simulation.solver={solver}", f"simulation.step={h}"])
    t = p.time
    exact = 0.5 + 2.0 / 1.5 * (math.cos(0.3) - np.cos(1.5 * t + 0.3))
    return float(np.max(np.abs(p["int.y"][:, 0] - exact)))


@pytest.mark.parametrize("solver,order", [("euler", 1), ("bs3", 3), ("rk4", 4)])
def test_integrated_sine_converges_at_solver_order(solver, order):
    e1, e2 = _sine_int_error(solver, 0.02), _sine_int_error(solver, 0.01)
    assert math.log2(e1 / e2) == pytest.approx(order, abs=0.15)
    assert e2 < {1: 2e-2, 3: 1e-6, 4: 1e-8}[order]


OSC = """
name: oscillator
simulation: {step: 0.05, stop_time: 6.0, solver: rk4}
blocks:
  osc: {type: state_space, params: {A: [[0, 1], [-1, 0]], B: [[0], [0]], C: [[1, 0]], D: [[0]], x0: [0, 1]}}
  zero: {type: constant, params: {value: 0.0}}
connections: [zero.y -> osc.u]
"""


@pytest.mark.parametrize("solver,order", [("bs3", 3), ("rk4", 4)])
def test_oscillator_converges_at_order(solver, order):
    errs = []
    for h in (0.1, 0.05):
        p, _, _ = run(OSC, ["osc.y"], [f"simulation.solver={solver}", f"simulation.step={h}"])
        errs.append(float(np.max(np.abs(p["osc.y"][:, 0] - np.sin(p.time)))))
    assert math.log2(errs[0] / errs[1]) == pytest.approx(order, abs=0.2)


MULTIRATE = """
name: multirate
simulation: {step: 0.01, stop_time: 1.0}
blocks:
  clk: {type: clock}
  slow: {type: zero_order_hold, sample_time: 0.1}
  late: {type: zero_order_hold, sample_time: [0.05, 0.02]}
connections: [clk.y -> slow.u, clk.y -> late.u]
"""


def test_multirate_outputs_are_held_between_samples():
    p, _, sim = run(MULTIRATE, ["clk.y", "slow.y", "late.y"])
    t = p.time
    slow = p["slow.y"][:, 0]
    late = p["late.y"][:, 0]
    np.testing.assert_allclose(slow, np.floor(t / 0.1 + 1e-9) * 0.1, atol=1e-12)
    k = np.round(t / 0.01).astype(int)
    expect = np.where(k >= 2, ((k - 2) // 5 * 5 + 2) * 0.01, 0.0)
    np.testing.assert_allclose(late, expect, atol=1e-12)
    assert sim.schedule.hyperperiod == 10


def test_integer_clock_has_no_drift_over_1e7_steps():
    model = elaborate(loads("""
name: clock
simulation: {step: 0.001, stop_time: 1.0}
blocks: {clk: {type: clock}}
""", "c.yaml"))
    sim = Simulation(model)
    sim.initialize()
    step = sim._compile()
    k = 10_000_000 + 7
    step(k, k + 1, k)
    assert sim.buffer("clk", "y")[0] == k * 0.001
    acc = 0.0
    for _ in range(10_000):
        acc += 0.001
    assert acc != 10_000 * 0.001  # what a float accumulator would have drifted to


LOOP = """
name: linear-loop
simulation: {step: 0.01, stop_time: 0.2, algebraic_loops: error}
blocks:
  c: {type: sine, params: {amplitude: [2.0, -1.0], frequency: 3.0, bias: 0.5}}
  s: {type: sum, params: {signs: "+-"}}
  g: {type: gain, params: {k: [[3.0, 1.0], [0.5, 2.0]]}}
connections:
  - c.y -> s.u1
  - g.y -> s.u2
  - s.y -> g.u
"""


def test_algebraic_loop_refused_unless_allowed():
    with pytest.raises(DiagramError, match=r"algebraic loop: .*unit_delay"):
        elaborate(loads(LOOP, "loop.yaml"))
    model = elaborate(loads(LOOP, "loop.yaml",
                            ["simulation.algebraic_loops={mode: error, allow: [[g]]}"]))
    assert model.loops


@pytest.mark.parametrize("policy", ["solve", "{allow: [[s, g]]}", "{mode: solve, method: anderson}"])
def test_allowed_linear_loop_converges_to_closed_form(policy):
    # y = u - K y  =>  y = (I + K)^-1 u; plain fixed point diverges (|K| > 1): Anderson needed
    p, res, _ = run(LOOP, ["c.y", "s.y"], [f"simulation.algebraic_loops={policy}"])
    K = np.array([[3.0, 1.0], [0.5, 2.0]])
    expect = np.linalg.solve(np.eye(2) + K, p["c.y"].T).T
    np.testing.assert_allclose(p["s.y"], expect, rtol=1e-9, atol=1e-9)
    assert all(v < 8 for v in res.loop_iterations.values())


def test_newton_solves_a_linear_loop_in_two_sweeps_per_step():
    p, res, sim = run(LOOP, ["s.y"], ["simulation.algebraic_loops=solve"])
    (solver,) = sim.schedule.loops
    assert solver.jacobians == 1  # taken once, reused every step
    assert res.loop_iterations["s, g"] < 2.3  # 2 sweeps per step after the first


def test_loop_non_convergence_names_loop_time_and_residual():
    text = LOOP.replace("[[3.0, 1.0], [0.5, 2.0]]", "1.0").replace('"+-"', '"++"')  # y = u + y
    with pytest.raises(RunError, match=r"t=0 s.*algebraic loop \[s, g\] did not converge in 3 "
                                       r"iterations \(residual"):
        run(text, ["s.y"], ["simulation.algebraic_loops={mode: solve, max_iterations: 3, "
                            "tolerance: 1e-14}"])


NOISE = """
name: noise
simulation: {step: 0.01, stop_time: 0.5, seed: 7}
blocks:
  n: {type: white_noise, params: {std: [1.0, 2.0]}}
  m: {type: white_noise, params: {std: [1.0]}}
  int: {type: integrator}
connections: [n.y -> int.u]
"""


def test_same_seed_gives_identical_trace_and_other_seed_differs():
    a, _, _ = run(NOISE, ["n.y", "m.y", "int.y"])
    b, _, _ = run(NOISE, ["n.y", "m.y", "int.y"])
    c, _, _ = run(NOISE, ["n.y", "m.y", "int.y"], ["simulation.seed=8"])
    assert np.array_equal(a["int.y"], b["int.y"]) and np.array_equal(a["n.y"], b["n.y"])
    assert not np.array_equal(a["n.y"], c["n.y"])
    assert not np.array_equal(a["n.y"][:, 0], a["m.y"][:, 0])  # per-block streams
    assert np.std(a["n.y"][:, 1]) > np.std(a["n.y"][:, 0])


def test_generated_and_interpreted_loops_agree():
    for text, sig in ((SINE_INT, "int.y"), (MULTIRATE, "late.y"), (NOISE, "int.y")):
        a, _, _ = run(text, [sig], generated=True)
        b, _, _ = run(text, [sig], generated=False)
        assert np.array_equal(a[sig], b[sig])


class _Blowup(Block):
    """Outputs 1/(1 - t): Inf at t = 1.

    Inputs:
    Outputs:
        y [1] (any): the value
    """

    outputs = (Port("y", size=1),)

    def output(self, t):
        self.y[0] = 1.0 / (1.0 - t) if t != 1.0 else math.inf


class _Raiser(Block):
    """Raises at t >= 0.5.

    Inputs:
        u [1] (any): ignored
    Outputs:
        y [1] (any): zero
    """

    inputs = (Port("u", size=1),)
    outputs = (Port("y", size=1),)
    sample_time = BASE

    def output(self, t):
        if t >= 0.5:
            raise ZeroDivisionError("boom")


def _reg():
    return default_registry().extended({"blowup": _Blowup, "raiser": _Raiser})


def test_nonfinite_output_stops_run_naming_block_port_time():
    text = "name: x\nsimulation: {step: 0.25, stop_time: 2}\nblocks: {b: {type: blowup}}\n"
    with pytest.raises(RunError, match=r"t=1 s, block 'b', port 'y': output became Inf"):
        run(text, ["b.y"], registry=_reg())


def test_block_exception_names_block_and_time():
    text = ("name: x\nsimulation: {step: 0.1, stop_time: 1}\nblocks:\n  c: {type: constant}\n"
            "  r: {type: raiser}\nconnections: [c.y -> r.u]\n")
    with pytest.raises(RunError, match=r"t=0.5 s, block 'r': ZeroDivisionError: boom"):
        run(text, ["c.y"], registry=_reg())


def test_stop_request_ends_cleanly():
    model = elaborate(loads(SINE_INT, "s.yaml", ["simulation.stop_time=100"]))
    sim = Simulation(model)
    calls = []

    def progress(n):
        calls.append(n)
        sim.request_stop()
    res = sim.run(progress)
    assert not res.completed and res.reason == "stopped on request"
    assert res.steps == len(calls) * 2000 < model.n_steps


def test_unit_delay_breaks_loop_and_delays_one_step():
    text = """
name: delay
simulation: {step: 0.1, stop_time: 1.0}
blocks:
  clk: {type: clock}
  d: {type: unit_delay, params: {initial: -1.0}}
connections: [clk.y -> d.u]
"""
    p, _, _ = run(text, ["clk.y", "d.y"])
    np.testing.assert_allclose(p["d.y"][1:, 0], p["clk.y"][:-1, 0])
    assert p["d.y"][0, 0] == -1.0
