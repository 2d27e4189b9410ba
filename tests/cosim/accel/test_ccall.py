"""cosim.ccall: C calls and typed memory from compiled code, the same as its Python forms."""
from __future__ import annotations

import ctypes

import numpy as np
import pytest

numba = pytest.importorskip("numba")

from cosim import ccall  # noqa: E402
from cosim.ccall import CTYPES, address, ctype_size, load_as, store_as  # noqa: E402
from cosim.fmu.kernel import _round_even  # noqa: E402

from cosim.accel.program import register  # noqa: E402

ccall.install()
register([_round_even])
VALUES = {"double": [1.25, -3e300], "float": [1.1, -2.5], "int8": [-128.0, 127.0],
          "uint8": [0.0, 255.0], "int16": [-32768.0, 32767.0], "uint16": [65535.0],
          "int32": [-2.0 ** 31, 2.0 ** 31 - 1], "uint32": [2.0 ** 32 - 1],
          "int64": [-2.0 ** 63, 2.0 ** 53 + 2], "uint64": [2.0 ** 64 - 2048]}


@numba.njit
def _round_trip(buf, code, x):
    p = address(buf)
    store_as(p, code, x)
    return load_as(p, code)


@pytest.mark.parametrize("code", range(len(CTYPES)), ids=[n for n, _ in CTYPES])
def test_store_and_load_compiled_equal_ctypes(code):
    name, ctype = CTYPES[code]
    for x in VALUES[name]:
        buf = np.zeros(2)
        got = _round_trip(buf, code, x)
        want = float(ctype(x if code <= 1 else int(x)).value)
        assert got == want, (name, x)
        raw = ctypes.string_at(buf.ctypes.data, ctype_size(code))
        assert raw == bytes(ctype(x if code <= 1 else int(x)))    # the very bytes C reads
        store_as(buf.ctypes.data + 8, code, x)                    # the Python form
        assert load_as(buf.ctypes.data + 8, code) == want


@numba.njit
def _round_compiled(x):
    return _round_even(x)


def test_rounding_halves_to_even_like_python():
    xs = [k / 2 for k in range(-11, 12)] + [2.5000000000000004, 0.49999999999999994,
                                            4503599627370495.5, -4503599627370497.0, 1e18]
    for x in xs:
        assert _round_compiled(x) == float(round(x)) == _round_even(x), x


def test_ccall_calls_a_c_function_by_address():
    libm = ctypes.CDLL(None)
    addr = ctypes.cast(libm.abs, ctypes.c_void_p).value

    @numba.njit
    def call(a, v):
        return ccall.ccall(a, (v,))
    assert call(addr, np.int32(-7)) == 7
    assert ccall.ccall(addr, (np.int32(-9),)) == 9           # the Python form
