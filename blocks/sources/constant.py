"""Constant source."""
from __future__ import annotations

from dataclasses import replace

from cosim.block import CONTINUOUS, Block, Param, Port

from blocks.math.specialise import compile_function
from blocks.math.vectors import as_vector


class Constant(Block):
    """A constant signal.

    y = value (a scalar gives a 1-element signal, a list one element per entry).
    """

    type_name = "constant"
    outputs = (Port("y", size="value", doc="the constant value"),)
    params = (Param("value", kind="any", default=1.0,
                    doc="the value: a number or a list of numbers"),)
    sample_time = CONTINUOUS

    def check(self) -> None:
        self._value = as_vector(self.value, "value")

    def port_specs(self):
        return (), (replace(self.outputs[0], size=len(self._value)),)

    def initialize(self, ctx) -> None:
        self.y[:] = self._value
        # y never changes: written once here, the per-step output does nothing
        self.output = compile_function("constant_output", "t", [], {}, owner=self)

    def output(self, t: float) -> None:
        """Reference behaviour (replaced per instance in initialize)."""
        self.y[:] = self._value
