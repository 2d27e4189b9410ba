"""Flat arrays for the accelerated mode: every port list, state and parameter in one place.

After the blocks' ``initialize`` the interpreted lists are mapped onto four float64 arrays:
``S`` (signals: every output list first, then every input list of its own), ``P`` (the
kernels' parameters), ``X`` (the continuous states, in the schedule's order) and ``Z`` (the
discrete states). A port is a slice ``(offset, size)`` of ``S``; the same list is the same
slice, so an aliased input costs nothing, as in the interpreted mode.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError


class NoKernel(InputError):
    """A block (or a feature) has no accelerated form: names the block and what is missing."""


@dataclass
class BlockSlots:
    """One block's slices: ``ins`` / ``outs`` as (offset, size) of S per port, in the order
    of its ``port_specs``; ``p``, ``x``, ``z`` as (offset, size) of P, X, Z."""

    name: str
    index: int
    ins: list[tuple[int, int]]
    outs: list[tuple[int, int]]
    p: tuple[int, int]
    x: tuple[int, int]
    z: tuple[int, int]
    kernel: object
    has_output: bool
    has_update: bool


@dataclass
class Layout:
    S: np.ndarray
    P: np.ndarray
    X: np.ndarray
    Z: np.ndarray
    n_out: int                                   # S[:n_out] are the outputs (checked)
    slot_of: dict[int, tuple[int, int]]          # id(list) -> (offset, size)
    blocks: dict[str, BlockSlots]
    lists: list[tuple[list, int]] = field(default_factory=list)   # (list, offset) of S
    zlists: list[tuple[list, int]] = field(default_factory=list)
    xlists: list[tuple[list, int]] = field(default_factory=list)

    def push(self) -> None:
        """Copy the Python lists into the arrays (after initialize)."""
        for lst, off in self.lists:
            self.S[off:off + len(lst)] = lst
        for lst, off in self.zlists:
            self.Z[off:off + len(lst)] = lst
        for lst, off in self.xlists:
            self.X[off:off + len(lst)] = lst

    def pull(self) -> None:
        """Copy the arrays back into the Python lists (after a chunk)."""
        for lst, off in self.lists:
            lst[:] = self.S[off:off + len(lst)].tolist()
        for lst, off in self.zlists:
            lst[:] = self.Z[off:off + len(lst)].tolist()
        for lst, off in self.xlists:
            lst[:] = self.X[off:off + len(lst)].tolist()


def missing_kernel(node) -> str | None:
    """Why ``node`` cannot run compiled (None: it can)."""
    blk = node.block
    k = type(blk).kernel
    where = f"{node.where}: " if node.where else ""
    if k is None:
        return f"{where}block '{node.name}' ({node.type_name}) has no kernel form"
    if blk.kernel_data() is None:
        why = blk.kernel_refusal() or "not with these parameters"
        return f"{where}block '{node.name}' ({node.type_name}) has no kernel form: {why}"
    if node.has_output and k.output is None or node.has_update and k.update is None or \
            node.n_states and k.derivatives is None:
        return (f"{where}block '{node.name}' ({node.type_name}): its kernel lacks a function "
                f"it needs")
    return None


def build_layout(model, sch) -> Layout:
    """The arrays and slices of ``sch`` (a Schedule after bind_tasks); raises NoKernel."""
    for node in model.nodes.values():
        why = missing_kernel(node)
        if why:
            raise NoKernel(why)
    slot_of: dict[int, tuple[int, int]] = {}
    lists: list[tuple[list, int]] = []
    n = 0
    for buf in sch.out_buffers.values():
        slot_of[id(buf)] = (n, len(buf))
        lists.append((buf, n))
        n += len(buf)
    n_out = n
    for buf in sch.in_buffers.values():
        if id(buf) not in slot_of:
            slot_of[id(buf)] = (n, len(buf))
            lists.append((buf, n))
            n += len(buf)
    xoff: dict[str, int] = {}
    nx = 0
    xlists = []
    for node, x in sch.states:
        xoff[node.name] = nx
        xlists.append((x, nx))
        nx += len(x)
    P: list[float] = []
    Z: list[float] = []
    zlists = []
    blocks: dict[str, BlockSlots] = {}
    for i, (name, node) in enumerate(model.nodes.items()):
        blk = node.block
        p, z = blk.kernel_data()
        ins, outs = blk.port_specs()
        po, zo = len(P), len(Z)
        P.extend(p)                      # np.array below makes them float64
        zlists.append((z, zo))
        Z.extend(z)
        blocks[name] = BlockSlots(
            name, i, [slot_of[id(getattr(blk, q.name))] for q in ins],
            [slot_of[id(getattr(blk, q.name))] for q in outs], (po, len(p)),
            (xoff.get(name, 0), len(blk.x) if name in xoff else 0), (zo, len(z)),
            type(blk).kernel, node.has_output, node.has_update)
    arr = lambda v, m: np.array(v, dtype=np.float64) if v else np.zeros(m)  # noqa: E731
    lay = Layout(np.zeros(max(n, 1)), arr(P, 1), np.zeros(max(nx, 1)), arr(Z, 1), n_out,
                 slot_of, blocks, lists, zlists, xlists)
    lay.push()
    return lay
