"""Constant disturbance torques on the two wheels."""
from __future__ import annotations

from cosim.block import CONTINUOUS, Block, Kernel, Param, Port
from blocks.robot.params import WHEELS


class ConstantTorque(Block):
    """Constant wheel disturbance tau_d (the e_tau of eq 17): torque = value (the paper's first
    case: 0.1 N m each)."""

    type_name = "constant_torque"
    outputs = (Port("torque", size=2, unit="N m", doc="disturbance torques [right, left]",
                    elements=WHEELS),)
    params = (
        Param("value", kind="vector", default=[0.1, 0.1], unit="N m",
              doc="torque per wheel [right, left]", size=2),
    )
    sample_time = CONTINUOUS

    def initialize(self, ctx) -> None:
        self.use_kernel(self.value)
        self.output(0.0)

    def output(self, t: float) -> None:  # replaced by the kernel in initialize
        constant_output(t, self.value, self.x, (), (), (self.torque,))


def constant_output(t, p, x, z, u, y):
    """Kernel: torque = p (the value)."""
    y[0][0] = p[0]
    y[0][1] = p[1]


ConstantTorque.kernel = Kernel(output=constant_output)
