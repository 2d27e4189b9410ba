"""The source of one diagram's compiled chunk function (a Python module numba compiles).

``run(k0, k1, last, h, every, S, P, X, Z, W, REC, CAP, PHG, LS)`` executes major steps
k0..k1-1 exactly as :mod:`cosim.master` does: the outputs of the blocks due at the step's
phase (gathers, kernels, algebraic loops), the NaN/Inf check of every output, the capture
of the recorded values into ``REC`` (a row per recorded step: k, then ``S[CAP]``), the
updates, then the solver's stages from the method's :class:`~cosim.solvers.Tableau` (the
continuous blocks re-evaluated at every stage, summed in the interpreter's order). It
returns ``(status, k, rows)``: status 0 (done), 1 (an output is not finite at step k) or
2 + i (algebraic loop i did not converge at step k; its residual is in ``LS[i, 0]``).

Every port, state and parameter slice is a borrowed view (:mod:`.borrow`), made once per
chunk call: passing it to a kernel costs no reference count.

Parameters and states are arguments, never constants of the source (``PO`` / ``ZO`` hold
each block's parameter and discrete-state offsets, so a parameter that sizes a table, such
as a noise table's run length, is no structure either): the source depends only on the
diagram's structure, so one compiled module serves every parameter set.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..graph import tear_ports
from ..solvers import tableau
from .layout import Layout
from .loopsolve import MEMORY, tear_source, work_size, work_sizes


@dataclass
class LoopItem:
    """An algebraic loop solved at one place of the schedule (its own Jacobian state)."""

    index: int
    label: str
    sweep: list[str]
    tear: list[tuple[int, int]]     # S slices of the tear outputs


class Source:
    def __init__(self):
        self.lines: list[str] = []
        self.kernels: dict[object, str] = {}      # function -> local name

    def emit(self, indent: int, text: str) -> None:
        self.lines.append("    " * indent + text)

    def kernel(self, fn) -> str:
        if fn not in self.kernels:
            self.kernels[fn] = f"K{len(self.kernels)}_{fn.__name__}"
        return self.kernels[fn]


def sequences(model, plan, sch, loops_out: list[LoopItem], lay: Layout):
    """Per distinct due set, the output items (block names or LoopItems) in order, as
    :func:`cosim.schedule.bind_tasks` flattens them; and the stage (minor) items."""
    nodes = model.nodes

    def has_task(name):
        node = nodes[name]
        return node.has_output or any(plan.inputs[(name, p)].wires for p in node.inputs)

    def unit_items(unit, due, tag):
        if isinstance(unit, str):
            return [(unit, unit)] if due(nodes[unit]) and has_task(unit) else []
        sweep = [m for m in plan.sweeps[id(unit)] if due(nodes[m])]
        if not sweep:
            return []
        tear = tear_ports(unit, sweep, nodes, model.wires)
        members = [m for m in sweep if has_task(m)]
        if not tear:
            return [(m, m) for m in members]
        item = LoopItem(len(loops_out), ", ".join(unit.blocks) + tag, members,
                        [lay.slot_of[id(sch.out_buffers[pn])] for pn in tear])
        loops_out.append(item)
        return [(None, item)]

    def flatten(due, tag):
        seq: list = []
        for unit in plan.order:
            for owner, item in unit_items(unit, due, tag):
                if seq and owner is not None and seq[-1][0] == owner:
                    continue
                seq.append((owner, item))
        return [it for _, it in seq]

    groups: dict[tuple, int] = {}
    outs, upds = [], []
    for due in plan.phases:
        if due not in groups:
            members = set(due)
            groups[due] = len(outs)
            outs.append(flatten(lambda n: n.name in members, ""))
            upds.append([n for n in nodes if n in members and nodes[n].has_update])
    phg = [groups[due] for due in plan.phases]
    minor = flatten(lambda n: n.continuous and n.name in plan.staged, " (stage)")
    return outs, upds, minor, phg


def _args(b) -> str:
    return f"p{b.index}, x{b.index}, z{b.index}, u{b.index}, y{b.index}"


def emit_block(src: Source, model, plan, lay: Layout, name: str, indent: int, tv: str) -> None:
    node, b = model.nodes[name], lay.blocks[name]
    for p in node.inputs:
        for w in plan.inputs[(name, p)].wires:
            d0 = lay.slot_of[id(getattr(node.block, p))][0]
            s0 = lay.blocks[w.src].outs[_port_index(model, w.src, w.src_port)][0]
            for di, si in zip(w.dst_idx, w.src_idx):
                src.emit(indent, f"S[{d0 + di}] = S[{s0 + si}]")
    if b.has_output:
        src.emit(indent, f"{src.kernel(b.kernel.output)}({tv}, {_args(b)})")


def _port_index(model, block: str, port: str) -> int:
    return list(model.nodes[block].outputs).index(port)


def emit_items(src, model, plan, lay, items, indent, tv, loop_fns) -> None:
    for it in items:
        if isinstance(it, LoopItem):
            i = it.index
            src.emit(indent, f"if not {loop_fns[i]}(env, {tv}, {', '.join(_work(i))}):")
            src.emit(indent + 1, f"return {2 + it.index}, k, rows")
        else:
            emit_block(src, model, plan, lay, it, indent, tv)


def emit_views(src: Source, lay: Layout, indent: int, names=None) -> None:
    for b in lay.blocks.values():
        if names is not None and b.name not in names:
            continue
        i = b.index
        src.emit(indent, f"p{i} = view(P, PO[{2 * i}], PO[{2 * i + 1}] - PO[{2 * i}])")
        src.emit(indent, f"x{i} = view(X, {b.x[0]}, {b.x[1]})")
        src.emit(indent, f"z{i} = view(Z, ZO[{2 * i}], ZO[{2 * i + 1}] - ZO[{2 * i}])")
        for tag, slots in (("u", b.ins), ("y", b.outs)):
            items = "".join(f"view(S, {o}, {n}), " for o, n in slots)
            src.emit(indent, f"{tag}{i} = ({items})")


def generate(model, plan, sch, lay: Layout, method: str):
    """(module source, kernel functions (the module's KERNELS), loop items, phase groups)."""
    src = Source()
    loops: list[LoopItem] = []
    outs, upds, minor, phg = sequences(model, plan, sch, loops, lay)
    loop_fns = {}
    body = Source()
    body.kernels = src.kernels
    for lp in loops:  # per loop place: its sweep, tear access and solver
        i = lp.index
        loop_fns[i] = f"solve{i}"
        body.emit(0, "@njit(cache=True)")
        body.emit(0, f"def sweep{i}(env, t):")
        body.emit(1, "S, P, X, Z, PO, ZO = env")
        emit_views(body, lay, 1, set(lp.sweep))
        for name in lp.sweep:
            emit_block(body, model, plan, lay, name, 1, "t")
        body.emit(0, "")
        body.lines.append(tear_source(i, lp.tear))
        body.emit(0, f"solve{i} = solver(sweep{i}, read{i}, write{i})")
        body.emit(0, "")
    tab = tableau(method)
    states = bool(sch.states)
    nx = len(lay.X)
    body.emit(0, "@njit(cache=True)")
    body.emit(0, "def run(k0, k1, last, h, every, S, P, X, Z, W, REC, CAP, PHG, LS, PO, ZO):")
    emit_views(body, lay, 1)
    if loops:
        _loop_space(body, loops)
    H = plan.hyperperiod
    body.emit(1, f"X0 = W[0:{nx}]")
    for s in range(tab.stages):
        body.emit(1, f"KS{s} = W[{(s + 1) * nx}:{(s + 2) * nx}]")
        for node, _ in sch.states:
            b = lay.blocks[node.name]
            o = (s + 1) * nx + b.x[0]
            body.emit(1, f"dx{s}_{b.index} = view(W, {o}, {b.x[1]})")
    body.emit(1, "rows = 0")
    body.emit(1, "ncap = CAP.shape[0]")
    body.emit(1, f"n_out = {lay.n_out}")
    body.emit(1, "for k in range(k0, k1):")
    body.emit(2, "t = k * h")
    if len(outs) == 1:
        emit_items(body, model, plan, lay, outs[0], 2, "t", loop_fns)
    else:
        body.emit(2, f"g = PHG[k % {H}]")
        for gi, items in enumerate(outs):
            body.emit(2, f"{'if' if gi == 0 else 'elif'} g == {gi}:")
            body.emit(3, "pass")
            emit_items(body, model, plan, lay, items, 3, "t", loop_fns)
    body.emit(2, "for i in range(n_out):")
    body.emit(3, "v = S[i]")
    body.emit(3, "if v - v != 0.0:")
    body.emit(4, "return 1, k, rows")
    body.emit(2, "if ncap and k % every == 0:")
    body.emit(3, "REC[rows, 0] = k")
    body.emit(3, "for j in range(ncap):")
    body.emit(4, "REC[rows, j + 1] = S[CAP[j]]")
    body.emit(3, "rows += 1")
    body.emit(2, "if k == last:")
    body.emit(3, "break")
    if any(upds):
        for gi, names in enumerate(upds):
            cond = "if True:" if len(upds) == 1 else f"{'if' if gi == 0 else 'elif'} g == {gi}:"
            body.emit(2, cond)
            body.emit(3, "pass")
            for name in names:
                b = lay.blocks[name]
                body.emit(3, f"{body.kernel(b.kernel.update)}(t, {_args(b)})")
    if states:
        _stepper(body, model, lay, sch, tab, minor, loop_fns, plan)
    body.emit(1, "return 0, k1, rows")
    head = ["import math", "import numpy as np", "from numba import njit",
            "from cosim.accel.borrow import view",
            "from cosim.accel.loopsolve import solver", ""]
    imports = [f"{name} = KERNELS[{i}]" for i, name in enumerate(src.kernels.values())]
    text = "\n".join(head + imports + [""] + body.lines) + "\n"
    return text, list(src.kernels), loops, phg


def _work(i: int) -> tuple[str, ...]:
    """Names of loop i's state row and work slices in ``run`` (prefixed ``loop``: no clash
    with the blocks' views ``p{b}``, ``x{b}``, ``z{b}``)."""
    return tuple(f"loop{i}_{name}" for name in ("st", "z", "g", "tmp", "hist"))


def _loop_space(body, loops) -> None:
    """Per chunk call: the solvers' env (borrowed views of the arrays), each loop's state row
    of LS and its work space, sliced from one array (no allocation per solve)."""
    whole = ", ".join(f"view({a}, 0, {a}.shape[0])" for a in ("S", "P", "X", "Z", "PO", "ZO"))
    body.emit(1, f"env = ({whole})")
    body.emit(1, "LSW = LS.shape[1]")
    body.emit(1, "LSF = LS.reshape(LS.size)")
    sizes = [sum(n for _, n in lp.tear) for lp in loops]
    body.emit(1, f"WL = np.empty({sum(work_size(n) for n in sizes)})")
    o = 0
    for lp, n in zip(loops, sizes):
        i = lp.index
        st, z, g, tmp, hist = _work(i)
        body.emit(1, f"{st} = view(LSF, {i} * LSW, LSW)")
        ntmp, nhist = work_sizes(n, MEMORY)
        for name, size in ((z, n), (g, n), (tmp, ntmp), (hist, nhist)):
            body.emit(1, f"{name} = view(WL, {o}, {size})")
            o += size


def _stepper(body, model, lay, sch, tab, minor, loop_fns, plan) -> None:
    """The solver step t -> t + h over the flat state X (X0 = X at t, KSs = stage s's
    derivatives), the terms in the order of :func:`cosim.solvers.make_stepper`."""
    nx = len(lay.X)
    body.emit(2, f"for e in range({nx}):")
    body.emit(3, "X0[e] = X[e]")
    for s in range(tab.stages):
        tv = "t" if s == 0 else f"t{s}"
        if s:
            body.emit(2, f"{tv} = t + {tab.c[s]!r} * h")
            _combine(body, nx, tab.stage_terms(s), "h")
            emit_items(body, model, plan, lay, minor, 2, tv, loop_fns)
        for node, _ in sch.states:
            b = lay.blocks[node.name]
            i = b.index
            body.emit(2, f"{body.kernel(b.kernel.derivatives)}({tv}, p{i}, x{i}, z{i}, u{i}, "
                         f"dx{s}_{i})")
    hb = "h"
    if tab.den != 1.0:
        hb = "hb"
        body.emit(2, f"hb = h / {tab.den!r}")
    _combine(body, nx, tab.final_terms(), hb)


def _combine(body, nx, terms, h) -> None:
    rhs = " + ".join(f"{coef!r} * KS{j}[e]" for j, coef in terms) or "0.0"
    body.emit(2, f"for e in range({nx}):")
    body.emit(3, f"X[e] = X0[e] + {h} * ({rhs})")

