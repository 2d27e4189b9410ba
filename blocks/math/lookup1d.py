"""One-dimensional lookup table with linear interpolation."""
from __future__ import annotations

from bisect import bisect_right

from cosim.block import CONTINUOUS, INHERIT, Block, Param, Port
from cosim.errors import ParameterError


class Lookup1D(Block):
    """Piecewise-linear interpolation in a table, applied to each element of the input.

    y = values[j] + (u - breakpoints[j]) * (values[j+1] - values[j])
        / (breakpoints[j+1] - breakpoints[j]),  breakpoints[j] <= u < breakpoints[j+1];
    outside the table: the end values (clip) or the end segments extended (linear).
    """

    type_name = "lookup1d"
    inputs = (Port("u", size=INHERIT, doc="where to look up"),)
    outputs = (Port("y", size=INHERIT, doc="the interpolated values", like="u"),)
    params = (
        Param("breakpoints", kind="vector", doc="input values of the table, strictly increasing"),
        Param("values", kind="vector", doc="output values at the breakpoints"),
        Param("extrapolation", kind="choice", default="clip", choices=("clip", "linear"),
              doc="outside the table: clip (hold the end values) or linear (extend the end "
                  "segments)"),
    )
    sample_time = CONTINUOUS

    def check(self) -> None:
        bp, vals = self.breakpoints, self.values
        if len(bp) < 2:
            raise ParameterError(f"needs at least 2 points, got {len(bp)}", "breakpoints")
        if len(vals) != len(bp):
            raise ParameterError(f"has {len(vals)} values for {len(bp)} breakpoints",
                                 "values", hint="give one value per breakpoint")
        for i in range(1, len(bp)):
            if not bp[i] > bp[i - 1]:
                raise ParameterError(
                    f"must be strictly increasing, but element {i} ({bp[i]:g}) follows "
                    f"{bp[i - 1]:g}", "breakpoints")

    def initialize(self, ctx) -> None:
        bp, vals = self.breakpoints, self.values
        self._bp = tuple(bp)
        # segment j: (x_j, y_j, slope_j), for u in [x_j, x_j+1)
        self._segments = tuple(
            (bp[j], vals[j], (vals[j + 1] - vals[j]) / (bp[j + 1] - bp[j]))
            for j in range(len(bp) - 1))
        self._clip = self.extrapolation == "clip"
        self._ends = (bp[0], vals[0], bp[-1], vals[-1])
        self._last = len(bp) - 2

    def output(self, t: float) -> None:
        """y_i = the piecewise-linear table at u_i."""
        u = self.u
        if len(u) == 1:
            self.y[0] = self._lookup(u[0])
        else:
            y, lookup = self.y, self._lookup
            for i in range(len(u)):
                y[i] = lookup(u[i])

    def _lookup(self, v: float) -> float:
        if self._clip:
            x0, y0, x1, y1 = self._ends
            if v <= x0:
                return y0
            if v >= x1:
                return y1
        j = bisect_right(self._bp, v) - 1
        if j < 0:
            j = 0
        elif j > self._last:
            j = self._last
        x, y, k = self._segments[j]
        return y + k * (v - x)
