"""Mux: concatenate signals into one vector."""
from __future__ import annotations

from dataclasses import replace

from cosim.block import CONTINUOUS, Block, Kernel, Param, Port, jitable
from cosim.errors import ParameterError

from blocks.math.specialise import ElementMath
from blocks.math.vectors import count_of


class Mux(Block):
    """Concatenate several signals into one vector.

    y = [u1, u2, ..., un], input ui having sizes[i-1] elements. One input per entry of
    sizes; shown for the default [1, 1].
    """

    type_name = "mux"
    inputs = (Port("u1", size=1, doc="first part (sizes[0] elements)"),
              Port("u2", size=1, doc="second part (sizes[1] elements)"))
    outputs = (Port("y", size=2, doc="the concatenation (sum of sizes elements)"),)
    params = (Param("sizes", kind="vector", default=[1, 1],
                    doc="size of each input, e.g. [3, 2]"),)
    sample_time = CONTINUOUS

    def check(self) -> None:
        self._sizes = count_of(self.sizes, "sizes")

    def port_specs(self):
        ins = tuple(Port(f"u{i}", size=n, doc=f"part {i}")
                    for i, n in enumerate(self._sizes, 1))
        return ins, (replace(self.outputs[0], size=sum(self._sizes)),)

    def resolve_sizes(self, in_sizes: dict[str, int]) -> dict[str, int]:
        for i, n in enumerate(self._sizes, 1):
            if in_sizes[f"u{i}"] != n:
                raise ParameterError(f"says u{i} has {n} elements but it has "
                                     f"{in_sizes[f'u{i}']}", "sizes")
        return {"y": sum(self._sizes)}

    def initialize(self, ctx) -> None:
        parts = [(getattr(self, f"u{i}"), j) for i, n in enumerate(self._sizes, 1)
                 for j in range(n)]
        self._math = ElementMath(element, self.y, [[{"u": part}] for part in parts])
        self.output = self._math.compile("mux_output", owner=self)
        self.use_kernel(interpreted=False)

    def output(self, t: float) -> None:
        """The definition, evaluated (replaced per instance in initialize by its compiled form)."""
        self._math.evaluate(t)


@jitable
def element(u):
    """The math of the mux, per output element: the input element it comes from."""
    return u


def mux_output(t, p, x, z, u, y):
    """Kernel: y = [u1, u2, ...]."""
    k = 0
    for i in range(len(u)):
        part = u[i]
        for j in range(len(part)):
            y[0][k] = element(part[j])
            k += 1


Mux.kernel = Kernel(output=mux_output)
