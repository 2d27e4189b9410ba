"""The fmu block's kernel form: the FMI C functions called from the compiled step.

The FMU's math is its own C code, which both modes call; what is Python in the interpreted
block (cosim/fmu/block.py: which FMI call, in which order, with which buffers) is written
here as a kernel over the port slices, calling the same C functions through their
addresses (:mod:`cosim.ccall`). Covered: co-simulation and model exchange, FMI 2.0
and 3.0, Real / Float64 ports, in-process. What needs the interpreted block (events,
isolation, limits, other types, undriven inputs, ...) is named by :func:`refusal`, and the
diagram then runs interpreted (``mode: auto``) or stops with that line.

``p`` (floats; an address is exact in a float64, user-space addresses being below 2^53):
kind, FMI 3 flag, component, step, the functions, the value-reference table's address,
then (offset, count) per input and per output port. ``z``: the failed call's status and
code, its time, and the scratch slots the FMU writes its flags into.
"""
from __future__ import annotations

import math

import numpy as np

from ..ccall import address, ccall, load_i32
from ..block import Kernel, jitable

KIND, FMI3, COMP, STEP, F_SET, F_GET, F_STEP, F_TIME, F_STATES, F_DER, F_CIS, NEEDS_CIS, \
    VR, NFT, T0, FILL = range(16)
HEAD = 16
"""Offsets into p; per-port (vr offset, vr count) pairs follow from HEAD, then (at
p[FILL]) the start values of every input element, in port order."""

STATUS, CALL, TIME, BOUND, FLAGS = 0, 1, 2, 3, 4
Z_SIZE = FLAGS + 5
"""z: status and code of the failed call (0: none), its time, whether the undriven inputs
got their start values, five scratch slots."""

CALLS = ("", "SetReal", "GetReal", "DoStep", "SetTime", "SetContinuousStates",
         "GetDerivatives", "CompletedIntegratorStep", "step event", "terminateSimulation")
"""z[CALL] -> what failed (the FMI 3 names are derived in :func:`failure`)."""
EVENT, TERMINATE = 8, 9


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
def _values(p, fn, k, values):
    """fmiSet/GetReal (FMI 2) or Float64 (FMI 3) of port k's value references and
    ``values``; the status."""
    c = np.int64(p[COMP])
    o = HEAD + 2 * k
    vr = np.int64(p[VR]) + 4 * np.int64(p[o])
    if p[FMI3] != 0.0:
        return ccall(fn, (c, vr, np.int64(p[o + 1]), values, np.int64(len(values))))
    return ccall(fn, (c, vr, np.int64(p[o + 1]), values))


@jitable
def _set_inputs(t, p, z, u):
    fn = np.int64(p[F_SET])
    for i in range(len(u)):
        st = _values(p, fn, i, u[i])
        if st > 1:
            _record(z, 1, st, t)
            return False
    return True


@jitable
def _set_point(t, p, x, z):
    """ME: time and continuous states."""
    c = np.int64(p[COMP])
    st = ccall(np.int64(p[F_TIME]), (c, t))
    if st > 1:
        _record(z, 4, st, t)
        return False
    if len(x):
        st = ccall(np.int64(p[F_STATES]), (c, x, np.int64(len(x))))
        if st > 1:
            _record(z, 5, st, t)
            return False
    return True


@jitable
def _fill_undriven(p, z, u):
    """First evaluation: an input element still NaN (no connection drives it) gets its
    start value, which then stays in the port (as the interpreted block's _bind_inputs)."""
    z[BOUND] = 1.0
    k = int(p[FILL])
    for i in range(len(u)):
        ui = u[i]
        for e in range(len(ui)):
            if ui[e] != ui[e]:
                ui[e] = p[k]
            k += 1


def fmu_output(t, p, x, z, u, y):
    """CS: set the inputs, get the outputs. ME: time and states first."""
    if z[STATUS] != 0.0 or z[CALL] != 0.0:
        _fail(z, y, z[CALL], z[STATUS], z[TIME])
        return
    if z[BOUND] == 0.0:
        _fill_undriven(p, z, u)
    if p[KIND] != 0.0 and not _set_point(t, p, x, z) or not _set_inputs(t, p, z, u):
        _fail(z, y, z[CALL], z[STATUS], t)
        return
    fn = np.int64(p[F_GET])
    n_in = len(u)
    for j in range(len(y)):
        st = _values(p, fn, n_in + j, y[j])
        if st > 1:
            _fail(z, y, 2, st, t)
            return


def fmu_update(t, p, x, z, u, y):
    """CS: doStep(t, step) (inputs set again first if one is not feedthrough). ME: after a
    completed step, completedIntegratorStep; an event it asks for stops the run (events
    need the interpreted block)."""
    if z[STATUS] != 0.0 or z[CALL] != 0.0:
        return
    c = np.int64(p[COMP])
    fl = address(z) + 8 * FLAGS
    for k in range(FLAGS, Z_SIZE):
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
            _fail(z, y, 3, st, t)
        elif p[FMI3] != 0.0 and load_i32(fl + 8) & 255:
            _fail(z, y, 9, 0.0, t)
        return
    if p[NEEDS_CIS] == 0.0 or t <= p[T0]:
        return
    if not _set_point(t, p, x, z) or not _set_inputs(t, p, z, u):
        _fail(z, y, z[CALL], z[STATUS], t)
        return
    st = ccall(np.int64(p[F_CIS]), (c, np.int32(1), fl, fl + 8))
    if st > 1:
        _fail(z, y, 7, st, t)
    elif load_i32(fl + 8) & 255:
        _fail(z, y, 9, 0.0, t)
    elif load_i32(fl) & 255:
        _fail(z, y, 8, 0.0, t)


def fmu_derivatives(t, p, x, z, u, dx):
    """ME: time, states and inputs set; getDerivatives into dx."""
    if z[STATUS] != 0.0 or z[CALL] != 0.0:
        return
    if not _set_point(t, p, x, z) or not _set_inputs(t, p, z, u):
        for e in range(len(dx)):
            dx[e] = math.nan
        return
    st = ccall(np.int64(p[F_DER]), (np.int64(p[COMP]), dx, np.int64(len(dx))))
    if st > 1:
        _record(z, 6, st, t)
        for e in range(len(dx)):
            dx[e] = math.nan


KERNEL = Kernel(output=fmu_output, update=fmu_update, derivatives=fmu_derivatives)


def refusal(block) -> str | None:
    """Why this initialized fmu block cannot run compiled (None: it can)."""
    spec = block._spec
    if getattr(block, "_host", None) is not None:
        return "it runs in a separate process (isolate: process or a timeout)"
    maps = block._in_maps + block._out_maps
    other = sorted({m.vtype for m in maps if m.vtype not in ("Real", "Float64")})
    if other:
        return f"ports of type {', '.join(other)} (only Real/Float64 ports run compiled)"
    if block.set_mode != "multi":
        return "set_mode: per_variable"
    if block._limit_mode != "off" and any(limits_of(m) for m in block._in_maps):
        return "inputs with min/max checked at every step (limits: off to run compiled)"
    if spec.kind == "me":
        if block._nz:
            return "model exchange with event indicators (state events)"
        if block._next_event is not None:
            return "model exchange with a time event"
        if any(m.discrete for m in block._in_maps):
            return "model exchange with discrete inputs"
    return None


def limits_of(m) -> bool:
    from .limits import bounds
    return any(bounds(v) is not None for v in m.variables)


def kernel_args(block, fmi) -> tuple[list[float], list[float], np.ndarray]:
    """(p, z, value-reference table) of an initialized in-process fmu block."""
    fns = {}
    p3 = fmi.fmi3
    names = {F_SET: "SetFloat64" if p3 else "SetReal", F_GET: "GetFloat64" if p3 else "GetReal"}
    if block._spec.kind == "cs":
        names[F_STEP] = "DoStep"
    else:
        names.update({F_TIME: "SetTime", F_STATES: "SetContinuousStates",
                      F_DER: "GetContinuousStateDerivatives" if p3 else "GetDerivatives",
                      F_CIS: "CompletedIntegratorStep"})
    for slot, name in names.items():
        fns[slot] = float(_fn_address(fmi.raw(fmi.p + name)))
    vrs: list[int] = []
    ports: list[float] = []
    for m in block._in_maps + block._out_maps:
        ports += [float(len(vrs)), float(len(m.variables))]
        vrs += [v.valueReference for v in m.variables]
    given = {id(v): vals for v, vals in block._input_starts}
    fill = [x for m in block._in_maps for x in block._input_fill(m, given)]
    table = np.array(vrs or [0], dtype=np.uint32)
    me = block._spec.kind == "me"
    head = [1.0 if me else 0.0, 1.0 if p3 else 0.0, float(fmi.c), 0.0 if me else block._hv.value,
            *(fns.get(k, 0.0) for k in range(F_SET, NEEDS_CIS)),
            1.0 if me and block._needs_cis else 0.0, float(address(table)),
            1.0 if any(not m.feedthrough for m in block._in_maps) else 0.0,
            float(getattr(block, "_t0", 0.0)), float(HEAD + len(ports))]
    assert len(head) == HEAD
    for v in head[COMP:COMP + 1] + head[F_SET:NEEDS_CIS] + head[VR:VR + 1]:
        if v >= 2.0 ** 53:
            raise OverflowError("address beyond 2^53")
    return head + ports + fill, [0.0] * Z_SIZE, table


def _fn_address(fn) -> int:
    import ctypes
    return ctypes.cast(fn, ctypes.c_void_p).value


def failure(block, z: list) -> str | None:
    """The message for what the kernel recorded in z (None: nothing failed)."""
    if not z[STATUS] and not z[CALL]:
        return None
    call = CALLS[int(z[CALL])]
    t = z[TIME]
    label = block._spec.label
    if int(z[CALL]) == EVENT:
        return (f"{label}: the FMU asked for a step event at t={t:.9g} s; events need the "
                f"interpreted mode (simulation.mode: interpreted)")
    if int(z[CALL]) == TERMINATE:
        return (f"{label}: the FMU ended the simulation (terminateSimulation) at t={t:.9g} s; "
                f"an early end needs the interpreted mode (simulation.mode: interpreted)")
    fmi = block._fmi
    p = fmi.p if fmi is not None else ("fmi3" if block._spec.fmi3 else "fmi2")
    if int(z[STATUS]) == 2 and p == "fmi2" and int(z[CALL]) == 3 and block._terminated2():
        return (f"{label}: the FMU ended the simulation (fmi2DoStep returned fmi2Discard with "
                f"fmi2Terminated) at t={t:.9g} s; an early end needs the interpreted mode "
                f"(simulation.mode: interpreted)")
    if p == "fmi3":
        call = {"SetReal": "SetFloat64", "GetReal": "GetFloat64",
                "GetDerivatives": "GetContinuousStateDerivatives"}.get(call, call)
    status = int(z[STATUS])
    name = fmi.status_name(status) if fmi is not None else str(status)
    said = fmi.last_message() if fmi is not None else ""
    tail = f" (FMU says: {said})" if said else ""
    if fmi is not None:
        fmi.mark(status)
    return f"{label}: {p}{call} returned {name} at t={t:.9g} s{tail}"
