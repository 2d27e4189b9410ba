"""The fmu kernel's data (cosim/fmu/kernel.py): its ``p`` and ``z`` from an initialized
in-process block, what it does not cover (named in one line), and, after a compiled chunk,
the block's own words for what the kernel recorded (the interpreted block's messages)."""
from __future__ import annotations

import ctypes

import numpy as np

from ..ccall import address, ctype_code, ctype_size
from ..errors import BlockError
from . import kernel as K
from .limits import input_entries, input_message
from .ports import INT_RANGES, REAL_TYPES, OutOfRange, input_converter

CTYPE2 = {"Real": "double", "Integer": "int32", "Enumeration": "int32", "Boolean": "int32"}
CTYPE3 = {"Float64": "double", "Float32": "float", "Int8": "int8", "UInt8": "uint8",
          "Int16": "int16", "UInt16": "uint16", "Int32": "int32", "UInt32": "uint32",
          "Int64": "int64", "UInt64": "uint64", "Enumeration": "int64", "Boolean": "uint8"}
"""The C type of each FMI variable type (fmi2Boolean is an int, fmi3Boolean a C bool)."""

CALL_NAMES = {K.DO_STEP: "DoStep", K.SET_TIME: "SetTime", K.SET_STATES: "SetContinuousStates",
              K.CIS: "CompletedIntegratorStep"}


def refusal(block) -> str | None:
    """Why this initialized fmu block cannot run compiled (None: it can)."""
    spec = block._spec
    if getattr(block, "_host", None) is not None:
        return "it runs in a separate process (isolate: process or a timeout)"
    table = CTYPE3 if spec.fmi3 else CTYPE2
    other = sorted({m.vtype for m in block._in_maps + block._out_maps if m.vtype not in table})
    if other:
        return f"ports of type {', '.join(other)}"
    if block.set_mode != "multi":
        return "set_mode: per_variable"
    if spec.kind == "me":
        if block._nz:
            return "model exchange with event indicators (state events)"
        if block._next_event is not None:
            return "model exchange with a time event"
        if any(m.discrete for m in block._in_maps):
            return "model exchange with discrete inputs"
    return None


def _fn(fmi, name: str) -> float:
    return float(ctypes.cast(fmi.raw(fmi.p + name), ctypes.c_void_p).value)


def kernel_args(block, fmi) -> tuple[list[float], list[float], list]:
    """(p, z, arrays p points into: kept alive by the block) of an initialized block."""
    spec = block._spec
    p3 = fmi.fmi3
    table = CTYPE3 if p3 else CTYPE2
    me = spec.kind == "me"
    vrs: list[int] = []
    ports: list[float] = []
    scratch = 0
    for m in block._in_maps + block._out_maps:
        code = ctype_code(table[m.vtype])
        number = K.REAL if m.vtype in REAL_TYPES else K.BOOLEAN if m.vtype == "Boolean" \
            else K.INTEGER
        bits = INT_RANGES.get(m.vtype, 64 if p3 else 32)
        lo, hi = (0, 2 ** -bits - 1) if bits < 0 else (-2 ** (bits - 1), 2 ** (bits - 1) - 1)
        suffix = fmi.types[m.vtype][1]
        entry = [0.0] * K.PORT_W
        entry[K.VR_OFF], entry[K.N_VR] = len(vrs), len(m.variables)
        entry[K.CTYPE], entry[K.NUMBER] = code, number
        entry[K.FN] = _fn(fmi, ("Set" if m in block._in_maps else "Get") + suffix)
        entry[K.SCRATCH_OFF], entry[K.LOW], entry[K.HIGH] = scratch, float(lo), float(hi)
        ports += entry
        vrs += [v.valueReference for v in m.variables]
        scratch += -(-ctype_size(code) * m.size // 8) * 8
    given = {id(v): vals for v, vals in block._input_starts}
    fill = [x for m in block._in_maps for x in block._input_fill(m, given)]
    lists = {m.name: getattr(block, m.name) for m in block._in_maps}
    entries = input_entries(block._in_maps, lists,
                            {m.name: [True] * m.size for m in block._in_maps}, block._limit_mode)
    limits: list[float] = []
    items: list[float] = []
    index = {m.name: i for i, m in enumerate(block._in_maps)}
    limits_at = K.HEAD + len(ports) + len(fill)
    items_at = limits_at + K.LIMIT_W * len(entries)
    for lst, k, lo, hi, legal, hard, m in entries:
        legal = sorted(legal) if legal is not None else []
        limits += [index[m.name], k, lo, hi, 1.0 if hard else 0.0, items_at + len(items),
                   len(legal)]
        items += [float(v) for v in legal]
    vr_table = np.array(vrs or [0], dtype=np.uint32)
    scratch_bytes = np.zeros(max(scratch // 8, 1), dtype=np.float64)
    head = [0.0] * K.HEAD
    head[K.KIND], head[K.FMI3], head[K.COMP] = float(me), float(p3), float(fmi.c)
    head[K.STEP] = 0.0 if me else block._hv.value
    if me:
        head[K.F_TIME], head[K.F_STATES] = _fn(fmi, "SetTime"), _fn(fmi, "SetContinuousStates")
        head[K.F_DER] = _fn(fmi, "GetContinuousStateDerivatives" if p3 else "GetDerivatives")
        head[K.F_CIS] = _fn(fmi, "CompletedIntegratorStep")
        head[K.NEEDS_CIS] = float(block._needs_cis)
    else:
        head[K.F_STEP] = _fn(fmi, "DoStep")
    head[K.VR], head[K.SCRATCH] = float(address(vr_table)), float(address(scratch_bytes))
    head[K.NFT] = float(any(not m.feedthrough for m in block._in_maps))
    head[K.T0] = float(getattr(block, "_t0", 0.0))
    head[K.FILL], head[K.LIMITS], head[K.N_LIMITS] = K.HEAD + len(ports), limits_at, len(entries)
    head[K.FAIL_ALL] = float(block._limit_mode == "fail")
    if max(head[K.COMP], head[K.VR], head[K.SCRATCH], *ports[K.FN::K.PORT_W]) >= 2.0 ** 53:
        raise OverflowError("an address beyond 2^53")     # not on any 64-bit ABI in use
    block._kernel_entries = entries
    block._kernel_said = set()
    z = [0.0] * (K.Z_HEAD + 3 * len(entries))
    return head + ports + fill + limits + items, z, [vr_table, scratch_bytes]


def check(block, z: list):
    """After a chunk: warn about newly noted soft breaches; the error to stop with, if the
    kernel recorded one (a BlockError naming the port where there is one)."""
    for j, entry in enumerate(block._kernel_entries):
        w = K.Z_HEAD + 3 * j
        if z[w] == 1.0 and j not in block._kernel_said:
            block._kernel_said.add(j)
            block._ctx.warn(_limit_text(block, entry, z[w + 1], z[w + 2]) +
                            " (warned once per element)")
    call = int(z[K.CALL])
    if not call:
        return None
    t = z[K.TIME]
    label = block._spec.label
    again = "needs the interpreted mode (simulation.mode: interpreted)"
    if call == K.EVENT:
        return BlockError(f"{label}: the FMU asked for a step event at t={t:.9g} s; events "
                          f"{again}")
    if call == K.TERMINATE:
        return BlockError(f"{label}: the FMU ended the simulation (terminateSimulation) at "
                          f"t={t:.9g} s; an early end {again}")
    if call == K.LIMIT:
        entry = block._kernel_entries[int(z[K.PORT])]
        return BlockError(_limit_text(block, entry, z[K.VALUE], t), port=entry[6].name)
    if call == K.RANGE:
        m = block._in_maps[int(z[K.PORT])]
        try:
            input_converter(m.vtype, block._spec.fmi3)(z[K.VALUE])
        except OutOfRange as e:
            return block._range_error(e, getattr(block, m.name), int(z[K.ELEM]), t)
        return BlockError(f"{label}: input '{m.name}' got {z[K.VALUE]!r} at t={t:.9g} s, "
                          f"which its type {m.vtype} cannot hold", port=m.name)
    fmi = block._fmi
    status = int(z[K.STATUS])
    if call in (K.SET, K.GET):
        maps = block._in_maps + block._out_maps
        name = ("Set" if call == K.SET else "Get") + fmi.types[maps[int(z[K.PORT])].vtype][1]
    elif call == K.GET_DER:
        name = "GetContinuousStateDerivatives" if fmi.fmi3 else "GetDerivatives"
    else:
        name = CALL_NAMES[call]
    if status == 2 and call == K.DO_STEP and not fmi.fmi3 and block._terminated2():
        return BlockError(f"{label}: the FMU ended the simulation (fmi2DoStep returned "
                          f"fmi2Discard with fmi2Terminated) at t={t:.9g} s; an early end "
                          f"{again}")
    return block._fail(fmi.p + name, status, t)


def _limit_text(block, entry, value: float, t: float) -> str:
    lst, k = entry[0], entry[1]
    shown = list(lst)
    shown[k] = value
    return input_message(block._label, (shown, *entry[1:]), t)
