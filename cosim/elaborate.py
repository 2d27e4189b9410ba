"""Validation before any step runs: a DiagramSpec becomes a checked :class:`Model`.

Every problem is collected (with file:line:column and a hint) and raised once as a
DiagramError: unknown block types and parameters (with did-you-mean), bad parameter values,
sample times, unknown ports, size and unit mismatches, inputs left unconnected or driven
twice, and algebraic loops the diagram does not allow (see :mod:`cosim.graph`).
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

from .block import BASE, CONTINUOUS, Block

from .diagram import MAX_PORT_SIZE, MAX_STEPS, ConnectionSpec, DiagramSpec, SignalSpec, step_count
from .errors import DiagramError, ParameterError, Problem
from .graph import Loop, describe_loop, find_loops, loop_allowed
from .instance import coerce_params, instantiate
from .model import Model, Node, Wire
from .registry import Registry, default_registry, with_modules
from .yamlsrc import KEY


def elaborate(spec: DiagramSpec, registry: Registry | None = None) -> Model:
    """Check ``spec`` completely and return the Model; raise DiagramError with all problems."""
    reg = with_modules(spec, registry or default_registry())  # issue 10: ``modules:``
    P: list[Problem] = list(spec.problems)
    nodes = _make_nodes(spec, reg, P)
    conns, blocked = _check_endpoints(spec, nodes, P)
    _resolve_sizes(spec, nodes, conns, P)
    wires = _make_wires(spec, nodes, conns, P, blocked)
    _check_states(nodes, P)
    loops = []
    if not P:
        loops = _check_loops(spec, nodes, wires, P)
    if spec.simulation.stop_auto:
        _auto_stop_time(spec, nodes, P)
    n_steps, problem = step_count(spec)
    if problem:
        P.append(problem)
    _check_allow(spec, P)
    P.extend(record_plan(spec, nodes)[1])
    P.extend(record_every(spec)[1])
    if P:
        raise DiagramError(P)
    return Model(spec, nodes, wires, loops, n_steps)


def _auto_stop_time(spec: DiagramSpec, nodes, P) -> None:
    """``stop_time: auto``: the longest ``duration`` [s] a block reports (e.g. a reference
    trajectory), plus AUTO_STOP_EXTRA seconds of settling."""
    from .diagram import AUTO_STOP_EXTRA
    durations = []
    for node in nodes.values():
        d = getattr(node.block, "duration", None)
        if isinstance(d, (int, float)) and not isinstance(d, bool) and 0 <= d < float("inf"):
            durations.append(float(d))
    if not durations and len(nodes) < len(spec.blocks):
        return  # a block that failed its own checks may be the one with the duration
    if not durations:
        P.append(Problem("stop_time: auto needs a block that reports a duration (e.g. a "
                         "trajectory)", spec.where("simulation", "stop_time"),
                         hint="give stop_time in seconds"))
        return
    h = spec.simulation.step
    spec.simulation.stop_time = math.ceil((max(durations) + AUTO_STOP_EXTRA) / h - 1e-9) * h
    spec.simulation.stop_auto = False


# -- record: and allow: -----------------------------------------------------------------
@dataclass(frozen=True)
class RecordEntry:
    """One recorded channel as checked: ``indices`` None for the whole port."""

    topic: str
    block: str
    port: str
    indices: tuple[int, ...] | None
    fields: tuple[str, ...]
    signal: SignalSpec


def record_plan(spec: DiagramSpec, nodes: dict[str, Node]) -> tuple[list[RecordEntry], list[Problem]]:
    """The ``record:`` section against the sized ports: the channels it records and every
    problem (unknown signals, topics recorded twice, pose2d/transform2d on fewer than 3
    elements, element selections out of range). ``cosim validate`` and the run use this."""
    P: list[Problem] = []
    out: list[RecordEntry] = []
    seen: set[str] = set()
    for s in spec.record.signals:
        if s.signal is None:
            for name, node in nodes.items():
                for port in node.outputs:
                    _record_entry(out, seen, nodes, name, port, SignalSpec(None), P)
            continue
        ep = s.signal
        node = nodes.get(ep.block)
        if node is None and ep.block in spec.blocks or node is not None and node.unresolved:
            continue   # the block's own problem is reported already
        if node is None or ep.port not in node.outputs:
            have = list(node.outputs) if node else list(nodes)
            close = difflib.get_close_matches(ep.port if node else ep.block, have, n=1)
            P.append(Problem(f"cannot record {ep}: no such output", s.where, block=ep.block,
                             port=ep.port, hint=(f"did you mean '{close[0]}'? " if close else "")
                             + ("outputs: " if node else "blocks: ") + ", ".join(have)))
            continue
        _record_entry(out, seen, nodes, ep.block, ep.port, s, P)
    return out, P


def _record_entry(out, seen, nodes, block, port, s: SignalSpec, P) -> None:
    node = nodes[block]
    n = node.out_sizes.get(port, 1)
    decl = node.outputs[port]
    kind = s.kind
    sel = s.signal.select if s.signal is not None else None
    indices = None
    if sel is not None:
        indices = tuple(sel.resolve(n))
        bad = [i for i in indices if i >= n]
        if bad or not indices:
            P.append(Problem(f"cannot record {s.signal}: index {bad[0] if bad else sel.text} out "
                             f"of range, {block}.{port} has {n} element{'s' * (n != 1)}",
                             s.where, block=block, port=port,
                             hint=f"indices are 0-based: 0 to {n - 1}"))
            return
    suffix = "/" + "_".join(map(str, indices)) if indices is not None else ""
    topic = s.topic or f"/{block.replace('.', '/')}/{port}{suffix}" + ("" if kind == "signal" else f"/{kind}")
    if topic in seen:
        if s.signal is not None:
            P.append(Problem(f"topic {topic!r} recorded twice", s.where,
                             hint="give one of them its own topic: {signal: ..., topic: /name}"))
        return
    width = n if indices is None else len(indices)
    if kind in ("pose2d", "transform2d"):
        if width < 3:
            P.append(Problem(f"'as: {kind}' needs a signal of at least 3 elements [x, y, yaw], "
                             f"{s.signal or f'{block}.{port}'} has {width}", s.where,
                             block=block, port=port))
            return
        if width > 3:   # the first three: x, y, yaw
            indices = (indices or tuple(range(n)))[:3]
            width = 3
    seen.add(topic)
    names = list(decl.elements) if len(decl.elements or ()) == n else None
    given = s.options.get("fields")
    if given and isinstance(given, list) and len(given) == width:
        fields = tuple(str(f) for f in given)
    elif indices is None:
        fields = tuple(names) if names else ("value",) if n == 1 else \
            tuple(f"value[{i}]" for i in range(n))
    else:
        fields = tuple(names[i] if names else f"value[{i}]" for i in indices)
    out.append(RecordEntry(topic, block, port, indices, fields, s))


def record_every(spec: DiagramSpec) -> tuple[int, list[Problem]]:
    """``record.every`` in base steps (1 when not given), or a problem: not a finite whole
    multiple of the step."""
    every = spec.record.every
    h = spec.simulation.step
    if every is None:
        return 1, []
    where = spec.where("record", "every")
    if not math.isfinite(every):
        return 1, [Problem(f"record.every must be a finite number of seconds, got {every}", where)]
    n = every / h
    if not n <= MAX_STEPS:
        return 1, [Problem(f"record.every {every:g} s is more than {MAX_STEPS:.0e} steps of "
                           f"{h:g} s", where)]
    if round(n) < 1 or abs(n - round(n)) > 1e-9 * max(1.0, n):
        return 1, [Problem(f"record.every {every:g} s is not a whole multiple of the step {h:g} s",
                           where, hint=f"use {max(1, round(n)) * h:g} s")]
    return int(round(n)), []


def _check_allow(spec: DiagramSpec, P) -> None:
    """``algebraic_loops: {allow: [[a, b]]}`` names blocks of the diagram."""
    for i, group in enumerate(spec.simulation.loops.allow):
        for j, name in enumerate(group):
            if name not in spec.blocks:
                close = difflib.get_close_matches(name, list(spec.blocks), n=1)
                where = (spec.where("simulation", "algebraic_loops", "allow", i, j)
                         or spec.where("simulation", "algebraic_loops", "allow")
                         or spec.where("simulation"))
                P.append(Problem(f"algebraic_loops allow names no block {name!r}", where,
                                 hint=f"did you mean '{close[0]}'?" if close
                                 else f"blocks: {', '.join(spec.blocks)}"))


# -- blocks and parameters ----------------------------------------------------------------
def _make_nodes(spec: DiagramSpec, reg: Registry, P) -> dict[str, Node]:
    nodes = {}
    for name, bs in spec.blocks.items():
        if bs.type not in reg:
            s = reg.suggest(bs.type)
            P.append(Problem(f"unknown block type {bs.type!r}", spec.where("blocks", name, "type"),
                             block=name, hint=(f"did you mean '{s}'? " if s else "")
                             + "`cosim blocks` lists the types"))
            continue
        try:
            cls = reg.get(bs.type)
        except Exception as exc:  # a plugin that fails to import
            P.append(Problem(f"block type {bs.type!r} cannot be loaded: {exc}", bs.where,
                             block=name))
            continue
        values = _coerce(spec, name, bs, cls, P)
        if values is None:
            continue
        try:
            block = instantiate(cls, name, values)
            ins, outs = block.port_specs()
        except ParameterError as exc:
            where = bs.param_where.get(exc.param) if exc.param else None
            P.append(Problem(_param_msg(exc), where or bs.where, block=name, hint=exc.hint))
            continue
        except DiagramError as exc:
            P.extend(exc.problems)
            continue
        node = Node(name, block, bs.type, {p.name: p for p in ins}, {p.name: p for p in outs},
                    where=bs.where)
        _sample_time(spec, node, block, bs.sample_time, P)
        nodes[name] = node
    return nodes


def _param_msg(exc: ParameterError) -> str:
    return f"parameter '{exc.param}' {exc}" if exc.param else str(exc)


def _coerce(spec, name, bs, cls, P) -> dict | None:
    """Typed parameter values, or None after reporting each problem where it is written."""
    values, problems = coerce_params(cls, bs.params, type_name=bs.type)
    for prob in problems:
        if prob.unknown:
            where = bs.param_where.get((prob.param, KEY), bs.param_where.get(prob.param, bs.where))
        elif prob.param in bs.params:
            where = bs.param_where.get(prob.param, bs.where)
        else:  # a required parameter left out
            where = bs.where
        P.append(Problem(prob.message, where, block=name, hint=prob.hint))
    return None if problems else values


def _sample_time(spec: DiagramSpec, node: Node, block: Block, raw, P) -> None:
    """The diagram's sample_time, else the block's own (which check() may have set)."""
    h = spec.simulation.step
    where = spec.where("blocks", node.name, "sample_time") or node.where
    value = block.sample_time if raw is None else raw
    period, offset = value, 0.0
    if isinstance(value, list):
        if len(value) != 2:
            P.append(Problem("sample_time is a period or [period, offset]", where, block=node.name))
            return
        period, offset = value
    if isinstance(period, bool) or not isinstance(period, (int, float)) or \
            isinstance(offset, bool) or not isinstance(offset, (int, float)):
        P.append(Problem(f"sample_time must be a number of seconds, got {value!r}", where,
                         block=node.name, hint="0 = continuous, e.g. 0.01 = every 10 ms"))
        return
    if period == CONTINUOUS and offset == 0:
        node.continuous, node.period, node.offset = True, 1, 0
        return
    if period == BASE:
        node.continuous, node.period, node.offset = False, 1, 0
        return
    if not (math.isfinite(period) and math.isfinite(offset)):
        P.append(Problem(f"sample_time must be a finite number of seconds, got {value!r}", where,
                         block=node.name, hint="0 = continuous, e.g. 0.01 = every 10 ms"))
        return
    if period < 0 or offset < 0:
        P.append(Problem(f"sample_time {value!r} must not be negative", where, block=node.name))
        return
    n = period / h
    if not n <= MAX_STEPS:
        P.append(Problem(f"sample_time {period:g} s is more than {MAX_STEPS:.0e} steps of "
                         f"{h:g} s", where, block=node.name))
        return
    if round(n) < 1 or abs(n - round(n)) > 1e-9 * max(1.0, n):
        P.append(Problem(f"sample_time {period:g} s is not a whole multiple of the step {h:g} s",
                         where, block=node.name,
                         hint=f"use {max(1, round(n)) * h:g} s or change simulation.step"))
        return
    m = offset / h
    if not m < n or abs(m - round(m)) > 1e-9 * max(1.0, m) or round(m) >= round(n):
        P.append(Problem(f"sample_time offset {offset:g} s must be a whole multiple of the step "
                         f"and less than the period", where, block=node.name))
        return
    node.continuous, node.period, node.offset = False, int(round(n)), int(round(m))


# -- connections --------------------------------------------------------------------------
def _check_endpoints(spec, nodes, P) -> tuple[list[ConnectionSpec], set]:
    """Connections whose both ends exist; and the inputs driven from a block that failed its
    own checks (their 'not connected' would only repeat that block's problem)."""
    ok = []
    blocked: set[tuple[str, str]] = set()
    for c in spec.connections:
        good = True
        for ep, side in ((c.src, "src"), (c.dst, "dst")):
            if ep.block not in spec.blocks:
                close = difflib.get_close_matches(ep.block, list(spec.blocks), n=1)
                P.append(Problem(f"no block named {ep.block!r}", c.where,
                                 hint=f"did you mean '{close[0]}'?" if close else
                                 "declare it under blocks:"))
                good = False
                continue
            node = nodes.get(ep.block)
            if node is None:
                good = False  # its own problem is already reported
                blocked.add((c.dst.block, c.dst.port))
                continue
            mine = node.outputs if side == "src" else node.inputs
            other = node.inputs if side == "src" else node.outputs
            if ep.port not in mine:
                what = "output" if side == "src" else "input"
                custom = getattr(node.block, "hint_for_port", None)
                custom = custom(ep.port, side == "dst") if custom else None
                if custom:
                    hint = custom
                elif ep.port in other:
                    hint = (f"'{ep.port}' is an {'input' if side == 'src' else 'output'} of "
                            f"{node.type_name}; connections go output -> input")
                else:
                    close = difflib.get_close_matches(ep.port, list(mine), n=1)
                    hint = (f"did you mean '{close[0]}'? " if close else "") + \
                        f"{node.type_name} {what}s: {', '.join(mine) or 'none'}"
                P.append(Problem(f"{node.type_name} has no {what} {ep.port!r}", c.where,
                                 block=ep.block, port=ep.port, hint=hint))
                good = False
        if good:
            ok.append(c)
        else:
            blocked.add((c.dst.block, c.dst.port))
    return ok, blocked


def _resolve_sizes(spec, nodes, conns, P) -> None:
    """Resolve every port size: inputs from their drivers, outputs from resolve_sizes."""
    drivers: dict[tuple[str, str], list[ConnectionSpec]] = {}
    for c in conns:
        drivers.setdefault((c.dst.block, c.dst.port), []).append(c)
    pending = set(nodes)
    partial = False  # after a deadlock: guess unknown inherited sizes from sibling inputs
    while pending:
        progress = False
        for name in sorted(pending):
            sizes = _input_sizes(nodes, name, drivers, P, guess=partial)
            if sizes is None:
                continue
            node = nodes[name]
            try:
                node.in_sizes = sizes
                node.out_sizes = dict(node.block.resolve_sizes(dict(sizes)))
            except ParameterError as exc:
                bs = spec.blocks[name]
                P.append(Problem(_param_msg(exc), bs.param_where.get(exc.param) or bs.where,
                                 block=name, hint=exc.hint))
                node.out_sizes = {p: 1 for p in node.outputs}
            _limit_sizes(spec, node, P)
            _check_unit_lengths(spec, node, P)
            pending.discard(name)
            progress = True
            partial = False
        if not progress:
            if partial:
                break
            partial = True
    for name in sorted(pending):
        P.append(Problem("cannot infer the size of its inputs (a loop of size-inheriting blocks)",
                         nodes[name].where, block=name,
                         hint="give one block in the loop an explicit size"))
        nodes[name].unresolved = True


def _check_unit_lengths(spec, node, P) -> None:
    """A per-element unit tuple has one unit per element of the resolved size."""
    for ports, sizes in ((node.inputs, node.in_sizes), (node.outputs, node.out_sizes)):
        for pname, port in ports.items():
            n = sizes.get(pname)
            if isinstance(port.unit, tuple) and isinstance(n, int) and len(port.unit) != n:
                P.append(Problem(f"port {pname!r} declares {len(port.unit)} units "
                                 f"{port.unit} for {n} element(s)", spec.blocks[node.name].where,
                                 block=node.name, port=pname,
                                 hint="give one unit per element, or one unit for all"))


def _limit_sizes(spec, node, P) -> None:
    """Refuse ports larger than MAX_PORT_SIZE before any buffer is allocated."""
    for sizes in (node.in_sizes, node.out_sizes):
        for port, n in sizes.items():
            if not isinstance(n, int) or not 0 <= n <= MAX_PORT_SIZE:
                P.append(Problem(f"port size {n} is out of range (0 .. {MAX_PORT_SIZE})",
                                 spec.blocks[node.name].where, block=node.name, port=port,
                                 hint="check the size parameters"))
                sizes[port] = 1


def _input_sizes(nodes, name, drivers, P, guess: bool) -> dict[str, int] | None:
    """Sizes of a block's inputs, or None while a driver's size is still unknown."""
    node = nodes[name]
    sizes: dict[str, int] = {}
    unknown = []
    for pname, port in node.inputs.items():
        declared = node.block.declared_input_size(port)
        if declared is not None:
            sizes[pname] = declared
            continue
        cs = drivers.get((name, pname), [])
        if not cs:
            sizes[pname] = 1
            continue
        if any(c.dst.select for c in cs):
            sels = [c.dst.select for c in cs]
            if not all(s and (s.indices is not None or s.stop is not None) for s in sels):
                P.append(Problem(f"input {pname!r} takes its size from its driver: "
                                 "select its elements explicitly", cs[0].where,
                                 block=name, port=pname, hint="e.g. [0:2] or [0,1]"))
                sizes[pname] = 1
                continue
            sizes[pname] = max(i for s in sels for i in s.resolve(0)) + 1
            continue
        c = cs[0]
        src = nodes[c.src.block]
        if c.src.port not in src.out_sizes:
            unknown.append(pname)
            continue
        sizes[pname] = _selected_size(c.src.select, src.out_sizes[c.src.port])
    if unknown:
        if not guess or not sizes:
            return None
        first = next(iter(sizes.values()))
        for pname in unknown:
            sizes[pname] = first
        sizes = {p: sizes[p] for p in node.inputs}
    return sizes


def _selected_size(sel, size: int) -> int:
    return size if sel is None else len(sel.resolve(size))


def _make_wires(spec, nodes, conns, P, blocked: set) -> list[Wire]:
    wires = []
    driven: dict[tuple[str, str], dict[int, ConnectionSpec]] = {}
    for c in conns:
        src, dst = nodes[c.src.block], nodes[c.dst.block]
        if src.unresolved or dst.unresolved:
            driven.setdefault((c.dst.block, c.dst.port), {}).setdefault(-1, c)
            continue
        ssize = src.out_sizes.get(c.src.port, 1)
        dsize = dst.in_sizes.get(c.dst.port, 1)
        sidx = c.src.select.resolve(ssize) if c.src.select else list(range(ssize))
        didx = c.dst.select.resolve(dsize) if c.dst.select else list(range(dsize))
        bad = [i for i in sidx if i >= ssize]
        if bad:
            P.append(Problem(f"element {bad[0]} selected from {c.src} but the port has "
                             f"{ssize} element(s) (0-based)", c.where, block=c.src.block,
                             port=c.src.port))
            continue
        bad = [i for i in didx if i >= dsize]
        if bad:
            P.append(Problem(f"element {bad[0]} of {c.dst} selected but the input has "
                             f"{dsize} element(s) (0-based)", c.where, block=c.dst.block,
                             port=c.dst.port))
            continue
        seen = driven.setdefault((c.dst.block, c.dst.port), {})
        clash = [i for i in didx if i in seen]
        if clash:
            first = seen[clash[0]]
            P.append(Problem(f"input {c.dst.port!r} is driven twice: by {first.src} "
                             f"({first.where}) and by {c.src}", c.where, block=c.dst.block,
                             port=c.dst.port, hint="remove one of the connections"))
            continue
        for i in didx:
            seen[i] = c
        if len(sidx) != len(didx):
            P.append(Problem(f"size mismatch: {c.src} has {len(sidx)} element(s), {c.dst} "
                             f"expects {len(didx)}", c.where, block=c.dst.block, port=c.dst.port,
                             hint="select elements, e.g. src.y[0:2], or use mux/demux"))
            continue
        su_all = src.outputs[c.src.port].units(ssize)
        du_all = dst.inputs[c.dst.port].units(dsize)
        ubad = [(i, j, su_all[i], du_all[j]) for i, j in zip(sidx, didx)
                 if su_all[i] is not None and du_all[j] is not None
                 and _unit(su_all[i]) != _unit(du_all[j])]
        if ubad:
            i, j, su, du = ubad[0]
            # name the element on a side whose units differ per element
            sname = "" if len(set(su_all)) == 1 else \
                f" element {_element(src.outputs[c.src.port], i)}"
            dname = "" if len(set(du_all)) == 1 else \
                f" element {_element(dst.inputs[c.dst.port], j)}"
            P.append(Problem(f"unit mismatch: {c.src}{sname} is in {su or 'dimensionless'!s}, "
                             f"{c.dst}{dname} expects {du or 'dimensionless'}", c.where,
                             block=c.dst.block, port=c.dst.port,
                             hint="convert with a gain block (its ports take any unit)"))
            continue
        whole = c.src.select is None and c.dst.select is None and ssize == dsize
        wires.append(Wire(c.src.block, c.src.port, sidx, c.dst.block, c.dst.port, didx,
                          c.where, whole))
    for name, node in nodes.items():
        for pname, port in node.inputs.items():
            got = driven.get((name, pname), {})
            if node.unresolved or -1 in got or (name, pname) in blocked:
                continue
            size = node.in_sizes.get(pname, 1)
            missing = [i for i in range(size) if i not in got]
            if not missing or port.optional:
                continue
            if got:
                P.append(Problem(f"element(s) {missing} of input {pname!r} are not connected",
                                 node.where, block=name, port=pname,
                                 hint=f"connect them, e.g. - src.y -> {name}.{pname}[{missing[0]}]"))
            else:
                P.append(Problem(f"input {pname!r} is not connected", node.where, block=name,
                                 port=pname, hint=f"add a connection '- <block>.<port> -> "
                                 f"{name}.{pname}' or a constant block"))
    return wires


def _element(port, i: int) -> str:
    """Element i of a port for messages: ``1 (y)`` when the port names its elements."""
    return f"{i} ({port.elements[i]})" if i < len(port.elements) else str(i)


def _unit(u: str) -> str:
    u = u.strip()
    return "" if u in ("1", "-") else u.replace("*", " ").replace("  ", " ")


def _check_states(nodes, P) -> None:
    for node in nodes.values():
        try:
            node.n_states = node.block.state_count()
        except (AttributeError, TypeError, ValueError) as exc:
            P.append(Problem(f"cannot size the continuous state: {exc}", node.where,
                             block=node.name))
            continue
        if node.n_states and not node.continuous:
            P.append(Problem("a block with continuous states cannot have a discrete sample time",
                             node.where, block=node.name,
                             hint="remove sample_time (continuous blocks run every step)"))


def _check_loops(spec, nodes, wires, P) -> list[Loop]:
    allowed = []
    policy = spec.simulation.loops
    for loop in find_loops(nodes, wires):
        if loop_allowed(loop.blocks, policy):
            allowed.append(loop)
            continue
        w = loop.edges[0].where if loop.edges else None
        names = ", ".join(loop.blocks)
        P.append(Problem(f"algebraic loop: {describe_loop(loop)}", w,
                         hint=f"break it with a unit_delay (or a block without feedthrough), or "
                         f"allow it: simulation: {{algebraic_loops: {{mode: solve}}}} for the "
                         f"whole diagram, or algebraic_loops: {{allow: [[{names}]]}}"))
    return allowed
