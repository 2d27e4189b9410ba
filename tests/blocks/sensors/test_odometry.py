"""odometry: eq 7 dead reckoning from measured wheel speeds, body velocity [V, phi_dot]."""
import math

import numpy as np
import pytest

from blocks.sensors.encoder import Encoder
from blocks.sensors.odometry import Odometry
from cosim.errors import ParameterError
from cosim.testing import harness

T = 0.001
R, B, D = 0.15, 0.75, 0.03


def odometry(**params):
    return harness(Odometry, {"r": R, "b": B, "d": D, **params},
                   inputs={"wheel_speed": [0.0, 0.0]}, step=T, period=T)


def eq7(pose, w):
    """eq 7 written with the matrix of eq 6."""
    phi = pose[2]
    c, s = math.cos(phi), math.sin(phi)
    J = np.array([[R / 2 * c - D * R / (2 * B) * s, R / 2 * c + D * R / (2 * B) * s],
                  [R / 2 * s + D * R / (2 * B) * c, R / 2 * s - D * R / (2 * B) * c],
                  [R / (2 * B), -R / (2 * B)]])
    return pose + T * J @ w


def test_matches_eq_7_on_random_wheel_speeds():
    b = odometry(pose0=[1.0, -2.0, 0.4])
    pose = np.array([1.0, -2.0, 0.4])
    rng = np.random.default_rng(2)
    for k in range(500):
        w = rng.normal([3.0, 2.0], 1.0)
        b.wheel_speed[:] = w.tolist()
        b.output(k * T)
        pose = eq7(pose, w)
        assert b.pose == pytest.approx(pose.tolist(), abs=1e-12)   # pose at t, incl. w(t)
        V, phi_dot = R * (w[0] + w[1]) / 2, R * (w[0] - w[1]) / (2 * B)
        assert b.body_velocity == pytest.approx([V, phi_dot], abs=1e-12)
        b.update(k * T)


def test_encoder_to_odometry_tracks_a_circular_arc():
    """Constant wheel speeds: the mass centre moves on a circle; eq 7 error is O(T)."""
    w_r, w_l = 4.0, 3.0
    V, om = R * (w_r + w_l) / 2, R * (w_r - w_l) / (2 * B)
    enc = harness(Encoder, {"pulses_per_rev": 2000}, inputs={"wheel_angle": [0.0, 0.0]},
                  step=T, period=T)
    odo = odometry(pose0=[D, 0.0, 0.0])
    n = 3000
    for k in range(n):
        t = k * T
        enc.wheel_angle[:] = [w_r * t, w_l * t]
        enc.output(t)
        odo.wheel_speed[:] = enc.speed                 # the wire (ports are never rebound)
        odo.output(t)
        enc.update(t)
        odo.update(t)
    t = (n - 1) * T
    phi = om * t
    truth = [V / om * math.sin(phi) + D * math.cos(phi),
             V / om * (1 - math.cos(phi)) + D * math.sin(phi), phi]
    assert odo.pose == pytest.approx(truth, abs=3e-3)


def test_output_does_not_commit_and_bad_geometry():
    b = odometry()
    b.wheel_speed[:] = [1.0, 1.0]
    b.output(0.0)
    b.output(0.0)                                  # twice: still one increment
    assert b.pose[0] == pytest.approx(T * R)
    with pytest.raises(ParameterError, match="must be > 0"):
        odometry(b=0.0)
