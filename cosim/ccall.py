"""C calls from compiled code: a C function called through its address (an FMU's FMI
functions), and the few memory accesses that go with it.

``ccall(address, (a, b, ...))`` calls the C function at ``address`` (an int) with the tuple's
items as arguments and returns its int result (an FMI status). The C types follow the
numba types of the items: int64 -> 64-bit integer (also pointers and size_t: the same
registers on the 64-bit ABIs), int32 -> int (fmi2Boolean, C bool, which reads the low
byte), float64 -> double, a 1-d float64 array -> a pointer to its first element. The
address is a runtime value, never a constant of the code, so the compiled code is cached
on disk and serves every instance, run and process.

``address(a)`` is the address of array ``a``'s first element; ``load_i32(p)`` reads the int
at ``p`` (an FMI Boolean the FMU wrote: a C bool writes one byte, so the slot is zeroed
first and read as int). ``store_as(p, code, x)`` writes the float ``x`` (integral for the
integer types, in range: the caller checks) at ``p`` as the C type ``CTYPES[code]``, and
``load_as(p, code)`` reads one as a float.

Interpreted, these are plain Python functions over ctypes (the same calls), so a kernel
that calls them also runs without numba.
"""
from __future__ import annotations

import ctypes

import numpy as np

_PY_TYPES = {int: ctypes.c_int64, float: ctypes.c_double}


def ccall(address: int, args: tuple) -> int:
    """Call the C function at ``address`` with ``args`` (see the module doc)."""
    conv, types = [], []
    for a in args:
        if isinstance(a, np.ndarray):
            conv.append(a.ctypes.data)
            types.append(ctypes.c_void_p)
        elif isinstance(a, np.int32):
            conv.append(int(a))
            types.append(ctypes.c_int)
        else:
            conv.append(a)
            types.append(_PY_TYPES[type(a)] if type(a) in _PY_TYPES else ctypes.c_double)
    fn = ctypes.CFUNCTYPE(ctypes.c_int, *types)(address)
    return int(fn(*conv))


def address(a) -> int:
    """The address of the first element of the 1-d array ``a``."""
    return int(a.ctypes.data)


def load_i32(p: int) -> int:
    """The C int at address ``p``."""
    return int(ctypes.c_int.from_address(p).value)


CTYPES = (("double", ctypes.c_double), ("float", ctypes.c_float), ("int8", ctypes.c_int8),
          ("uint8", ctypes.c_uint8), ("int16", ctypes.c_int16), ("uint16", ctypes.c_uint16),
          ("int32", ctypes.c_int32), ("uint32", ctypes.c_uint32), ("int64", ctypes.c_int64),
          ("uint64", ctypes.c_uint64))
"""The C types ``store_as`` / ``load_as`` know, by code (the index)."""
F64, F32 = 0, 1


def ctype_code(name: str) -> int:
    return [n for n, _ in CTYPES].index(name)


def ctype_size(code: int) -> int:
    return ctypes.sizeof(CTYPES[code][1])


def store_as(p: int, code: int, x: float) -> None:
    """Write ``x`` at address ``p`` as C type ``code``."""
    c = CTYPES[int(code)][1]
    c.from_address(p).value = x if code <= F32 else int(x)


def load_as(p: int, code: int) -> float:
    """The C value of type ``code`` at address ``p``, as a float."""
    return float(CTYPES[int(code)][1].from_address(p).value)


_done: list = []


def install() -> None:
    """The compiled forms (once): ``ccall``, ``address`` and ``load_i32`` as numba
    intrinsics."""
    if _done:
        return
    from llvmlite import ir
    from numba import types
    from numba.core import cgutils
    from numba.extending import intrinsic, overload
    from numba.np.arrayobj import make_array

    def lltype(context, builder, ty, val):
        if isinstance(ty, types.Array):
            ary = make_array(ty)(context, builder, val)
            return builder.bitcast(ary.data, ir.IntType(8).as_pointer())
        if isinstance(ty, types.Integer):
            return val
        if isinstance(ty, types.Float):
            return val
        if isinstance(ty, types.Boolean):
            return builder.zext(val, ir.IntType(32))
        raise TypeError(f"ccall: unsupported argument type {ty}")

    @intrinsic
    def _ccall(typingctx, addr, args):
        if not isinstance(addr, types.Integer) or not isinstance(args, types.BaseTuple):
            return None
        for ty in args:
            if not isinstance(ty, (types.Array, types.Integer, types.Float, types.Boolean)):
                return None
        sig = types.int32(addr, args)

        def codegen(context, builder, signature, llargs):
            tys = signature.args[1]
            vals = [builder.extract_value(llargs[1], i) for i in range(len(tys))]
            vals = [lltype(context, builder, t, v) for t, v in zip(tys, vals)]
            fnty = ir.FunctionType(ir.IntType(32), [v.type for v in vals])
            fn = builder.inttoptr(llargs[0], fnty.as_pointer())
            return builder.call(fn, vals)
        return sig, codegen

    @intrinsic
    def _address(typingctx, arr):
        if not isinstance(arr, types.Array):
            return None

        def codegen(context, builder, signature, llargs):
            ary = make_array(signature.args[0])(context, builder, llargs[0])
            return builder.ptrtoint(ary.data, ir.IntType(64))
        return types.int64(arr), codegen

    @intrinsic
    def _load_i32(typingctx, p):
        if not isinstance(p, types.Integer):
            return None

        def codegen(context, builder, signature, llargs):
            ptr = builder.inttoptr(llargs[0], ir.IntType(32).as_pointer())
            return builder.load(ptr)
        return types.int32(p), codegen

    kinds = [(ir.DoubleType(), "="), (ir.FloatType(), "f")] + [
        (ir.IntType(bits), sign) for bits in (8, 16, 32, 64) for sign in ("s", "u")]
    to_c = {"f": "fptrunc", "s": "fptosi", "u": "fptoui"}
    from_c = {"f": "fpext", "s": "sitofp", "u": "uitofp"}

    def by_code(builder, code, body):
        """switch (code) { case i: body(i's C type, conversion) } over CTYPES' codes."""
        end = builder.append_basic_block("ctype.end")
        switch = builder.switch(code, end)
        for i, (llty, how) in enumerate(kinds):
            block = builder.append_basic_block(f"ctype.{i}")
            switch.add_case(ir.Constant(code.type, i), block)
            builder.position_at_end(block)
            body(llty, how)
            builder.branch(end)
        builder.position_at_end(end)

    @intrinsic
    def _store_as(typingctx, p, code, x):
        def codegen(context, builder, signature, llargs):
            addr, code_v, value = llargs

            def body(llty, how):
                v = value if how == "=" else getattr(builder, to_c[how])(value, llty)
                builder.store(v, builder.inttoptr(addr, llty.as_pointer()))
            by_code(builder, code_v, body)
            return context.get_dummy_value()
        return types.none(types.int64, types.int64, types.float64), codegen

    @intrinsic
    def _load_as(typingctx, p, code):
        def codegen(context, builder, signature, llargs):
            addr, code_v = llargs
            out = cgutils.alloca_once_value(builder, ir.Constant(ir.DoubleType(), 0.0))

            def body(llty, how):
                v = builder.load(builder.inttoptr(addr, llty.as_pointer()))
                builder.store(v if how == "=" else
                              getattr(builder, from_c[how])(v, ir.DoubleType()), out)
            by_code(builder, code_v, body)
            return builder.load(out)
        return types.float64(types.int64, types.int64), codegen

    overload(store_as)(lambda p, code, x: lambda p, code, x: _store_as(np.int64(p),
                                                                         np.int64(code), x))
    overload(load_as)(lambda p, code: lambda p, code: _load_as(np.int64(p), np.int64(code)))
    overload(ccall)(lambda address, args: lambda address, args: _ccall(address, args))
    overload(address)(lambda a: lambda a: _address(a))
    overload(load_i32)(lambda p: lambda p: _load_i32(p))
    _done.append(cgutils)
