"""Constant disturbance torques on the two wheels."""
from __future__ import annotations

from cosim.block import CONTINUOUS, Block, Param, Port
from blocks.robot.params import WHEELS


class ConstantTorque(Block):
    """Constant wheel disturbance: torque = value (the paper's first case: 0.1 N m each)."""

    type_name = "constant_torque"
    outputs = (Port("torque", size=2, unit="N m", doc="disturbance torques [right, left]",
                    elements=WHEELS),)
    params = (
        Param("value", kind="vector", default=[0.1, 0.1], unit="N m",
              doc="torque per wheel [right, left]", size=2),
    )
    sample_time = CONTINUOUS

    def initialize(self, ctx) -> None:
        self.torque[:] = self.value

    def output(self, t: float) -> None:
        self.torque[0], self.torque[1] = self.value
