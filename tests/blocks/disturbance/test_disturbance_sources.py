"""Disturbance torque sources: harmonic, constant, steps, noise."""
import math

import numpy as np
import pytest

from blocks.disturbance.constant import ConstantTorque
from blocks.disturbance.harmonic import HarmonicTorque
from blocks.disturbance.noise import TorqueNoise
from blocks.disturbance.steps import TorqueSteps
from cosim.block import BASE, CONTINUOUS
from cosim.errors import ParameterError
from cosim.testing import harness


def test_harmonic_defaults_are_the_papers_second_case():
    b = harness(HarmonicTorque)
    assert b.sample_time == CONTINUOUS
    for t in (0.0, 0.3, 2.0, 7.5):
        b.output(t)
        assert b.torque == pytest.approx([1e4 * math.sin(t), 1e4 * math.cos(t)], abs=1e-9)


def test_harmonic_figure_8_case():
    b = harness(HarmonicTorque, {"phase": [math.pi / 2, math.pi / 2]})
    b.output(1.2)
    assert b.torque == pytest.approx([1e4 * math.cos(1.2), 1e4 * math.sin(1.2 + math.pi / 2)])
    b = harness(HarmonicTorque, {"amplitude": [2.0, 0.5], "frequency": [3.0, 0.5],
                                 "phase": [0.1, -1.0]})
    b.output(0.7)
    assert b.torque == pytest.approx([2 * math.sin(2.1 + 0.1), 0.5 * math.sin(0.35 - 1.0)])


def test_constant_default_is_the_papers_first_case():
    b = harness(ConstantTorque)
    b.output(3.0)
    assert b.torque == [0.1, 0.1]


def test_steps_switch_at_their_times():
    b = harness(TorqueSteps, {"times": [0.3, 1.0], "values": [[1.0, -1.0], [0.0, 2.0]]})
    expect = {0.0: [0.0, 0.0], 0.29: [0.0, 0.0], 0.1 + 0.2: [1.0, -1.0], 0.7: [1.0, -1.0],
              1.0: [0.0, 2.0], 5.0: [0.0, 2.0]}
    for t, v in expect.items():
        b.output(t)
        assert b.torque == v, t


def test_steps_check():
    with pytest.raises(ParameterError) as e:
        harness(TorqueSteps, {"times": [1.0, 0.5], "values": [[0, 0], [1, 1]]})
    assert e.value.param == "times"
    with pytest.raises(ParameterError) as e:
        harness(TorqueSteps, {"times": [1.0, 2.0], "values": [[0, 0]]})
    assert e.value.param == "values"


def sample_noise(seed, n=5000, **params):
    b = harness(TorqueNoise, params, seed=seed, stop_time=n * 1e-3)   # the run its table covers
    out = []
    for k in range(n):
        b.output(k * 1e-3)
        b.output(k * 1e-3)              # output is repeatable within a step
        out.append(list(b.torque))
        b.update(k * 1e-3)
    return np.array(out)


def test_noise_is_seeded_with_the_given_statistics():
    assert TorqueNoise.sample_time == BASE
    a = sample_noise(1, std=[0.5, 2.0], mean=[0.1, -1.0])
    assert np.array_equal(a, sample_noise(1, std=[0.5, 2.0], mean=[0.1, -1.0]))
    assert not np.array_equal(a, sample_noise(2, std=[0.5, 2.0], mean=[0.1, -1.0]))
    assert a.mean(axis=0) == pytest.approx([0.1, -1.0], abs=4 * 2.0 / math.sqrt(5000))
    assert a.std(axis=0) == pytest.approx([0.5, 2.0], rel=0.05)
    assert abs(np.corrcoef(a[:-1, 0], a[1:, 0])[0, 1]) < 0.06      # white
    with pytest.raises(ParameterError) as e:
        harness(TorqueNoise, {"std": [-1.0, 1.0]})
    assert e.value.param == "std"
