"""Kinematic differential-drive robot: wheel speeds in, pose out (eq 2-7)."""
from __future__ import annotations

import math

from cosim.block import CONTINUOUS, Block, Port
from cosim.errors import ParameterError

from .params import (
    BODY_VELOCITY, BODY_VELOCITY_UNITS, HALF_AXLE, OFFSET, POSE, POSE0, POSE_UNITS,
    VELOCITY_UNITS, WHEELS, WHEEL_RADIUS)


class DiffDriveKinematic(Block):
    """Purely kinematic differential-drive robot: integrates eq 6 for given wheel speeds.

    V = r (wr + wl)/2 (eq 3), phi_dot = r (wr - wl)/(2b) (eq 4),
    [x_dot, y_dot, phi_dot] = J(phi) [wr, wl] (eq 5, 6) for the point (x, y) a distance d
    ahead of the axle. Eq 7 is the forward-Euler step of eq 6; here the engine's solver
    integrates it. States: x, y, phi, theta_r, theta_l.
    """

    type_name = "diff_drive_kinematic"
    inputs = (Port("wheel_speed", size=2, unit="rad/s", doc="wheel speeds [right, left]",
                   elements=WHEELS),)
    outputs = (
        Port("pose", size=3, unit=POSE_UNITS, doc="x [m], y [m], phi [rad]", elements=POSE),
        Port("velocity", size=3, unit=VELOCITY_UNITS,
             doc="x_dot [m/s], y_dot [m/s], phi_dot [rad/s]", elements=POSE),
        Port("body_velocity", size=2, unit=BODY_VELOCITY_UNITS,
             doc="V [m/s], phi_dot [rad/s]", elements=BODY_VELOCITY),
        Port("wheel_angle", size=2, unit="rad", doc="theta [right, left]", elements=WHEELS),
    )
    params = (
        WHEEL_RADIUS,
        HALF_AXLE,
        OFFSET,
        POSE0,
    )
    sample_time = CONTINUOUS
    n_states = 5

    def check(self) -> None:
        for name in ("r", "b"):
            if not getattr(self, name) > 0.0:
                raise ParameterError(f"must be > 0, got {getattr(self, name):g}", name)
        if self.d < 0.0:
            raise ParameterError(f"must be >= 0, got {self.d:g}", "d")

    def initialize(self, ctx) -> None:
        self._half_r = 0.5 * self.r
        self.x[:] = list(self.pose0) + [0.0, 0.0]
        self.output(0.0)

    def _rates(self) -> tuple[float, float, float, float, float]:
        wr, wl = self.wheel_speed
        v = self._half_r * (wr + wl)
        w = self._half_r * (wr - wl) / self.b
        phi = self.x[2]
        c, s = math.cos(phi), math.sin(phi)
        d = self.d
        return v * c - d * w * s, v * s + d * w * c, w, v, w

    def output(self, t: float) -> None:
        xd, yd, w, v, _ = self._rates()
        x = self.x
        self.pose[:] = x[0:3]
        self.velocity[0] = xd
        self.velocity[1] = yd
        self.velocity[2] = w
        self.body_velocity[0] = v
        self.body_velocity[1] = w
        self.wheel_angle[0] = x[3]
        self.wheel_angle[1] = x[4]

    def derivatives(self, t: float):
        xd, yd, w, _, _ = self._rates()
        return (xd, yd, w, self.wheel_speed[0], self.wheel_speed[1])
