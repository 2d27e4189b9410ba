"""Clock source."""
from __future__ import annotations

from cosim.block import CONTINUOUS, Block, Port


class Clock(Block):
    """The simulation time as a signal.

    y = t
    """

    type_name = "clock"
    outputs = (Port("y", size=1, unit="s", doc="the current simulation time"),)
    sample_time = CONTINUOUS

    def initialize(self, ctx) -> None:
        self.y[0] = 0.0

    def output(self, t: float) -> None:
        # not specialised: a closure doing y[0] = t measured no faster than this bound method
        self.y[0] = t
