"""Saturation: clamp a signal between limits."""
from __future__ import annotations

from cosim.block import CONTINUOUS, INHERIT, Block, Kernel, Param, Port, jitable
from cosim.errors import ParameterError

from .specialise import ElementMath
from .vectors import as_vector, fit


class Saturation(Block):
    """Clamp each element of a signal to [lower, upper].

    y_i = min(max(u_i, lower_i), upper_i); limits are numbers (for every element) or lists.
    """

    type_name = "saturation"
    inputs = (Port("u", size=INHERIT, doc="signal to limit"),)
    outputs = (Port("y", size=INHERIT, doc="the limited signal", like="u"),)
    params = (
        Param("lower", kind="any", default=-1.0, finite=False,
              doc="lower limit: a number or a list (-.inf: none)"),
        Param("upper", kind="any", default=1.0, finite=False,
              doc="upper limit: a number or a list (.inf: none)"),
    )
    sample_time = CONTINUOUS

    def check(self) -> None:
        lower = as_vector(self.lower, "lower")
        upper = as_vector(self.upper, "upper")
        n = max(len(lower), len(upper))
        lower, upper = fit(lower, n, "lower"), fit(upper, n, "upper")
        for i, (lo, hi) in enumerate(zip(lower, upper)):
            if lo > hi:
                raise ParameterError(f"lower limit {lo:g} exceeds upper limit {hi:g}"
                                     + (f" (element {i})" if n > 1 else ""), "lower")
        self._lower, self._upper = lower, upper

    def resolve_sizes(self, in_sizes: dict[str, int]) -> dict[str, int]:
        n = in_sizes["u"]
        self._limits = tuple(zip(fit(self._lower, n, "lower"), fit(self._upper, n, "upper")))
        return {"y": n}

    def initialize(self, ctx) -> None:
        rows = [[{"u": (self.u, i), "lower": lo, "upper": hi}]
                for i, (lo, hi) in enumerate(self._limits)]
        self._math = ElementMath(clamp, self.y, rows)
        self.output = self._math.compile("saturation_output", owner=self)
        self.use_kernel([lo for lo, _ in self._limits] + [hi for _, hi in self._limits],
                        interpreted=False)

    def output(self, t: float) -> None:
        """The definition, evaluated (replaced per instance in initialize by its compiled form)."""
        self._math.evaluate(t)


@jitable
def clamp(u, lower, upper):
    """The math of the saturation, per element: min(max(u, lower), upper) (NaN passes)."""
    return lower if u < lower else upper if u > upper else u


def saturation_output(t, p, x, z, u, y):
    """Kernel: p = [lower_1..n, upper_1..n]."""
    out, v = y[0], u[0]
    n = len(out)
    for i in range(n):
        out[i] = clamp(v[i], p[i], p[n + i])


Saturation.kernel = Kernel(output=saturation_output)
