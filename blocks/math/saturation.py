"""Saturation: clamp a signal between limits."""
from __future__ import annotations

from cosim.block import CONTINUOUS, INHERIT, Block, Param, Port
from cosim.errors import ParameterError

from .specialise import compile_function, literal, per_element
from .vectors import as_vector, fit


class Saturation(Block):
    """Clamp each element of a signal to [lower, upper].

    y_i = min(max(u_i, lower_i), upper_i); limits are numbers (for every element) or lists.
    """

    type_name = "saturation"
    inputs = (Port("u", size=INHERIT, doc="signal to limit"),)
    outputs = (Port("y", size=INHERIT, doc="the limited signal", like="u"),)
    params = (
        Param("lower", kind="any", default=-1.0, doc="lower limit: a number or a list"),
        Param("upper", kind="any", default=1.0, doc="upper limit: a number or a list"),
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
        self.output = self._specialised()

    def _specialised(self):
        env = {"u": self.u, "y": self.y, "LIMITS": self._limits}

        def element(i):
            if isinstance(i, str):
                return ["v = u[i]", "lo, hi = LIMITS[i]",
                        "y[i] = lo if v < lo else hi if v > hi else v"]
            lo, hi = (literal(x, env) for x in self._limits[i])
            return [f"v = u[{i}]", f"y[{i}] = {lo} if v < {lo} else {hi} if v > {hi} else v"]
        return compile_function("saturation_output", "t", per_element(len(self.y), element),
                                env, owner=self)

    def output(self, t: float) -> None:
        """Reference behaviour (replaced per instance in initialize)."""
        u = self.u
        if len(u) == 1:
            v = u[0]
            lo, hi = self._limits[0]
            self.y[0] = lo if v < lo else hi if v > hi else v
        else:
            y, i = self.y, 0
            for lo, hi in self._limits:
                v = u[i]
                y[i] = lo if v < lo else hi if v > hi else v
                i += 1
