"""Demux: split a vector into parts."""
from __future__ import annotations

from dataclasses import replace

from cosim.block import CONTINUOUS, Block, Param, Port
from cosim.errors import ParameterError

from blocks.math.specialise import UNROLL, compile_function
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
        parts, start = [], 0
        for i, n in enumerate(self._sizes, 1):
            parts.append((start, start + n, getattr(self, f"y{i}")))
            start += n
        self._parts = tuple(parts)
        self.output = self._specialised()

    def _specialised(self):
        env = {"u": self.u}
        lines = []
        for i, (start, stop, y) in enumerate(self._parts, 1):
            env[f"y{i}"] = y
            if stop - start <= UNROLL:  # element stores beat a slice copy
                lines += [f"y{i}[{j}] = u[{start + j}]" for j in range(stop - start)]
            else:
                lines.append(f"y{i}[:] = u[{start}:{stop}]")
        return compile_function("demux_output", "t", lines, env, owner=self)

    def output(self, t: float) -> None:
        """Reference behaviour (replaced per instance in initialize)."""
        u = self.u
        for start, stop, y in self._parts:
            y[:] = u[start:stop]
