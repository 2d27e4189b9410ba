"""Gain: scalar, elementwise or matrix."""
from __future__ import annotations

from cosim.block import CONTINUOUS, INHERIT, Block, Kernel, Param, Port, jitable
from cosim.errors import ParameterError

from blocks.continuous.linear import sparse_rows

from .specialise import ElementMath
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
        mode, k, u = self._mode, self._k, self.u
        if mode == _MATRIX:  # y_r = 0.0 + K_r1 u_1 + ... over the non-zero entries
            rows = [[{"k": c, "u": (u, j)} for j, c in row] for row in k]
            self._math = ElementMath(scale, self.y, rows, start=0.0)
        else:
            ks = (k,) * len(u) if mode == _SCALAR else k
            self._math = ElementMath(scale, self.y, [[{"k": ks[i], "u": (u, i)}]
                                                     for i in range(len(u))])
        self.output = self._math.compile("gain_output", owner=self)
        if mode == _MATRIX:
            dense = [0.0] * (len(k) * self._cols)
            for r, row in enumerate(k):
                for j, c in row:
                    dense[r * self._cols + j] = c
            p = [float(mode), float(self._cols)] + dense
        else:
            p = [float(mode), float(len(u))] + ([k] if mode == _SCALAR else list(k))
        self.use_kernel(p, interpreted=False)

    def output(self, t: float) -> None:
        """The definition, evaluated (replaced per instance in initialize by its compiled form)."""
        self._math.evaluate(t)


@jitable
def scale(k, u):
    """The math of the gain, per term: k u."""
    return k * u


def gain_output(t, p, x, z, u, y):
    """Kernel: p = [mode (0 scalar, 1 elementwise, 2 matrix), columns, k or K row by row];
    a matrix row sums its non-zero terms from 0.0, as the interpreted form does."""
    out, v = y[0], u[0]
    mode = p[0]
    if mode == 0.0:
        for i in range(len(out)):
            out[i] = scale(p[2], v[i])
    elif mode == 1.0:
        for i in range(len(out)):
            out[i] = scale(p[2 + i], v[i])
    else:
        cols = int(p[1])
        for r in range(len(out)):
            acc = 0.0
            for j in range(cols):
                c = p[2 + r * cols + j]
                if c != 0.0:
                    acc = acc + scale(c, v[j])
            out[r] = acc


Gain.kernel = Kernel(output=gain_output)
