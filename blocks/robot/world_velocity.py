"""World-frame velocity of a differential-drive robot from its body velocities (eq 5)."""
from __future__ import annotations

import math
from dataclasses import replace

from cosim.block import CONTINUOUS, Block, Kernel, Port, kernel_slot

from .params import BODY_VELOCITY, BODY_VELOCITY_UNITS, OFFSET, POSE, POSE_UNITS, VELOCITY_UNITS


class WorldVelocity(Block):
    """World-frame velocity [x_dot, y_dot, phi_dot] of the point at offset d (eq 5).

    x_dot = V cos(phi) - d phi_dot sin(phi), y_dot = V sin(phi) + d phi_dot cos(phi),
    phi_dot = phi_dot: turns measured body velocities (e.g. odometry's [V, phi_dot]) and a
    heading (e.g. the Kalman filter's) into the velocity input of the RAC block.
    """

    type_name = "world_velocity"
    inputs = (Port("body_velocity", size=2, unit=BODY_VELOCITY_UNITS,
                   doc="V [m/s], phi_dot [rad/s]",
                   elements=BODY_VELOCITY),
              Port("pose", size=3, unit=POSE_UNITS,
                   doc="x, y, phi (only phi is used)", elements=POSE))
    outputs = (Port("velocity", size=3, unit=VELOCITY_UNITS,
                    doc="x_dot, y_dot, phi_dot", elements=POSE),)
    params = (replace(OFFSET, low=0.0),)
    sample_time = CONTINUOUS

    def initialize(self, ctx) -> None:
        self.use_kernel([self.d])

    output = kernel_slot   # the kernel's, from initialize


def world_velocity_output(t, p, x, z, u, y):
    """Kernel of eq 6: [x_dot, y_dot, phi_dot] from [V, phi_dot] and phi; p = [d]."""
    v, w = u[0][0], u[0][1]
    phi = u[1][2]
    c, s = math.cos(phi), math.sin(phi)
    dw = p[0] * w
    out = y[0]
    out[0] = v * c - dw * s
    out[1] = v * s + dw * c
    out[2] = w


WorldVelocity.kernel = Kernel(output=world_velocity_output)
