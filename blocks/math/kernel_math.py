"""Scalar helpers that kernels call (plain Python, compiled with them in accelerated mode)."""
from __future__ import annotations

import math

from cosim.block import jitable


@jitable
def remainder(x, y):
    """IEEE 754 remainder of x by y, as ``math.remainder`` (CPython's own algorithm, exact)."""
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
