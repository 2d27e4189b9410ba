"""Odometry: dead-reckoned pose from measured wheel speeds (eq 7)."""
from __future__ import annotations

import math

from cosim.block import BASE, Block, Kernel, Port, jitable, kernel_slot
from cosim.errors import ParameterError

from blocks.robot.params import (
    BODY_VELOCITY, BODY_VELOCITY_UNITS, HALF_AXLE, OFFSET, POSE, POSE0, POSE_UNITS, WHEELS,
    WHEEL_RADIUS)


class Odometry(Block):
    """Dead reckoning of the pose from the measured wheel speeds (encoder.speed).

    eq 3-4: V = r (w_r + w_l)/2, phi_dot = r (w_r - w_l)/(2b); eq 7 (explicit Euler with
    the previous heading): x_n = x_{n-1} + T (V cos(phi) - d phi_dot sin(phi)),
    y_n = y_{n-1} + T (V sin(phi) + d phi_dot cos(phi)), phi_n = phi_{n-1} + T phi_dot,
    phi = phi_{n-1}. The increment of sample t uses the speeds at t (the encoder's mean
    speed over (t - T, t]), so pose(t) is the pose at t; update(t) commits it. phi is not
    wrapped. No noise of its own: the errors come from the encoders and from r, b, d
    differing from the plant's (the systematic errors of dead reckoning).
    """

    type_name = "odometry"
    inputs = (Port("wheel_speed", size=2, unit="rad/s", doc="measured wheel speeds [right, left]",
                   elements=WHEELS),)
    outputs = (
        Port("pose", size=3, unit=POSE_UNITS,
             doc="dead-reckoned x [m], y [m], phi [rad]", elements=POSE),
        Port("body_velocity", size=2, unit=BODY_VELOCITY_UNITS,
             doc="V [m/s], phi_dot [rad/s] (the Kalman filter's input u)",
             elements=BODY_VELOCITY),
    )
    params = (
        WHEEL_RADIUS,
        HALF_AXLE,
        OFFSET,
        POSE0,
    )
    sample_time = BASE

    def check(self) -> None:
        for name in ("r", "b"):
            if not getattr(self, name) > 0.0:
                raise ParameterError(f"must be > 0, got {getattr(self, name):g}", name)

    def initialize(self, ctx) -> None:
        self.pose[:] = self.pose0
        self.body_velocity[:] = [0.0, 0.0]
        self.use_kernel([ctx.period, self.r / 2.0, self.r / (2.0 * self.b), self.d],
                        self.pose0)   # z: the pose committed so far

    output = update = kernel_slot   # the kernel's, from initialize


@jitable
def advance(p, z, w_r, w_l):
    """eq 3-4 and 7: the pose after one period, V and phi_dot; p = [T, r/2, r/(2b), d]."""
    v = p[1] * (w_r + w_l)
    phi_dot = p[2] * (w_r - w_l)
    x, y, phi = z[0], z[1], z[2]
    c, s, T, d = math.cos(phi), math.sin(phi), p[0], p[3]
    return (x + T * (v * c - d * phi_dot * s), y + T * (v * s + d * phi_dot * c),
            phi + T * phi_dot, v, phi_dot)


def odometry_output(t, p, x, z, u, y):
    """Kernel: pose(t) and the body velocity from the speeds at t."""
    px, py, phi, v, phi_dot = advance(p, z, u[0][0], u[0][1])
    pose, body = y[0], y[1]
    pose[0] = px
    pose[1] = py
    pose[2] = phi
    body[0] = v
    body[1] = phi_dot


def odometry_update(t, p, x, z, u, y):
    """Kernel: commit pose(t)."""
    px, py, phi, v, phi_dot = advance(p, z, u[0][0], u[0][1])
    z[0] = px
    z[1] = py
    z[2] = phi


Odometry.kernel = Kernel(output=odometry_output, update=odometry_update)
