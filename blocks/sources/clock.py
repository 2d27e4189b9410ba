"""Clock source."""
from __future__ import annotations

from cosim.block import CONTINUOUS, Block, Kernel, Port, jitable

from blocks.math.specialise import TIME, ElementMath


class Clock(Block):
    """The simulation time as a signal.

    y = t
    """

    type_name = "clock"
    outputs = (Port("y", size=1, unit="s", doc="the current simulation time"),)
    sample_time = CONTINUOUS

    def initialize(self, ctx) -> None:
        self._math = ElementMath(now, self.y, [[{"t": TIME}]])
        self.output = self._math.compile("clock_output", owner=self)
        self.use_kernel(interpreted=False)
        self.output(0.0)

    def output(self, t: float) -> None:
        """The definition, evaluated (replaced per instance in initialize by its compiled form)."""
        self._math.evaluate(t)


@jitable
def now(t):
    """The math of the clock: y = t."""
    return t


def clock_output(t, p, x, z, u, y):
    """Kernel: y = t."""
    y[0][0] = now(t)


Clock.kernel = Kernel(output=clock_output)
