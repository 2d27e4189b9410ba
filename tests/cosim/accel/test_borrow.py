"""The borrowed views of the compiled chunk: the same memory as the slice, no reference."""
import numpy as np
import pytest

pytest.importorskip("numba")
from numba import njit  # noqa: E402

from cosim.accel.borrow import view  # noqa: E402


def _fill(y, v):
    for i in range(len(y)):
        y[i] = v + i


fill = njit(_fill)


@njit
def through(S, off, n):
    p = view(S, off, n)
    fill(p, 10.0)            # a non-inlined call, as the kernels are called
    return p.shape[0], p.sum()


def test_view_is_the_slice_written_through():
    S = np.zeros(8)
    n, total = through(S, 3, 4)
    assert n == 4 and total == pytest.approx(10 + 11 + 12 + 13, rel=1e-15)
    assert S.tolist() == [0, 0, 0, 10, 11, 12, 13, 0]


def test_empty_view():
    S = np.ones(3)
    assert through(S, 3, 0) == (0, 0.0)
    assert S.tolist() == [1, 1, 1]
