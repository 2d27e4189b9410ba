"""The algebraic-loop solver of :mod:`cosim.loops`, compiled: the very functions of
:func:`cosim.loops.make_solver` (chord Newton, Anderson), made callable from compiled code
with numba's ``register_jitable``, over a loop given by three generated functions:

- ``sweep{i}(env, t)``: the loop's blocks, ``env = (S, P, X, Z, PO, ZO)`` (borrowed views);
- ``read{i}(env, v)`` / ``write{i}(env, v)``: the tear values out of / into ``S``.

The loop's state row is ``LS[i]`` (the layout of :mod:`cosim.loops`: residual, Jacobian held,
sweeps, solves, Jacobians, tolerance, max iterations, method, the inverse); its work space
(z, g, tmp, hist) is a slice of one array the chunk function allocates per call, so a solve
allocates nothing on the Newton path.
"""
from __future__ import annotations

from numba.extending import register_jitable

from .. import loops
from ..loops import HEAD, MEMORY, work_sizes

for _fn in (loops.residual, loops.largest, loops.finite, loops.keep_inverse):
    register_jitable(_fn)


def inline(fn):
    """register_jitable, inlined into every caller by numba."""
    return register_jitable(inline="always")(fn)


def solver(sweep, read, write):
    """Loop i's compiled ``solve(env, t, st, z, g, tmp, hist)`` (called by the generated
    module at import; numba compiles it into the chunk function)."""
    return loops.make_solver(sweep, inline(read), inline(write), jit=register_jitable,
                             hot=inline, memory=MEMORY)


def work_size(n: int) -> int:
    """Length of one loop's work space: z, g, tmp, hist."""
    return 2 * n + sum(work_sizes(n, MEMORY))


def tear_source(i: int, tear: list[tuple[int, int]]) -> str:
    """``read{i}`` and ``write{i}``: the tear slices ``(offset, size)`` of S, unrolled."""
    cells = [o + e for o, n in tear for e in range(n)]
    rd = "".join(f"    v[{j}] = S[{c}]\n" for j, c in enumerate(cells))
    wr = "".join(f"    S[{c}] = v[{j}]\n" for j, c in enumerate(cells))
    return (f"def read{i}(env, v):\n    S = env[0]\n{rd}\n"
            f"def write{i}(env, v):\n    S = env[0]\n{wr}")


__all__ = ["HEAD", "MEMORY", "solver", "tear_source", "work_size", "work_sizes"]
