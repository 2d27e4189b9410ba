"""Kinematic differential-drive robot: wheel speeds in, pose out (eq 2-7)."""
from __future__ import annotations

import math

from cosim.block import CONTINUOUS, Block, Kernel, Port, jitable, kernel_slot
from cosim.errors import ParameterError

from .diff_drive import motion_outputs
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
        self.x[:] = list(self.pose0) + [0.0, 0.0]
        self.use_kernel([0.5 * self.r, self.b, self.d])   # p: r/2, b, d
        self.output(0.0)

    output = kernel_slot   # the kernel's, from initialize


@jitable
def rates(p, x, u):
    """x_dot, y_dot, phi_dot (eq 6 for the point d ahead) and V (eq 3), phi_dot (eq 4)."""
    wr, wl = u[0][0], u[0][1]
    v = p[0] * (wr + wl)
    w = p[0] * (wr - wl) / p[1]
    c, s = math.cos(x[2]), math.sin(x[2])
    d = p[2]
    return v * c - d * w * s, v * s + d * w * c, w, v


def kinematic_output(t, p, x, z, u, y):
    """Kernel: pose and wheel angles from the state, velocities from eq 3-6."""
    xd, yd, w, v = rates(p, x, u)
    motion_outputs(x, xd, yd, w, v, y[0], y[1], y[2], y[3])


def kinematic_derivatives(t, p, x, z, u, dx):
    """Kernel: d/dt [x, y, phi, theta_r, theta_l] = [eq 6, wheel speeds]."""
    xd, yd, w, v = rates(p, x, u)
    dx[0] = xd
    dx[1] = yd
    dx[2] = w
    dx[3] = u[0][0]
    dx[4] = u[0][1]


DiffDriveKinematic.kernel = Kernel(output=kinematic_output, derivatives=kinematic_derivatives)
