"""The fmu block's kernel form: the FMI C functions called from the compiled step.

The FMU's math is its own C code, which both modes call; what is Python in the interpreted
block (cosim/fmu/block.py: which FMI call, in which order, with which values) is written here
as a kernel over the port slices, calling the same C functions through their addresses
(:mod:`cosim.ccall`). Co-simulation and model exchange, FMI 2.0 and 3.0, every numeric and
Boolean port type, in-process. :mod:`.kernel_data` builds ``p`` and ``z``, names what the
kernel does not cover and words what it recorded.

``p`` (floats; an address is exact in a float64, user-space addresses being below 2^53):
the HEAD scalars, then PORT_W entries per input and per output port, the start values of
every input element (at p[FILL]), LIMIT_W entries per checked input element (at p[LIMITS])
and their enumerations' items. ``z``: what failed (call, status, time, port, element,
value), scratch slots the FMU writes its flags into, and per checked element whether and
when it was out of range (a warning kernel_check says).
"""
from __future__ import annotations

import math

import numpy as np

from ..block import Kernel, jitable
from ..ccall import F64, address, ccall, load_as, load_i32, store_as

KIND, FMI3, COMP, STEP, F_STEP, F_TIME, F_STATES, F_DER, F_CIS, NEEDS_CIS, VR, SCRATCH, \
    NFT, T0, FILL, LIMITS, N_LIMITS, FAIL_ALL = range(18)
HEAD = 18
PORT_W = 8
VR_OFF, N_VR, CTYPE, NUMBER, FN, SCRATCH_OFF, LOW, HIGH = range(PORT_W)
"""Per port: value references (offset into the table, count), the C type (cosim.ccall
code), what the value is (REAL, INTEGER, BOOLEAN), the fmiSet/Get function, the port's
scratch bytes, and an integer type's range."""
REAL, INTEGER, BOOLEAN = 0, 1, 2
LIMIT_W = 7
L_PORT, L_ELEM, L_MIN, L_MAX, L_HARD, L_ITEMS, L_N_ITEMS = range(LIMIT_W)

STATUS, CALL, TIME, BOUND, PORT, ELEM, VALUE, FLAGS = range(8)
Z_HEAD = FLAGS + 5
"""z: the failed call's status and code (0: none), its time, whether the undriven inputs got
their start values, the port / element / value of a failed conversion or check, five
scratch slots; then 3 per checked element: state (0 fine, 1 out of range, unsaid; 2 said;
3 not checked: undriven), value, time."""

SET, GET, DO_STEP, SET_TIME, SET_STATES, GET_DER, CIS, EVENT, TERMINATE, RANGE, LIMIT = \
    range(1, 12)
"""z[CALL] codes."""


@jitable
def _record(z, call, status, t):
    z[STATUS] = status
    z[CALL] = call
    z[TIME] = t


@jitable
def _fail(z, y, call, status, t):
    _record(z, call, status, t)
    for j in range(len(y)):
        yj = y[j]
        for e in range(len(yj)):
            yj[e] = math.nan


@jitable
def _round_even(x):
    """Python's round(x) of a finite float: halves to even."""
    f = math.floor(x)
    d = x - f
    if d > 0.5 or d == 0.5 and f % 2.0 != 0.0:
        return f + 1.0
    return f


@jitable
def _size(code):
    """Bytes of C type ``code`` (cosim.ccall.CTYPES)."""
    return 8 if code >= 8 or code == 0 else 4 if code >= 6 or code == 1 else \
        2 if code >= 4 else 1


@jitable
def _call(p, k, ptr, n):
    """fmiSet/Get<Type> of port k's value references and the n values at ptr; the status."""
    o = HEAD + PORT_W * k
    c = np.int64(p[COMP])
    vr = np.int64(p[VR]) + 4 * np.int64(p[o + VR_OFF])
    fn = np.int64(p[o + FN])
    if p[FMI3] != 0.0:
        return ccall(fn, (c, vr, np.int64(p[o + N_VR]), ptr, np.int64(n)))
    return ccall(fn, (c, vr, np.int64(p[o + N_VR]), ptr))


@jitable
def _convert_in(p, z, i, ui, t):
    """Port i's values into its scratch bytes as its C type (the interpreted block's
    input_converter); a value the type cannot hold records RANGE. The address, or 0."""
    o = HEAD + PORT_W * i
    code = int(p[o + CTYPE])
    if code == F64:
        return address(ui)
    ptr = np.int64(p[SCRATCH]) + np.int64(p[o + SCRATCH_OFF])
    size = _size(code)
    what = p[o + NUMBER]
    for e in range(len(ui)):
        x = ui[e]
        if what == BOOLEAN:
            if x != x or x == math.inf or x == -math.inf:
                _range(z, i, e, x, t)
                return 0
            v = 1.0 if x != 0.0 else 0.0
        elif what == INTEGER:
            if not p[o + LOW] - 0.5 <= x < p[o + HIGH] + 0.5:
                _range(z, i, e, x, t)
                return 0
            v = _round_even(x)
        else:
            v = x
        store_as(ptr + size * e, code, v)
    return ptr


@jitable
def _range(z, i, e, x, t):
    _record(z, RANGE, 0.0, t)
    z[PORT] = i
    z[ELEM] = e
    z[VALUE] = x


@jitable
def _check_limits(t, p, z, u):
    """min/max (and an enumeration's items) of the checked input elements: a hard breach or
    limits: fail records LIMIT; a soft one is noted once for kernel_check to warn about."""
    base = int(p[LIMITS])
    for j in range(int(p[N_LIMITS])):
        o = base + LIMIT_W * j
        w = Z_HEAD + 3 * j
        if z[w] != 0.0:
            continue
        x = u[int(p[o + L_PORT])][int(p[o + L_ELEM])]
        bad = not p[o + L_MIN] <= x <= p[o + L_MAX]
        n = int(p[o + L_N_ITEMS])
        if not bad and n:
            r = _round_even(x)
            bad = True
            for q in range(n):
                if p[int(p[o + L_ITEMS]) + q] == r:
                    bad = False
        if bad:
            if p[o + L_HARD] != 0.0 or p[FAIL_ALL] != 0.0:
                _record(z, LIMIT, 0.0, t)
                z[PORT] = j
                z[VALUE] = x
                return False
            z[w], z[w + 1], z[w + 2] = 1.0, x, t
    return True


@jitable
def _set_inputs(t, p, z, u):
    if p[N_LIMITS] != 0.0 and not _check_limits(t, p, z, u):
        return False
    for i in range(len(u)):
        ptr = _convert_in(p, z, i, u[i], t)
        if ptr == 0:
            return False
        st = _call(p, i, ptr, len(u[i]))
        if st > 1:
            _record(z, SET, st, t)
            z[PORT] = i
            return False
    return True


@jitable
def _get_outputs(t, p, z, n_in, y):
    for j in range(len(y)):
        o = HEAD + PORT_W * (n_in + j)
        yj = y[j]
        code = int(p[o + CTYPE])
        ptr = address(yj) if code == F64 else np.int64(p[SCRATCH]) + np.int64(p[o + SCRATCH_OFF])
        st = _call(p, n_in + j, ptr, len(yj))
        if st > 1:
            _fail(z, y, GET, st, t)
            z[PORT] = n_in + j
            return
        if code != F64:
            size = _size(code)
            for e in range(len(yj)):
                yj[e] = load_as(ptr + size * e, code)


@jitable
def _set_point(t, p, x, z):
    """ME: time and continuous states."""
    c = np.int64(p[COMP])
    st = ccall(np.int64(p[F_TIME]), (c, t))
    if st > 1:
        _record(z, SET_TIME, st, t)
        return False
    if len(x):
        st = ccall(np.int64(p[F_STATES]), (c, x, np.int64(len(x))))
        if st > 1:
            _record(z, SET_STATES, st, t)
            return False
    return True


@jitable
def _fill_undriven(p, z, u):
    """First evaluation: an input element still NaN (no connection drives it) gets its
    start value, which then stays in the port, and is not checked against min/max (as the
    interpreted block's _bind_inputs)."""
    z[BOUND] = 1.0
    k = int(p[FILL])
    for i in range(len(u)):
        ui = u[i]
        for e in range(len(ui)):
            if ui[e] != ui[e]:
                ui[e] = p[k]
                base = int(p[LIMITS])
                for j in range(int(p[N_LIMITS])):
                    o = base + LIMIT_W * j
                    if p[o + L_PORT] == i and p[o + L_ELEM] == e:
                        z[Z_HEAD + 3 * j] = 3.0
            k += 1


def fmu_output(t, p, x, z, u, y):
    """CS: set the inputs, get the outputs. ME: time and states first."""
    if z[CALL] != 0.0:
        _fail(z, y, z[CALL], z[STATUS], z[TIME])
        return
    if z[BOUND] == 0.0:
        _fill_undriven(p, z, u)
    if p[KIND] != 0.0 and not _set_point(t, p, x, z) or not _set_inputs(t, p, z, u):
        _fail(z, y, z[CALL], z[STATUS], t)
        return
    _get_outputs(t, p, z, len(u), y)


def fmu_update(t, p, x, z, u, y):
    """CS: doStep(t, step) (inputs set again first if one is not feedthrough). ME: after a
    completed step, completedIntegratorStep; an event it asks for stops the run (events
    need the interpreted block)."""
    if z[CALL] != 0.0:
        return
    c = np.int64(p[COMP])
    fl = address(z) + 8 * FLAGS
    for k in range(FLAGS, Z_HEAD):
        z[k] = 0.0
    if p[KIND] == 0.0:
        if p[NFT] != 0.0 and not _set_inputs(t, p, z, u):
            _fail(z, y, z[CALL], z[STATUS], t)
            return
        if p[FMI3] != 0.0:
            st = ccall(np.int64(p[F_STEP]), (c, t, p[STEP], np.int32(1), fl, fl + 8, fl + 16,
                                             fl + 24))
        else:
            st = ccall(np.int64(p[F_STEP]), (c, t, p[STEP], np.int32(1)))
        if st > 1:
            _fail(z, y, DO_STEP, st, t)
        elif p[FMI3] != 0.0 and load_i32(fl + 8) & 255:
            _fail(z, y, TERMINATE, 0.0, t)
        return
    if p[NEEDS_CIS] == 0.0 or t <= p[T0]:
        return
    if not _set_point(t, p, x, z) or not _set_inputs(t, p, z, u):
        _fail(z, y, z[CALL], z[STATUS], t)
        return
    st = ccall(np.int64(p[F_CIS]), (c, np.int32(1), fl, fl + 8))
    if st > 1:
        _fail(z, y, CIS, st, t)
    elif load_i32(fl + 8) & 255:
        _fail(z, y, TERMINATE, 0.0, t)
    elif load_i32(fl) & 255:
        _fail(z, y, EVENT, 0.0, t)


def fmu_derivatives(t, p, x, z, u, dx):
    """ME: time, states and inputs set; getDerivatives into dx."""
    if z[CALL] != 0.0:
        return
    if not _set_point(t, p, x, z) or not _set_inputs(t, p, z, u):
        for e in range(len(dx)):
            dx[e] = math.nan
        return
    st = ccall(np.int64(p[F_DER]), (np.int64(p[COMP]), dx, np.int64(len(dx))))
    if st > 1:
        _record(z, GET_DER, st, t)
        for e in range(len(dx)):
            dx[e] = math.nan


KERNEL = Kernel(output=fmu_output, update=fmu_update, derivatives=fmu_derivatives)
