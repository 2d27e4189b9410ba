"""One-dimensional lookup table with linear interpolation."""
from __future__ import annotations

from cosim.block import CONTINUOUS, INHERIT, Block, Kernel, Param, Port, jitable, kernel_slot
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
        # p: [clip, n points, breakpoints, values, then slope_j of segment j]
        slopes = [(vals[j + 1] - vals[j]) / (bp[j + 1] - bp[j]) for j in range(len(bp) - 1)]
        self.use_kernel([float(self.extrapolation == "clip"), float(len(bp)), *bp, *vals,
                         *slopes])

    output = kernel_slot   # the kernel's, from initialize


@jitable
def lookup(p, v):
    """The table at v: segment j (x_j <= v < x_j+1, the end segments beyond) as
    y_j + slope_j (v - x_j); with clip, the end values outside the table."""
    n = int(p[1])
    xs, ys, ks = 2, 2 + n, 2 + 2 * n
    if p[0] == 1.0:
        if v <= p[xs]:
            return p[ys]
        if v >= p[xs + n - 1]:
            return p[ys + n - 1]
    lo, hi = 0, n - 1                     # bisect_right(x, v) - 1, kept in [0, n - 2]
    while lo < hi:
        mid = (lo + hi) // 2
        if v < p[xs + mid]:
            hi = mid
        else:
            lo = mid + 1
    j = lo - 1
    if j < 0:
        j = 0
    elif j > n - 2:
        j = n - 2
    return p[ys + j] + p[ks + j] * (v - p[xs + j])


def lookup_output(t, p, x, z, u, y):
    """Kernel: y_i = the piecewise-linear table at u_i."""
    v, out = u[0], y[0]
    for i in range(len(v)):
        out[i] = lookup(p, v[i])


Lookup1D.kernel = Kernel(output=lookup_output)
