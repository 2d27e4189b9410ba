"""Borrowed array views for the compiled chunk: ``view(S, offset, size)`` is ``S[o:o+n]``
without a reference to ``S``'s memory (no NRT meminfo). numba counts the references of
every array it passes to a non-inlined kernel (an atomic increment and decrement per view per
call); a view with no meminfo skips that. Safe because ``S`` (and ``P``, ``X``, ``Z``, ``W``)
outlive the chunk call that makes the views, and the kernels never keep one."""
from __future__ import annotations

from numba import types
from numba.extending import intrinsic


@intrinsic
def view(typingctx, arr, offset, size):
    """arr[offset:offset + size] of a 1-d C-contiguous array, borrowed (no meminfo)."""
    if not (isinstance(arr, types.Array) and arr.ndim == 1):
        return None
    out = arr.copy(layout="C", readonly=False)
    sig = out(arr, offset, size)

    def codegen(context, builder, signature, args):
        from numba.np.arrayobj import make_array, populate_array
        aryty = signature.args[0]
        src = make_array(aryty)(context, builder, args[0])
        res = make_array(signature.return_type)(context, builder)
        off = context.cast(builder, args[1], signature.args[1], types.intp)
        n = context.cast(builder, args[2], signature.args[2], types.intp)
        populate_array(res, data=builder.gep(src.data, [off]), shape=[n],
                       strides=[src.itemsize], itemsize=src.itemsize, meminfo=None)
        return res._getvalue()
    return sig, codegen
