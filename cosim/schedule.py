"""From a checked Model to a runnable Schedule, in three named phases.

1. :func:`compile_plan` (needs only the Model; no block state is touched): the evaluation
   order with its allowed loops, the rates (the hyperperiod H, the lcm of the discrete
   periods, and which blocks are due at each phase of it), the blocks re-evaluated at solver
   stages, the one-step delays, and the buffer layout: every output port gets a list; an
   input driven whole by one output *is* that list (no copy per step); any other input gets
   its own list, filled by copying the wired elements before the block runs.
   ``cosim explain`` stops here.
2. :func:`allocate` (before the blocks' ``initialize``, which may capture the lists): the
   lists are made from the layout and bound to the blocks (ports and state lists, with
   :func:`cosim.instance.bind`).
3. :func:`bind_tasks` (after ``initialize``, which may have replaced ``output`` with a
   specialised function): each block's ``output`` / ``update`` *as it is now* goes into
   ready tuples, one per phase of the hyperperiod, plus the tuple of tasks evaluated at
   solver stages; allowed loops become :class:`~cosim.loops.LoopSolver` tasks.

Tasks are bound methods or small closures; the step loop only calls them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

from .errors import DiagramError, Problem
from .graph import Loop, evaluation_order, loop_sweep_order, tear_ports
from .instance import bind
from .loops import LoopSolver
from .model import Model, Node, Wire

MAX_HYPERPERIOD = 100_000

PortKey = tuple  # (block, port)


@dataclass(frozen=True)
class InputLayout:
    """Where an input's list comes from: an output's own list (``alias``), or a list of
    ``size`` elements (``default`` until written) that ``wires`` copy into."""

    size: int
    default: float = 0.0
    alias: PortKey | None = None
    wires: tuple[Wire, ...] = ()


@dataclass
class Plan:
    """What :func:`compile_plan` produces: everything decided from the Model alone."""

    order: list                          # block names and Loops, in evaluation order
    hyperperiod: int                     # H: the due sets repeat every H major steps
    phases: list[tuple[str, ...]]        # per phase of H: the blocks due (sorted names)
    staged: set[str]                     # continuous blocks re-evaluated at solver stages
    sweeps: dict[int, list[str]]         # id(loop) -> its blocks in one sweep
    outputs: dict[PortKey, int]          # output port -> size
    inputs: dict[PortKey, InputLayout]   # input port -> layout
    delays: list[str] = field(default_factory=list)  # human-readable one-step delays


@dataclass
class Schedule:
    """The runnable schedule: the plan, its lists (from :func:`allocate`) and its tasks (from
    :func:`bind_tasks`)."""

    plan: Plan
    out_buffers: dict[PortKey, list]
    in_buffers: dict[PortKey, list]
    states: list[tuple[Node, list]]      # continuous nodes and their state lists
    # filled by bind_tasks() after the blocks' initialize:
    outputs: list[tuple] = field(default_factory=list)   # per phase: output tasks
    updates: list[tuple] = field(default_factory=list)   # per phase: update tasks
    minor: tuple = ()                                    # tasks evaluated at solver stages
    loops: list[LoopSolver] = field(default_factory=list)

    @property
    def order(self) -> list:
        return self.plan.order

    @property
    def hyperperiod(self) -> int:
        return self.plan.hyperperiod

    @property
    def delays(self) -> list[str]:
        return self.plan.delays


# -- phase 1: compile ---------------------------------------------------------------------
def compile_plan(model: Model) -> Plan:
    """Order, loops, rates and buffer layout of ``model``; raises DiagramError when the
    sample times repeat too rarely to tabulate."""
    nodes = model.nodes
    order = evaluation_order(nodes, model.wires, model.loops)
    H = hyperperiod(nodes)
    interned: dict[tuple, tuple] = {}
    phases = []
    for ph in range(H):
        due = tuple(sorted(n for n, node in nodes.items() if is_due(node, ph)))
        phases.append(interned.setdefault(due, due))
    sweeps = {id(lp): loop_sweep_order(lp, nodes, model.wires) for lp in model.loops}
    outputs, inputs = _layout(model)
    return Plan(order, H, phases, minor_set(model), sweeps, outputs, inputs, _delays(model))


def is_due(node: Node, phase: int) -> bool:
    """The block runs at this phase (continuous blocks run at every step)."""
    return node.continuous or (phase - node.offset) % node.period == 0


def hyperperiod(nodes) -> int:
    """The lcm of the discrete periods (in base steps)."""
    H = 1
    for n in nodes.values():
        if not n.continuous:
            H = H * n.period // math.gcd(H, n.period)
    if H > MAX_HYPERPERIOD:
        raise DiagramError(Problem(
            f"the sample times repeat only every {H} steps (more than {MAX_HYPERPERIOD})",
            hint="use sample times that are multiples of each other"))
    return H


def minor_set(model: Model) -> set[str]:
    """Continuous blocks whose outputs the state derivatives need at solver stages."""
    nodes = model.nodes
    into: dict[str, list[str]] = {n: [] for n in nodes}
    for w in model.wires:
        into[w.dst].append(w.src)
    need: set[str] = set()
    stack = [n for n, node in nodes.items() if node.n_states]
    while stack:
        n = stack.pop()
        if n in need or not nodes[n].continuous:
            continue
        need.add(n)
        stack.extend(into[n])
    return need


def _layout(model: Model) -> tuple[dict[PortKey, int], dict[PortKey, InputLayout]]:
    outputs = {(n, p): node.out_sizes.get(p, 1) for n, node in model.nodes.items()
               for p in node.outputs}
    by_dst: dict[PortKey, list[Wire]] = {}
    for w in model.wires:
        by_dst.setdefault((w.dst, w.dst_port), []).append(w)
    inputs: dict[PortKey, InputLayout] = {}
    for n, node in model.nodes.items():
        for p, port in node.inputs.items():
            ws = by_dst.get((n, p), [])
            size = node.in_sizes.get(p, 1)
            if len(ws) == 1 and ws[0].whole:
                inputs[(n, p)] = InputLayout(size, alias=(ws[0].src, ws[0].src_port))
            else:
                inputs[(n, p)] = InputLayout(size, float(port.default), wires=tuple(ws))
    return outputs, inputs


def _delays(model: Model) -> list[str]:
    """Where a signal reaches its consumer one step (or one sample) late, and why."""
    return [text for _, _, text in wire_delays(model)]


def wire_delays(model: Model) -> list[tuple[Wire, str, str]]:
    """Each late signal as ``(wire, kind, text)``; kind ``delay`` (the consumer reads it only
    in its update), ``hold`` (a discrete output held for a continuous consumer) or ``rate``
    (a rate change between discrete blocks). ``cosim explain`` prints the texts."""
    out = []
    nodes = model.nodes
    for w in model.wires:
        src, dst = nodes[w.src], nodes[w.dst]
        port = dst.inputs[w.dst_port]
        link = f"{w.src}.{w.src_port} -> {w.dst}.{w.dst_port}"
        if not port.feedthrough and not dst.continuous and dst.has_update:
            out.append((w, "delay", f"{link}: {w.dst} ({dst.type_name}) reads this input only "
                        f"in its update, so it acts on it one sample ({dst.period} step(s)) later"))
        if not src.continuous and dst.continuous:
            out.append((w, "hold", f"{link}: {w.src} is discrete (every {src.period} step(s)); "
                        f"its output is held between samples (zero-order hold), also during "
                        f"solver stages"))
        elif not src.continuous and not dst.continuous and src.period != dst.period:
            out.append((w, "rate", f"{link}: rate change ({src.period} -> {dst.period} steps); "
                        f"the consumer sees the value held since the producer's last sample"))
    return out


# -- phase 2: allocate --------------------------------------------------------------------
def allocate(model: Model, plan: Plan) -> Schedule:
    """Make every port list and state list from the plan and bind them to the blocks."""
    outs = {key: [0.0] * size for key, size in plan.outputs.items()}
    ins = {key: outs[lay.alias] if lay.alias else [lay.default] * lay.size
           for key, lay in plan.inputs.items()}
    for name, node in model.nodes.items():
        bind(node.block, {p: ins[(name, p)] for p in node.inputs},
             {p: outs[(name, p)] for p in node.outputs}, n_states=node.n_states)
    states = [(n, n.block.x) for n in model.nodes.values() if n.n_states]
    return Schedule(plan, outs, ins, states)


# -- phase 3: bind ------------------------------------------------------------------------
def bind_tasks(model: Model, sch: Schedule) -> None:
    """Fill ``sch`` with the per-phase task tuples, taking each block's output/update as it
    is *now* (after initialize, which may have replaced them with specialised functions)."""
    nodes, plan, outs = model.nodes, sch.plan, sch.out_buffers
    tasks = {name: _task(node, _gathers(model, name, sch)) for name, node in nodes.items()}
    late = {name: _gathers(model, name, sch, only_late=True) for name in nodes}
    pol = model.spec.simulation.loops
    loop_solvers: list[LoopSolver] = []

    def unit_tasks(unit, due: Callable[[Node], bool], tag: str) -> list:
        if isinstance(unit, str):
            n = nodes[unit]
            return [(unit, tasks[unit])] if due(n) and tasks[unit] is not None else []
        sweep = [m for m in plan.sweeps[id(unit)] if due(nodes[m])]
        if not sweep:
            return []
        member_tasks = [tasks[m] for m in sweep if tasks[m] is not None]
        tear = [outs[pn] for pn in tear_ports(unit, sweep, nodes, model.wires)]
        if not tear:
            return [(m, tasks[m]) for m in sweep if tasks[m] is not None]
        solver = LoopSolver(", ".join(unit.blocks) + tag, member_tasks, tear, pol.tolerance,
                            pol.max_iterations, pol.method)
        loop_solvers.append(solver)
        return [(None, solver)]

    def flatten(units: list[str | Loop], due, tag) -> tuple:
        seq: list = []
        for unit in units:
            for owner, task in unit_tasks(unit, due, tag):
                if seq and owner is not None and seq[-1][0] == owner:
                    continue  # the same block twice in a row: once is enough
                seq.append((owner, task))
        return tuple(t for _, t in seq)

    out_phases: list[tuple] = []
    upd_phases: list[tuple] = []
    cache: dict[tuple, tuple] = {}
    for due in plan.phases:
        if due not in cache:
            members = set(due)
            o = flatten(plan.order, lambda n: n.name in members, "")
            u = [nodes[n].block.update for n in nodes if n in members and nodes[n].has_update]
            cache[due] = (o, tuple(u))
        o, u = cache[due]
        out_phases.append(o)
        upd_phases.append(u)
    minor = flatten(plan.order, lambda n: n.continuous and n.name in plan.staged, " (stage)")
    # Inputs read only by update/derivatives (not feedthrough) and filled by copying are
    # filled again after every output has been computed, so they see their drivers' values
    # of this step (or stage), exactly as an aliased whole wire does.
    major_late = _late_task([g for gs in late.values() for g in gs])
    minor_late = _late_task([g for n, gs in late.items() if nodes[n].continuous for g in gs])
    if major_late is not None:
        out_phases = [o + (major_late,) for o in out_phases]
    if minor_late is not None:
        minor = minor + (minor_late,)
    sch.outputs, sch.updates, sch.minor, sch.loops = out_phases, upd_phases, minor, loop_solvers


def _gathers(model: Model, name: str, sch: Schedule, *,
             only_late: bool = False) -> list[Callable[[], None]]:
    """The copies that fill a block's own input lists from their drivers (all of them, run
    with its output), or (``only_late``) those of its inputs that are not feedthrough, run
    again once every output of the step or stage is known."""
    out = []
    for p, port in model.nodes[name].inputs.items():
        if only_late and port.feedthrough:
            continue
        for w in sch.plan.inputs[(name, p)].wires:
            out.append(_gather(sch.in_buffers[(name, p)], w.dst_idx,
                               sch.out_buffers[(w.src, w.src_port)], w.src_idx))
    return out


def _gather(dst: list, didx: list[int], src: list, sidx: list[int]) -> Callable[[], None]:
    if len(didx) == 1:
        i, j = didx[0], sidx[0]

        def g() -> None:
            dst[i] = src[j]
        return g
    contiguous = (didx == list(range(didx[0], didx[0] + len(didx))) and
                  sidx == list(range(sidx[0], sidx[0] + len(sidx))))
    if contiguous:
        d0, d1, s0, s1 = didx[0], didx[-1] + 1, sidx[0], sidx[-1] + 1

        def g() -> None:
            dst[d0:d1] = src[s0:s1]
        return g
    pairs = list(zip(didx, sidx))

    def g() -> None:
        for i, j in pairs:
            dst[i] = src[j]
    return g


def _late_task(gathers: list) -> Callable[[float], None] | None:
    """One task running the given gathers (None if there are none)."""
    if not gathers:
        return None
    if len(gathers) == 1:
        g0 = gathers[0]
        return lambda t: g0()
    gs = tuple(gathers)

    def late(t: float) -> None:
        for g in gs:
            g()
    return late


def _task(node: Node, gathers: list):
    """One block's step task: its gathers, then its output (None if it does neither)."""
    has_output = node.has_output
    out = node.block.output
    if not gathers:
        return out if has_output else None
    if len(gathers) == 1:
        g0 = gathers[0]
        if not has_output:
            return lambda t: g0()

        def task(t: float) -> None:
            g0()
            out(t)
        return task

    def task_n(t: float) -> None:
        for g in gathers:
            g()
        if has_output:
            out(t)
    return task_n
