"""Constant source."""
from __future__ import annotations

from dataclasses import replace

from cosim.block import CONTINUOUS, Block, Kernel, Param, Port, jitable

from blocks.math.specialise import ElementMath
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
        self._math = ElementMath(value, self.y, [[{"v": v}] for v in self._value])
        # constant math: the compiled output writes y once, here, and then does nothing
        self.output = self._math.compile("constant_output", owner=self, once=True)
        self.use_kernel(self._value, interpreted=False)

    def output(self, t: float) -> None:
        """The definition, evaluated (replaced per instance in initialize by its compiled form)."""
        self._math.evaluate(t)


@jitable
def value(v):
    """The math of the constant, per element: y_i = value_i."""
    return v


def constant_output(t, p, x, z, u, y):
    """Kernel: y = value (p)."""
    for i in range(len(p)):
        y[0][i] = value(p[i])


Constant.kernel = Kernel(output=constant_output)
