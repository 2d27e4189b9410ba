"""Helpers shared by the linear blocks (state space and transfer functions, s and z).

Checks of (A, B, C, D) and of transfer-function coefficients, the realisation of a
transfer function (scipy.signal.tf2ss) and the kernels: the per-step matrix rows in plain
floats over the non-zero entries only, which beats numpy for the few states these blocks
have (the same functions interpreted and compiled).
"""
from __future__ import annotations

from dataclasses import replace

from cosim.block import INHERIT, Param, Port, jitable
from cosim.errors import ParameterError

STATE_SPACE_PORTS_AND_PARAMS = (
    (Port("u", size=INHERIT, doc="input vector (one element per column of B)"),),
    (Port("y", size=INHERIT, doc="output vector (one element per row of C)"),),
    (Param("A", kind="matrix", doc="state matrix, n x n (list of rows)"),
     Param("B", kind="matrix", doc="input matrix, n x m"),
     Param("C", kind="matrix", doc="output matrix, p x n"),
     Param("D", kind="matrix", default=[], doc="feedthrough matrix, p x m ([] for zeros)"),
     Param("x0", kind="vector", default=[], doc="initial state, n values ([] for zeros)")),
)
"""(inputs, outputs, params) of the s- and z-domain state-space blocks: one declaration."""


def check_state_space(A, B, C, D) -> tuple[int, list[list[float]]]:
    """Check the shapes; return (n states, D filled with zeros if empty)."""
    n = len(A)
    if n == 0:
        raise ParameterError("must have at least one row", "A",
                             hint="a system without states is a gain block")
    if any(len(row) != n for row in A):
        raise ParameterError(f"must be square, got {n} rows of {len(A[0])}", "A")
    if len(B) != n or not B[0]:
        raise ParameterError(f"must have {n} rows (one per state) and at least one column",
                             "B")
    m = len(B[0])
    if not C or len(C[0]) != n:
        raise ParameterError(f"must have {n} columns (one per state)", "C")
    p = len(C)
    if not D:
        D = [[0.0] * m for _ in range(p)]
    elif len(D) != p or len(D[0]) != m:
        raise ParameterError(f"must be {p} x {m} (outputs x inputs), got "
                             f"{len(D)} x {len(D[0])}", "D")
    return n, D


def check_vector_length(x0: list[float], n: int, name: str) -> list[float]:
    """An initial state: ``[]`` means zeros, else exactly ``n`` values."""
    if not x0:
        return [0.0] * n
    if len(x0) != n:
        raise ParameterError(f"must have {n} values (one per state), got {len(x0)}", name)
    return list(x0)


def any_nonzero(M) -> bool:
    return any(v != 0.0 for row in M for v in row)


def normalise_tf(num: list[float], den: list[float]) -> tuple[list[float], list[float]]:
    """Strip leading zeros; require a non-zero, proper transfer function."""
    den = _strip(den)
    if not den:
        raise ParameterError("must have a non-zero coefficient", "den")
    num = _strip(num) or [0.0]
    if len(num) > len(den):
        raise ParameterError(
            f"numerator degree {len(num) - 1} exceeds denominator degree {len(den) - 1}: "
            "the transfer function is improper", "num",
            hint="a realisable transfer function needs degree(num) <= degree(den)")
    return num, den


def is_biproper(num: list[float], den: list[float]) -> bool:
    """Degree(num) == degree(den) for normalised coefficients: direct feedthrough."""
    return len(num) == len(den) and num[0] != 0.0


def realise(num: list[float], den: list[float]):
    """Controllable canonical (A, B, C, D) of a SISO transfer function, as nested lists."""
    if len(den) == 1:  # a pure gain: no states
        return [], [], [[]], [[num[0] / den[0]]]
    from scipy.signal import tf2ss
    A, B, C, D = tf2ss(num, den)
    return A.tolist(), B.tolist(), C.tolist(), D.tolist()


def sparse_rows(M) -> tuple:
    """The rows of M as tuples of (column, coefficient) of its non-zero entries."""
    return tuple(tuple((j, c) for j, c in enumerate(row) if c != 0.0) for row in M)


def dense_params(A, B, C, D) -> list[float]:
    """The kernel parameters of (A, B, C, D): [n, m, p, [A|B] row by row, [C|D] row by row]."""
    n, m, p = len(A), len(D[0]), len(D)
    ab = [float(v) for a, b in zip(A, B) for v in list(a) + list(b)]
    cd = [float(v) for c, d in zip(C, D) for v in list(c) + list(d)]
    return [float(n), float(m), float(p)] + ab + cd


@jitable
def affine_row(p, o, w, n, s, v, r):
    """Row r of the matrix at p[o:] (w = n + m columns) times [s[0:n]; v], over its
    non-zero entries, summed from 0.0."""
    acc = 0.0
    for j in range(w):
        c = p[o + r * w + j]
        if c != 0.0:
            acc += c * (s[j] if j < n else v[j - n])
    return acc


@jitable
def output_rows(p, s, v, out):
    """out = [C|D] [s; v], s the state (continuous x, or discrete z[0:n])."""
    n, m, q = int(p[0]), int(p[1]), int(p[2])
    for r in range(q):
        out[r] = affine_row(p, 3 + n * (n + m), n + m, n, s, v, r)


def linear_output(t, p, x, z, u, y):
    """Kernel: y = [C|D] [x; u]."""
    output_rows(p, x, u[0], y[0])


def linear_derivatives(t, p, x, z, u, dx):
    """Kernel: dx = [A|B] [x; u]."""
    n, m = int(p[0]), int(p[1])
    for r in range(n):
        dx[r] = affine_row(p, 3, n + m, n, x, u[0], r)


def discrete_output(t, p, x, z, u, y):
    """Kernel: y[k] = [C|D] [x[k]; u[k]], the state x[k] in z[0:n]."""
    output_rows(p, z, u[0], y[0])


def discrete_update(t, p, x, z, u, y):
    """Kernel: x[k+1] = [A|B] [x[k]; u[k]], computed into z[n:2n], then copied."""
    n, m = int(p[0]), int(p[1])
    for r in range(n):
        z[n + r] = affine_row(p, 3, n + m, n, z, u[0], r)
    for r in range(n):
        z[r] = z[n + r]


def _strip(coeffs: list[float]) -> list[float]:
    i = 0
    while i < len(coeffs) and coeffs[i] == 0.0:
        i += 1
    return list(coeffs[i:])


class LinearSystem:
    """Mixin of the state-space blocks (continuous and discrete): ports and per-step form.

    The block sets ``_n, _m, _p, _feedthrough`` in ``check`` and calls ``_set_system``
    once the matrices are known (in ``check`` or, for transfer functions, ``initialize``).
    """

    def _set_system(self, A, B, C, D) -> None:
        """Store the system as the kernel's parameters (``dense_params``) and its sizes."""
        self._dense = dense_params(A, B, C, D)
        self._n, self._m, self._p = len(A), len(D[0]), len(D)
        self._feedthrough = any_nonzero(D)

    def port_specs(self):
        u = replace(self.inputs[0], size=self._m, feedthrough=self._feedthrough)
        return (u,), (replace(self.outputs[0], size=self._p),)

    def resolve_sizes(self, in_sizes: dict[str, int]) -> dict[str, int]:
        if in_sizes["u"] != self._m:
            raise ParameterError(f"has {self._m} columns but input u has {in_sizes['u']} "
                                 "elements", "B")
        return {"y": self._p}
