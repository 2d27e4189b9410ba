"""Gain: scalar, elementwise or matrix."""
from __future__ import annotations

from cosim.block import CONTINUOUS, INHERIT, Block, Param, Port
from cosim.errors import ParameterError

from blocks.continuous.linear import product, sparse_rows

from .specialise import UNROLL, accumulate, compile_function, per_element, times
from .vectors import is_number, is_vector

_SCALAR, _ELEMENTWISE, _MATRIX = 0, 1, 2


class Gain(Block):
    """Multiply a signal by a scalar, a vector (elementwise) or a matrix.

    y = k u (scalar k), y_i = k_i u_i (vector k), y = K u (matrix K, given as rows).
    """

    type_name = "gain"
    inputs = (Port("u", size=INHERIT, doc="signal to scale"),)
    outputs = (Port("y", size=INHERIT, doc="k times u (size of u, or rows of K)"),)
    params = (Param("k", kind="any", default=1.0,
                    doc="a number, a list (elementwise) or a list of rows (matrix K in y = K u)"),)
    sample_time = CONTINUOUS

    def check(self) -> None:
        k = self.k
        if is_number(k):
            self._mode, self._k = _SCALAR, float(k)
        elif is_vector(k):
            self._mode, self._k = _ELEMENTWISE, tuple(float(v) for v in k)
        elif isinstance(k, (list, tuple)) and k and all(map(is_vector, k)):
            if any(len(r) != len(k[0]) for r in k):
                raise ParameterError("rows of the matrix differ in length", "k")
            self._mode = _MATRIX
            self._k = sparse_rows([[float(v) for v in r] for r in k])
            self._cols = len(k[0])
        else:
            raise ParameterError(
                f"expects a number, a list of numbers or a list of rows, got {k!r}", "k")

    def resolve_sizes(self, in_sizes: dict[str, int]) -> dict[str, int]:
        n = in_sizes["u"]
        if self._mode == _MATRIX:
            cols = self._cols
            if cols != n:
                raise ParameterError(
                    f"matrix has {cols} columns but input u has {n} elements", "k",
                    hint="K must have one column per element of u")
            return {"y": len(self._k)}
        if self._mode == _ELEMENTWISE and len(self._k) != n:
            raise ParameterError(
                f"has {len(self._k)} elements but input u has {n}", "k",
                hint="give a number, or one gain per element of u")
        return {"y": n}

    def initialize(self, ctx) -> None:
        self.output = self._specialised()

    def _specialised(self):
        mode, k = self._mode, self._k
        env = {"u": self.u, "y": self.y, "k": k, "product": product}
        if mode == _SCALAR:
            def element(i):
                return [f"y[{i}] = {times(k, f'u[{i}]', env)}"]
            lines = per_element(len(self.u), element)
        elif mode == _ELEMENTWISE:
            def element(i):
                if isinstance(i, str):
                    return ["y[i] = k[i] * u[i]"]
                return [f"y[{i}] = {times(k[i], f'u[{i}]', env)}"]
            lines = per_element(len(self.u), element)
        elif sum(map(len, k)) <= UNROLL * UNROLL:
            # like product(): 0.0 + c u_j over the non-zero entries, left to right; all
            # rows are computed before any is stored (y may be u, in a loop through K)
            lines = [f"a{r} = " + accumulate("0.0", ((c, f"u[{j}]") for j, c in row), env)
                     for r, row in enumerate(k)]
            lines += [f"y[{r}] = a{r}" for r in range(len(k))]
        else:
            lines = ["y[:] = product(k, u)"]
        return compile_function("gain_output", "t", lines, env, owner=self)

    def output(self, t: float) -> None:
        """Reference behaviour (replaced per instance in initialize)."""
        mode, k, u, y = self._mode, self._k, self.u, self.y
        if mode == _SCALAR:
            if len(u) == 1:
                y[0] = k * u[0]
            else:
                for i in range(len(u)):
                    y[i] = k * u[i]
        elif mode == _ELEMENTWISE:
            for i in range(len(u)):
                y[i] = k[i] * u[i]
        else:
            y[:] = product(k, u)
