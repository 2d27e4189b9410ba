"""Harmonic disturbance torques on the two wheels."""
from __future__ import annotations

import math

from cosim.block import CONTINUOUS, Block, Kernel, Param, Port, kernel_slot
from blocks.robot.params import WHEELS


class HarmonicTorque(Block):
    """Harmonic wheel disturbance: torque_i = amplitude_i sin(frequency_i t + phase_i).

    Defaults give the paper's second case [10000 sin(t), 10000 cos(t)] N m (Figure 7);
    phase [pi/2, pi/2] gives the Figure 8 case [10000 cos(t), 10000 sin(t + pi/2)].
    """

    type_name = "harmonic_torque"
    outputs = (Port("torque", size=2, unit="N m", doc="disturbance torques [right, left]",
                    elements=WHEELS),)
    params = (
        Param("amplitude", kind="vector", default=[10000.0, 10000.0], unit="N m",
              doc="amplitude per wheel", size=2),
        Param("frequency", kind="vector", default=[1.0, 1.0], unit="rad/s",
              doc="angular frequency per wheel", size=2),
        Param("phase", kind="vector", default=[0.0, math.pi / 2], unit="rad",
              doc="phase per wheel", size=2),
    )
    sample_time = CONTINUOUS

    def initialize(self, ctx) -> None:
        self.use_kernel((*self.amplitude, *self.frequency, *self.phase))
        self.output(0.0)

    output = kernel_slot   # the kernel's, from initialize


def harmonic_output(t, p, x, z, u, y):
    """Kernel: torque_i = a_i sin(w_i t + phi_i); p = [a_r, a_l, w_r, w_l, phi_r, phi_l]."""
    y[0][0] = p[0] * math.sin(p[2] * t + p[4])
    y[0][1] = p[1] * math.sin(p[3] * t + p[5])


HarmonicTorque.kernel = Kernel(output=harmonic_output)
