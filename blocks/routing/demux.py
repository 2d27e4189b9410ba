"""Demux: split a vector into parts."""
from __future__ import annotations

from dataclasses import replace

from cosim.block import CONTINUOUS, Block, Kernel, Param, Port, jitable
from cosim.errors import ParameterError

from blocks.math.specialise import ElementMath
from blocks.math.vectors import count_of


class Demux(Block):
    """Split a vector into consecutive parts.

    [y1, y2, ..., yn] = u, output yi having sizes[i-1] elements. One output per entry of
    sizes; shown for the default [1, 1].
    """

    type_name = "demux"
    inputs = (Port("u", size=2, doc="the vector to split (sum of sizes elements)"),)
    outputs = (Port("y1", size=1, doc="first part (sizes[0] elements)"),
               Port("y2", size=1, doc="second part (sizes[1] elements)"))
    params = (Param("sizes", kind="vector", default=[1, 1],
                    doc="size of each output, e.g. [3, 2]"),)
    sample_time = CONTINUOUS

    def check(self) -> None:
        self._sizes = count_of(self.sizes, "sizes")

    def port_specs(self):
        outs = tuple(Port(f"y{i}", size=n, doc=f"part {i}")
                     for i, n in enumerate(self._sizes, 1))
        return (replace(self.inputs[0], size=sum(self._sizes)),), outs

    def resolve_sizes(self, in_sizes: dict[str, int]) -> dict[str, int]:
        total = sum(self._sizes)
        if in_sizes["u"] != total:
            raise ParameterError(f"add up to {total} but input u has {in_sizes['u']} "
                                 "elements", "sizes")
        return {f"y{i}": n for i, n in enumerate(self._sizes, 1)}

    def initialize(self, ctx) -> None:
        targets = [(getattr(self, f"y{i}"), j) for i, n in enumerate(self._sizes, 1)
                   for j in range(n)]
        self._math = ElementMath(element, None, [[{"u": (self.u, k)}]
                                                 for k in range(len(targets))],
                                 targets=targets)
        self.output = self._math.compile("demux_output", owner=self)
        self.use_kernel(interpreted=False)

    def output(self, t: float) -> None:
        """The definition, evaluated (replaced per instance in initialize by its compiled form)."""
        self._math.evaluate(t)


@jitable
def element(u):
    """The math of the demux, per output element: the input element it takes."""
    return u


def demux_output(t, p, x, z, u, y):
    """Kernel: [y1, y2, ...] = u."""
    k = 0
    for i in range(len(y)):
        part = y[i]
        for j in range(len(part)):
            part[j] = element(u[0][k])
            k += 1


Demux.kernel = Kernel(output=demux_output)
