"""Discrete: unit_delay, zero_order_hold, discrete_state_space, discrete_transfer_fn."""
import numpy as np
import pytest
from scipy.signal import dlsim

from blocks.discrete.discrete_state_space import DiscreteStateSpace
from blocks.discrete.discrete_transfer_fn import DiscreteTransferFn
from blocks.discrete.unit_delay import UnitDelay
from blocks.discrete.zero_order_hold import ZeroOrderHold
from cosim.block import BASE
from cosim.errors import ParameterError
from cosim.testing import harness


def run(block, us):
    """Drive a SISO discrete block like the engine: output(t) then update(t) each hit."""
    ys = []
    for k, u in enumerate(us):
        block.u[0] = u
        block.output(k * 0.1)
        ys.append(block.y[0])
        block.update(k * 0.1)
    return ys


def test_discrete_blocks_default_to_the_base_step():
    for cls in (UnitDelay, ZeroOrderHold, DiscreteStateSpace, DiscreteTransferFn):
        assert cls.sample_time == BASE


def test_unit_delay_outputs_previous_input():
    b = harness(UnitDelay, {"initial": 5.0}, inputs={"u": [0.0]})
    assert b.y == [5.0]
    assert run(b, [1.0, 2.0, 3.0, 4.0]) == [5.0, 1.0, 2.0, 3.0]


def test_unit_delay_input_is_not_feedthrough_and_output_ignores_it():
    b = harness(UnitDelay, {"initial": [1.0, 2.0]}, inputs={"u": [0.0, 0.0]})
    assert b.port_specs()[0][0].feedthrough is False
    b.u[:] = [9.0, 9.0]
    b.output(0.0)
    assert b.y == [1.0, 2.0]       # output depends on state only
    b.update(0.0)
    b.u[:] = [7.0, 7.0]            # input changed after the update: no effect until next
    b.output(0.1)
    assert b.y == [9.0, 9.0]


def test_unit_delay_initial_broadcast_and_mismatch():
    b = harness(UnitDelay, {"initial": 0.5}, inputs={"u": [0.0, 0.0, 0.0]})
    assert b.y == [0.5, 0.5, 0.5]
    with pytest.raises(ParameterError) as e:
        harness(UnitDelay, {"initial": [1.0, 2.0]}, inputs={"u": [0.0, 0.0, 0.0]})
    assert e.value.param == "initial"


def test_zero_order_hold_passes_input_at_hits():
    b = harness(ZeroOrderHold, inputs={"u": [1.0, 2.0]})
    assert b.port_specs()[0][0].feedthrough is True
    b.output(0.0)
    assert b.y == [1.0, 2.0]
    b.u[:] = [3.0, 4.0]
    b.update(0.0)                  # no state: the held value only changes at output
    assert b.y == [1.0, 2.0]
    b.output(0.1)
    assert b.y == [3.0, 4.0]


def test_discrete_state_space_matches_scipy_dlsim():
    A = [[0.9, 0.1], [-0.2, 0.8]]
    B = [[1.0], [0.5]]
    C = [[1.0, -1.0]]
    D = [[0.3]]
    us = [1.0, 0.0, -2.0, 0.5, 3.0, 0.0, 0.0, 1.0]
    b = harness(DiscreteStateSpace, {"A": A, "B": B, "C": C, "D": D, "x0": [1.0, -1.0]})
    _, ref, _ = dlsim((np.array(A), np.array(B), np.array(C), np.array(D), 1.0),
                      np.array(us), x0=np.array([1.0, -1.0]))
    assert run(b, us) == pytest.approx(ref[:, 0].tolist(), abs=1e-12)


def test_discrete_state_space_feedthrough_follows_d():
    common = {"A": [[0.5]], "B": [[1.0]], "C": [[2.0]]}
    b = harness(DiscreteStateSpace, common, inputs={"u": [0.0]})
    assert b.port_specs()[0][0].feedthrough is False
    b.u[0] = 100.0
    b.output(0.0)
    assert b.y == [0.0]
    b = harness(DiscreteStateSpace, dict(common, D=[[1.0]]), inputs={"u": [0.0]})
    assert b.port_specs()[0][0].feedthrough is True


def test_discrete_state_space_mimo_sizes():
    b = harness(DiscreteStateSpace, {"A": [[1, 0], [0, 1]], "B": [[1, 0, 0], [0, 1, 1]],
                                     "C": [[1, 1]]},
                inputs={"u": [1.0, 2.0, 3.0]})
    assert len(b.y) == 1
    b.update(0.0)
    b.output(0.1)
    assert b.y == [6.0]


@pytest.mark.parametrize("params, name", [
    ({"A": [[1, 0]], "B": [[1]], "C": [[1, 0]]}, "A"),
    ({"A": [[1]], "B": [[1], [1]], "C": [[1]]}, "B"),
    ({"A": [[1]], "B": [[1]], "C": [[1, 1]]}, "C"),
    ({"A": [[1]], "B": [[1]], "C": [[1]], "D": [[1, 2]]}, "D"),
    ({"A": [[1]], "B": [[1]], "C": [[1]], "x0": [0, 0]}, "x0"),
])
def test_discrete_state_space_shape_errors(params, name):
    with pytest.raises(ParameterError) as e:
        harness(DiscreteStateSpace, params)
    assert e.value.param == name


def test_discrete_state_space_input_size_checked():
    with pytest.raises(ParameterError) as e:
        harness(DiscreteStateSpace, {"A": [[1]], "B": [[1, 1]], "C": [[1]]},
                inputs={"u": [1.0]})
    assert e.value.param == "B"


@pytest.mark.parametrize("num, den", [
    ([1.0], [1.0, -0.5]),                 # strictly proper: one-step delay
    ([0.2, 0.1], [1.0, -1.1, 0.3]),
    ([1.0, -0.3], [2.0, -0.4]),           # biproper
    ([0.0, 0.5, 0.2], [1.0, 0.1, 0.02]),  # leading zero in num
])
def test_discrete_transfer_fn_matches_scipy(num, den):
    us = [1.0, 1.0, -1.0, 0.5, 0.0, 2.0, 0.0, 0.0, -1.0, 1.0]
    b = harness(DiscreteTransferFn, {"num": num, "den": den})
    _, ref = dlsim((np.trim_zeros(num, "f"), np.array(den), 1.0), np.array(us))
    assert run(b, us) == pytest.approx(ref[:, 0].tolist(), abs=1e-12)


def test_discrete_transfer_fn_feedthrough_iff_biproper():
    strict = harness(DiscreteTransferFn, {"num": [1.0], "den": [1.0, -0.5]})
    assert strict.port_specs()[0][0].feedthrough is False
    bi = harness(DiscreteTransferFn, {"num": [1.0, 0.0], "den": [1.0, -0.5]})
    assert bi.port_specs()[0][0].feedthrough is True


def test_discrete_transfer_fn_pure_gain():
    b = harness(DiscreteTransferFn, {"num": [3.0], "den": [2.0]})
    assert run(b, [1.0, -2.0]) == [1.5, -3.0]


@pytest.mark.parametrize("num, den, name", [
    ([1.0, 0.0, 0.0], [1.0, 0.5], "num"),
    ([1.0], [0.0, 0.0], "den"),
])
def test_discrete_transfer_fn_errors(num, den, name):
    with pytest.raises(ParameterError) as e:
        harness(DiscreteTransferFn, {"num": num, "den": den})
    assert e.value.param == name
