"""Continuous: integrator, state_space, transfer_fn against closed forms and scipy."""
import math

import numpy as np
import pytest
from scipy.signal import lsim, step

from blocks.continuous.integrator import Integrator
from blocks.continuous.state_space import StateSpace
from blocks.continuous.transfer_fn import TransferFn
from cosim.errors import ParameterError
from cosim.testing import harness, integrate


def sample(block, times, h):
    """Integrate from 0 and record y[0] at each time (inputs held)."""
    out, t = [], 0.0
    for t_next in times:
        integrate(block, t, t_next, h)
        t = t_next
        block.output(t)
        out.append(block.y[0])
    return out


def test_integrator_ramp_and_states():
    b = harness(Integrator, {"initial": [1.0, -1.0]}, inputs={"u": [2.0, 0.5]})
    assert b.state_count() == 2
    assert b.y == [1.0, -1.0]
    assert b.port_specs()[0][0].feedthrough is False
    integrate(b, 0.0, 1.5, 0.1)
    b.output(1.5)
    assert b.y == pytest.approx([4.0, -0.25])


def test_integrator_state_count_follows_input_with_scalar_initial():
    b = harness(Integrator, {"initial": 3.0}, inputs={"u": [0.0, 0.0, 0.0]})
    assert b.state_count() == 3 and b.x == [3.0, 3.0, 3.0]
    with pytest.raises(ParameterError) as e:
        harness(Integrator, {"initial": [1.0, 2.0]}, inputs={"u": [0.0, 0.0, 0.0]})
    assert e.value.param == "initial"


def test_state_space_harmonic_oscillator_is_sin_cos():
    b = harness(StateSpace, {"A": [[0, 1], [-1, 0]], "B": [[0], [0]],
                             "C": [[1, 0], [0, 1]], "x0": [0.0, 1.0]})
    assert b.state_count() == 2 and len(b.y) == 2
    assert b.port_specs()[0][0].feedthrough is False
    t = 0.0
    for t_next in (0.5, 1.0, 2.0, 3.14, 5.0):
        integrate(b, t, t_next, 0.01)
        t = t_next
        b.output(t)
        assert b.y == pytest.approx([math.sin(t), math.cos(t)], abs=1e-8)


def test_state_space_first_order_step_with_feedthrough():
    # dx/dt = -2x + u, y = 3x + 0.5u; step u=1 from x=0: y = 1.5(1 - e^-2t) + 0.5
    b = harness(StateSpace, {"A": [[-2.0]], "B": [[1.0]], "C": [[3.0]], "D": [[0.5]]},
                inputs={"u": [1.0]})
    assert b.port_specs()[0][0].feedthrough is True
    times = [0.1, 0.5, 1.0, 2.0]
    ys = sample(b, times, 0.01)
    assert ys == pytest.approx([1.5 * (1 - math.exp(-2 * t)) + 0.5 for t in times],
                               abs=1e-9)


@pytest.mark.parametrize("params, name", [
    ({"A": [[1, 0]], "B": [[1]], "C": [[1, 0]]}, "A"),
    ({"A": [], "B": [[1]], "C": [[1]]}, "A"),
    ({"A": [[1]], "B": [[1], [2]], "C": [[1]]}, "B"),
    ({"A": [[1]], "B": [[1]], "C": [[1, 2]]}, "C"),
    ({"A": [[1]], "B": [[1]], "C": [[1]], "D": [[0], [0]]}, "D"),
    ({"A": [[1]], "B": [[1]], "C": [[1]], "x0": [1, 2]}, "x0"),
])
def test_state_space_shape_errors(params, name):
    with pytest.raises(ParameterError) as e:
        harness(StateSpace, params)
    assert e.value.param == name


@pytest.mark.parametrize("num, den", [
    ([1.0], [1.0, 1.0]),
    ([4.0], [1.0, 0.8, 4.0]),              # underdamped second order
    ([1.0, 3.0], [1.0, 4.0, 3.0, 0.5]),
])
def test_transfer_fn_step_response_matches_scipy(num, den):
    grid = np.linspace(0.0, 4.0, 17)
    b = harness(TransferFn, {"num": num, "den": den}, inputs={"u": [1.0]})
    assert b.state_count() == len(den) - 1
    assert b.port_specs()[0][0].feedthrough is False
    _, ref = step((num, den), T=grid)
    assert sample(b, grid[1:].tolist(), 0.005) == pytest.approx(ref[1:].tolist(), abs=1e-7)


def test_transfer_fn_biproper_is_feedthrough_and_matches_lsim():
    num, den = [2.0, 1.0], [1.0, 3.0]          # (2s + 1) / (s + 3)
    b = harness(TransferFn, {"num": num, "den": den}, inputs={"u": [1.0]})
    assert b.port_specs()[0][0].feedthrough is True
    b.output(0.0)
    assert b.y == [2.0]                          # D = 2: jumps at once
    grid = np.linspace(0.0, 1.5, 7)
    _, ref, _ = lsim((num, den), U=np.ones(len(grid)), T=grid)
    assert sample(b, grid[1:].tolist(), 0.005) == pytest.approx(ref[1:].tolist(), abs=1e-7)


def test_transfer_fn_pure_gain_has_no_states():
    b = harness(TransferFn, {"num": [6.0], "den": [3.0]}, inputs={"u": [1.5]})
    assert b.state_count() == 0
    b.output(0.0)
    assert b.y == [3.0]


@pytest.mark.parametrize("num, den, name", [
    ([1.0, 0.0], [1.0], "num"),                # improper
    ([1.0], [0.0], "den"),
])
def test_transfer_fn_errors(num, den, name):
    with pytest.raises(ParameterError) as e:
        harness(TransferFn, {"num": num, "den": den})
    assert e.value.param == name
