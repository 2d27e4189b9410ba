"""Sources: constant, step, ramp, sine, clock."""
import math

import pytest

from blocks.sources.clock import Clock
from blocks.sources.constant import Constant
from blocks.sources.ramp import Ramp
from blocks.sources.sine import Sine
from blocks.sources.step import Step
from cosim.errors import ParameterError
from cosim.testing import harness


def test_constant_scalar_and_vector():
    b = harness(Constant, {"value": 2.5})
    assert b.y == [2.5]
    b = harness(Constant, {"value": [1, -2, 3]})
    b.output(7.0)
    assert b.y == [1.0, -2.0, 3.0]


def test_constant_rejects_non_numbers():
    with pytest.raises(ParameterError, match="number") as e:
        harness(Constant, {"value": "abc"})
    assert e.value.param == "value"
    with pytest.raises(ParameterError) as e:
        harness(Constant, {"value": []})
    assert e.value.param == "value"


def test_step_switches_at_time_with_broadcast():
    b = harness(Step, {"time": 0.5, "before": 0, "after": [1.0, 2.0]})
    b.output(0.4999)
    assert b.y == [0.0, 0.0]
    b.output(0.5)
    assert b.y == [1.0, 2.0]
    b.output(3.0)
    assert b.y == [1.0, 2.0]


def test_step_vector_lengths_must_agree():
    with pytest.raises(ParameterError) as e:
        harness(Step, {"before": [0, 0, 0], "after": [1, 2]})
    assert e.value.param == "after"


def test_ramp_holds_initial_then_rises():
    b = harness(Ramp, {"slope": [2.0, -1.0], "start_time": 1.0, "initial": 3.0})
    b.output(0.5)
    assert b.y == [3.0, 3.0]
    b.output(2.5)
    assert b.y == pytest.approx([6.0, 1.5])


def test_sine_two_wheel_harmonic_disturbance():
    b = harness(Sine, {"amplitude": [1e4, 1e4], "frequency": 1.0,
                       "phase": [0.0, math.pi / 2]})
    assert len(b.y) == 2
    for t in (0.0, 0.3, 1.7, 12.0):
        b.output(t)
        assert b.y == pytest.approx([1e4 * math.sin(t), 1e4 * math.cos(t)], abs=1e-9)


def test_sine_bias_frequency_and_scalar_broadcast():
    b = harness(Sine, {"amplitude": 2.0, "frequency": [3.0, 0.5], "bias": 1.0})
    b.output(0.7)
    assert b.y == pytest.approx([1 + 2 * math.sin(2.1), 1 + 2 * math.sin(0.35)])


def test_sine_mismatched_lengths_name_the_parameter():
    with pytest.raises(ParameterError, match="2 elements where the other parameters have 3") as e:
        harness(Sine, {"amplitude": [1, 1], "phase": [0, 1, 2]})
    assert e.value.param == "amplitude"


def test_clock_outputs_time():
    b = harness(Clock)
    assert b.y == [0.0]
    b.output(4.25)
    assert b.y == [4.25]
