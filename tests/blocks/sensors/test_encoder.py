"""encoder: quantisation, eq 29 speed, eq 30 acceleration, seeded noise."""
import math

import numpy as np
import pytest

from blocks.sensors.encoder import Encoder
from cosim.block import BASE
from cosim.testing import harness

T = 0.01


def encoder(seed=0, **params):
    return harness(Encoder, params, inputs={"wheel_angle": [0.0, 0.0]}, step=T, period=T,
                   seed=seed, stop_time=30000 * T)   # the noise table covers the samples


def run(b, angles):
    """Drive like the engine: output(t) then update(t); returns (angle, speed, accel)."""
    out = []
    for k, a in enumerate(angles):
        b.wheel_angle[:] = list(a)
        b.output(k * T)
        out.append((list(b.angle), list(b.speed), list(b.accel)))
        b.update(k * T)
    return [np.array(v) for v in zip(*out)]


def test_is_discrete_and_feedthrough():
    assert Encoder.sample_time == BASE
    assert Encoder.inputs[0].feedthrough


def test_angles_are_quantised_to_pulses_counted_so_far():
    b = encoder(pulses_per_rev=2000)
    q = 2 * math.pi / 2000
    true = np.linspace(-1.0, 1.0, 777)
    angle, _, _ = run(b, [(a, 0.5 * a) for a in true])
    counts = angle / q
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-9)      # whole pulses
    assert np.all(angle[:, 0] <= true + 1e-12) and np.all(true - angle[:, 0] < q)
    assert angle[0, 0] == pytest.approx(math.floor(-1.0 / q) * q)        # floor, also < 0


def test_constant_acceleration_gives_exact_second_difference_and_speed():
    """theta = m q k^2 (whole pulses at every sample): eq 30 exact, eq 29 = speed at t - T/2."""
    ppr, m = 2000, 3
    q = 2 * math.pi / ppr
    a = 2 * m * q / T**2
    t = np.arange(40) * T
    theta = 0.5 * a * t**2
    angle, speed, accel = run(encoder(pulses_per_rev=ppr), [(th, -th) for th in theta])
    np.testing.assert_allclose(angle[:, 0], theta, rtol=1e-12)
    assert list(speed[0]) == [0.0, 0.0] and list(accel[1]) == [0.0, 0.0]  # no history yet
    np.testing.assert_allclose(speed[1:, 0], a * (t[1:] - T / 2), rtol=1e-9)
    np.testing.assert_allclose(accel[2:, 0], a, rtol=1e-9)
    np.testing.assert_allclose(accel[2:, 1], -a, rtol=1e-9)


def test_ideal_encoder_on_a_smooth_motion():
    t = np.arange(200) * T
    theta = 0.4 * t**2 + np.sin(t)
    angle, speed, accel = run(encoder(pulses_per_rev=0), [(th, th) for th in theta])
    assert np.array_equal(angle[:, 0], theta)           # ideal: no quantisation, no noise
    th_dot = 0.8 * (t - T / 2) + np.cos(t - T / 2)
    th_ddot = 0.8 - np.sin(t - T)                       # centred: one sample late
    np.testing.assert_allclose(speed[1:, 0], th_dot[1:], atol=1e-5)
    np.testing.assert_allclose(accel[2:, 0], th_ddot[2:], atol=1e-4)


def test_noise_statistics_and_bias():
    std, bias = [0.01, 0.02], [0.001, -0.002]
    b = encoder(pulses_per_rev=0, noise_std=std, bias=bias, seed=4)
    angle, _, _ = run(b, [(1.0, 2.0)] * 20000)
    err = angle - [1.0, 2.0]
    n = len(err)
    np.testing.assert_allclose(err.mean(axis=0), bias, atol=4 * max(std) / math.sqrt(n))
    np.testing.assert_allclose(err.std(axis=0), std, rtol=0.03)
    assert abs(np.corrcoef(err[:-1, 0], err[1:, 0])[0, 1]) < 0.03        # white


def test_same_seed_same_outputs():
    motion = [(0.01 * k, 0.02 * k) for k in range(300)]
    runs = [run(encoder(seed=s, noise_std=[0.005, 0.005]), motion) for s in (7, 7, 8)]
    for x, y in zip(runs[0], runs[1]):
        assert np.array_equal(x, y)
    assert not np.array_equal(runs[0][0], runs[2][0])


def test_output_does_not_consume_noise():
    b = encoder(noise_std=[0.01, 0.01], pulses_per_rev=0)
    b.wheel_angle[:] = [1.0, 1.0]
    b.output(0.0)
    first = list(b.angle)
    b.output(0.0)
    assert b.angle == first                 # same sample until update draws the next
    b.update(0.0)
    b.output(T)
    assert b.angle != first
