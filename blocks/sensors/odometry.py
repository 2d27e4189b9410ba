"""Odometry: dead-reckoned pose from measured wheel speeds (eq 7)."""
from __future__ import annotations

import math

from cosim.block import BASE, Block, Port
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
        self._T = ctx.period
        self._half_r = self.r / 2.0
        self._r_2b = self.r / (2.0 * self.b)
        self._pose = list(self.pose0)
        self.pose[:] = self._pose
        self.body_velocity[:] = [0.0, 0.0]

    def _advance(self) -> tuple[float, float, float, float, float]:
        w_r, w_l = self.wheel_speed
        v = self._half_r * (w_r + w_l)
        phi_dot = self._r_2b * (w_r - w_l)
        x, y, phi = self._pose
        c, s, T, d = math.cos(phi), math.sin(phi), self._T, self.d
        return (x + T * (v * c - d * phi_dot * s), y + T * (v * s + d * phi_dot * c),
                phi + T * phi_dot, v, phi_dot)

    def output(self, t: float) -> None:
        x, y, phi, v, phi_dot = self._advance()
        self.pose[0] = x
        self.pose[1] = y
        self.pose[2] = phi
        self.body_velocity[0] = v
        self.body_velocity[1] = phi_dot

    def update(self, t: float) -> None:
        self._pose[:] = self._advance()[:3]
