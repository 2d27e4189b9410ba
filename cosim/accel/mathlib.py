"""``math`` functions numba lacks, compiled for kernels: a kernel calls ``math.remainder``
(CPython's C function when interpreted) and the accelerated mode compiles this exact
implementation of the same algorithm (CPython's ``m_remainder``: the same results)."""
from __future__ import annotations

import math

_done = []


def remainder_exact(x, y):
    """IEEE 754 remainder of x by y (finite y), as CPython computes it."""
    absx, absy = abs(x), abs(y)
    m = absx % absy
    c = absy - m
    if m < c:
        r = m
    elif m > c:
        r = -c
    else:
        r = m - 2.0 * ((0.5 * (absx - m)) % absy)
    return math.copysign(1.0, x) * r


def install() -> None:
    """Register the compiled forms (once)."""
    if _done:
        return
    from numba.extending import overload

    @overload(math.remainder)
    def _remainder(x, y):
        return lambda x, y: remainder_exact(x, y)
    from numba.extending import register_jitable
    register_jitable(remainder_exact)
    _done.append(True)
