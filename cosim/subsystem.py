"""Sub-diagrams: a diagram with declared ``inports``/``outports`` used as a block.

``robot: {type: subsystem, params: {diagram: robot.yaml, robot: $robot}}`` (or a type
registered with ``subsystems: {robot: robot.yaml}``) is replaced, when the diagram is
loaded, by the sub-diagram's blocks named ``robot.plant``, ``robot.motor`` ...; each
connection through an inport or outport becomes a direct connection. Everything after
loading (elaboration, schedule, loops, multi-rate, recording) sees one flat diagram, so a
subsystem costs nothing per step. See docs/subsystems.md.
"""
from __future__ import annotations

import copy
import difflib
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from .diagram import (ConnectionSpec, Endpoint, Selection, SourcedStr, Where,
                      apply_overrides, load_data, merge_param_sources, parse_connections,
                      parse_endpoint, resolve_relative, sourced)
from .errors import DiagramError, Location, Problem
from .yamlsrc import Marks

SUBSYSTEM = "subsystem"
"""The block type of a sub-diagram given by its path (``params: {diagram: ...}``)."""
INTERFACE_KEYS = ("inports", "outports", "subsystems")
_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_BARE = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[\s*([^\]]*)\s*\])?\s*$")


@dataclass
class SubsystemInfo:
    """One included sub-diagram, for ``cosim explain`` and exports."""

    path: str                     # hierarchical name: robot, robot.sensors
    file: str                     # the sub-diagram file
    type: str                     # subsystem, or the registered name
    inports: list[str] = field(default_factory=list)
    outports: dict[str, Endpoint] = field(default_factory=dict)   # -> flat source
    inport_targets: dict[str, list[tuple[Endpoint, Selection | None]]] = field(
        default_factory=dict)   # flat destination, and the inport's elements it takes


def flatten(data: dict, marks: Marks, file: str, overrides=(), texts=None
            ) -> tuple[dict, Marks, dict[str, SubsystemInfo]]:
    """The top diagram with every subsystem replaced by its blocks; raise DiagramError."""
    P: list[Problem] = []
    tree: dict[str, SubsystemInfo] = {}
    if not _has_subsystems(data):
        if overrides:
            apply_overrides(data, marks, list(overrides))
        if isinstance(data, dict) and not data.get("inports"):
            for key in INTERFACE_KEYS:
                data.pop(key, None)
            return data, marks, tree
    labels = [f"--set {o}" for o in overrides]
    data, marks, conns, _ = _level(data, marks, file, list(overrides), labels,
                                   [os.path.abspath(file)], {}, "",
                                   tree, texts if texts is not None else {}, P)
    if P:
        raise DiagramError(P)
    if isinstance(data.get("inports"), (list, dict)) and data["inports"]:
        names = list(data["inports"])
        raise DiagramError(Problem(f"inport {names[0]!r} is not connected: a diagram with "
                                   "inports runs only inside another diagram",
                                   marks.get(("inports",), Location(file)),
                                   hint="include it as {type: subsystem, params: {diagram: "
                                        f"{Path(file).name}}}}} and connect its inports"))
    for key in INTERFACE_KEYS:
        data.pop(key, None)
    _set_connections(data, marks, [c for c in conns if c.dst.block])   # top outports: none
    _rewrite_record(data, tree)
    return data, marks, tree


def _has_subsystems(data) -> bool:
    if not isinstance(data, dict):
        return False
    blocks = data.get("blocks")
    reg = data.get("subsystems")
    return bool(reg) or any(k in data for k in ("inports", "outports")) or isinstance(
        blocks, dict) and any(isinstance(b, dict) and b.get("type") == SUBSYSTEM
                              for b in blocks.values())


def _level(data, marks, file, overrides, labels, chain, registered, prefix, tree, texts, P):
    """Flatten one diagram level: (data, marks, connections, interface problems found)."""
    W = Where(marks, file)
    registered = dict(registered)
    registered.update(_registrations(data, W, P))
    blocks = data.get("blocks")
    if not isinstance(blocks, dict):
        return data, marks, _own_connections(data, W, P, set(), set()), P
    for name in blocks:
        if isinstance(name, str) and not _IDENT.fullmatch(name):
            P.append(Problem(f"block name {name!r} must be an identifier (letters, digits, _); "
                             "dots separate subsystem levels", W.key("blocks", name)))
    subs = {n: b for n, b in blocks.items() if _is_sub(b, registered)}
    if overrides:
        local, fwd = _route_overrides(overrides, labels, subs, data, W, registered, chain)
        apply_overrides(data, marks, [o for o, _ in local], labels=[lb for _, lb in local])
        blocks = data.get("blocks") or {}
        subs = {n: b for n, b in blocks.items() if _is_sub(b, registered)}
    else:
        fwd = {}
    params = data.get("parameters") or {}
    out_blocks: dict = {}
    interfaces: dict[str, tuple[dict, dict]] = {}
    for name, b in blocks.items():
        if name not in subs:
            out_blocks[name] = b
            continue
        got = _include(name, b, data, marks, W, params, registered, chain, fwd.get(name, ([], [])),
                       prefix, tree, texts, P)
        if got is None:
            continue
        sub_blocks, sub_marks, ins, outs = got
        for inner, spec in sub_blocks.items():
            out_blocks[f"{name}.{inner}"] = spec
        for k, v in sub_marks.items():
            if k[:1] == ("blocks",) and len(k) > 1:
                marks[("blocks", f"{name}.{k[1]}") + k[2:]] = v
        interfaces[name] = (ins, outs, W.key("blocks", name))
    for name in subs:
        for k in [k for k in marks if k[:2] == ("blocks", name)]:
            del marks[k]
    data["blocks"] = out_blocks
    inports, outports = _ports(data, W, P, prefix)
    conns = _own_connections(data, W, P, set(inports), set(outports))
    conns = _through(conns, interfaces, blocks, W, P)
    return data, marks, conns, P


def _registrations(data, W, P) -> dict[str, Path]:
    reg = data.pop("subsystems", None) or {}
    if not isinstance(reg, dict):
        P.append(Problem("subsystems must map type names to diagram files", W("subsystems"),
                         hint="e.g. subsystems: {robot: subsystems/robot.yaml}"))
        return {}
    out = {}
    for name, path in reg.items():
        if not isinstance(name, str) or not _IDENT.fullmatch(name) or not isinstance(path, str):
            P.append(Problem(f"subsystems: {name!r} must be an identifier naming a .yaml file",
                             W("subsystems", name)))
            continue
        out[name] = resolve_relative(sourced(path, W("subsystems", name)))
    return out


def _is_sub(b, registered) -> bool:
    return isinstance(b, dict) and (b.get("type") == SUBSYSTEM or b.get("type") in registered)


def _sub_path(name, b, W, registered, P) -> Path | None:
    if b.get("type") in registered:
        return Path(os.path.normpath(registered[b["type"]]))
    raw = (b.get("params") or {}) if isinstance(b.get("params"), dict) else {}
    where = W("blocks", name, "params", "diagram")
    d = raw.get("diagram")
    if not isinstance(d, str):
        P.append(Problem("a subsystem needs params: {diagram: FILE.yaml}", W.key("blocks", name),
                         block=name, hint="e.g. robot: {type: subsystem, params: {diagram: "
                                          "subsystems/robot.yaml}}"))
        return None
    return Path(os.path.normpath(resolve_relative(sourced(d, where))))


def _peek_blocks(path: Path | None) -> set[str]:
    try:
        data, _, _ = load_data(path, [])
    except (DiagramError, OSError, TypeError):
        return set()
    b = data.get("blocks") if isinstance(data, dict) else None
    return set(b) if isinstance(b, dict) else set()


def _route_overrides(overrides, labels, subs, data, W, registered, chain):
    """``--set`` items for this level, and those for a subsystem's blocks (forwarded with the
    subsystem's name taken off: ``robot.plant.m=40`` -> ``plant.m=40`` for ``robot``)."""
    inner = {n: _peek_blocks(_sub_path(n, b, W, registered, [])) for n, b in subs.items()}
    local, fwd = [], {}
    for item, label in zip(overrides, labels):
        key = item.partition("=")[0].strip()
        parts = key.split(".")
        if len(parts) >= 2 and parts[0] in inner and parts[1] in inner[parts[0]]:
            o, lb = fwd.setdefault(parts[0], ([], []))
            o.append(item.split(".", 1)[1])
            lb.append(label)
        else:
            local.append((item, label))
    return local, fwd


def _include(name, b, data, marks, W, params, registered, chain, fwd, prefix, tree, texts, P):
    """The flat blocks (with literal params), marks and interface of subsystem ``name``."""
    where = W.key("blocks", name)
    path = _sub_path(name, b, W, registered, P)
    if path is None:
        return None
    dwhere = W("blocks", name, "params", "diagram") if b.get("type") == SUBSYSTEM else \
        W("blocks", name, "type")
    if str(path) in chain:
        P.append(Problem("subsystem cycle: " + " -> ".join(chain + [str(path)]), dwhere,
                         block=prefix + name, hint="a sub-diagram cannot include itself"))
        return None
    if not path.is_file():
        P.append(Problem(f"sub-diagram {str(path)!r} not found", dwhere, block=prefix + name,
                         hint="paths are relative to the file that names them"))
        return None
    if b.get("sample_time") is not None:
        P.append(Problem("a subsystem has no sample_time of its own", W("blocks", name,
                         "sample_time"), block=prefix + name,
                         hint="set sample_time on the blocks of the sub-diagram"))
    try:
        sdata, smarks, stexts = load_data(path, [])
    except DiagramError as exc:
        P.extend(exc.problems)
        return None
    texts.update(stexts)
    SW = Where(smarks, str(path))
    for k in sdata:
        if k == "modules":
            P.append(Problem("modules: in a sub-diagram is not supported", SW.key(k),
                             block=prefix + name, hint="list it in the top diagram"))
    declared = sdata.get("parameters") or {}
    if not isinstance(declared, dict):
        declared = {}
    raw = b.get("params") or {}
    raw = merge_param_sources(raw, params, ("blocks", name, "params"), W, P, prefix + name)
    sblocks = sdata.get("blocks") if isinstance(sdata.get("blocks"), dict) else {}
    given = {}
    for k, v in raw.items():
        if k == "diagram" and b.get("type") == SUBSYSTEM:
            continue
        if k not in declared:
            have = list(declared)
            close = difflib.get_close_matches(str(k), have + list(sblocks), n=1)
            P.append(Problem(f"subsystem {b.get('type')!r} ({path.name}) has no parameter {k!r}",
                             W.key("blocks", name, "params", k), block=prefix + name,
                             hint=(f"did you mean '{close[0]}'? " if close else "")
                             + f"parameters: {', '.join(have) or 'none'}"))
            continue
        given[k] = _escape(_tag(v, W("blocks", name, "params", k)))
    for k in declared:
        if k in sblocks:
            P.append(Problem(f"{k!r} is both a parameter and a block of the sub-diagram",
                             SW.key("parameters", k), block=prefix + name,
                             hint="rename one: --set robot.NAME must mean one thing"))
    sdata["parameters"] = {**declared, **given}
    sub_prefix = f"{prefix}{name}."
    sdata, smarks, conns, _ = _level(sdata, smarks, str(path), fwd[0], fwd[1],
                                     chain + [str(path)], registered, sub_prefix, tree, texts, P)
    _literal_params(sdata, smarks, str(path), P, sub_prefix)
    ins, outs = _interface(sdata, conns, SW, name, prefix, where, P)
    _set_connections(sdata, smarks, [c for c in conns if c.src.block and c.dst.block])
    inner = {k: v for k, v in (sdata.get("blocks") or {}).items()}
    for c_i, s in enumerate(sdata.get("connections") or []):
        data.setdefault("_inner_connections", []).append(
            (_prefix_text(s, name), smarks.get(("connections", c_i))))
    tree[prefix + name] = SubsystemInfo(
        prefix + name, str(path), b.get("type"), list(ins),
        {o: _prefixed(src, prefix + name) for o, (src, _) in outs.items()},
        {i: [(_prefixed(d, prefix + name), sel) for d, sel, _ in ts] for i, ts in ins.items()})
    return inner, smarks, ins, outs


def _tag(v, where):
    """Strings of a parameter value, remembering the file they are written in."""
    if type(v) is str:
        return sourced(v, where)
    if isinstance(v, dict):
        return {k: _tag(x, where) for k, x in v.items()}
    if isinstance(v, list):
        return [_tag(x, where) for x in v]
    return v


def _escape(v):
    """A resolved value made literal again (``$x`` -> ``$$x``), keeping its folder tag."""
    if isinstance(v, str) and v.startswith("$"):
        out = SourcedStr("$" + v)
        out.base_dir = getattr(v, "base_dir", None)
        return out
    if isinstance(v, dict):
        return {k: _escape(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_escape(x) for x in v]
    return v


def _literal_params(sdata, smarks, file, P, prefix) -> None:
    """Resolve the sub-diagram's ``$refs`` in its own parameter scope (once, at load)."""
    W = Where(smarks, file)
    params = sdata.get("parameters") or {}
    blocks = sdata.get("blocks") or {}
    for name, b in blocks.items():
        if "." in name or not isinstance(b, dict):
            continue          # from a nested subsystem: literal already
        path = ("blocks", name, "params")
        if b.get("params") is None:
            continue
        b["params"] = _escape(merge_param_sources(b["params"], params, path, W, P,
                                                  prefix + name))


def _ports(data, W, P, prefix) -> tuple[list[str], list[str]]:
    """This level's declared inports and outports (names), checked against its blocks."""
    out = []
    blocks = data.get("blocks") or {}
    for key in ("inports", "outports"):
        v = data.get(key) or []
        if isinstance(v, dict):
            v = list(v)
        if not isinstance(v, list) or not all(isinstance(x, str) and _IDENT.fullmatch(x)
                                              for x in v):
            P.append(Problem(f"{key} must be a list of port names", W(key),
                             hint=f"e.g. {key}: [pose, velocity]"))
            v = []
        for i, x in enumerate(v):
            top = x.split(".")[0]
            if top in blocks or any(b.split(".")[0] == x for b in blocks):
                P.append(Problem(f"{x!r} is both an {key[:-1]} and a block", W(key, i),
                                 block=prefix + x, hint="rename the port or the block"))
        out.append(v)
    both = set(out[0]) & set(out[1])
    for x in both:
        P.append(Problem(f"{x!r} is both an inport and an outport", W("outports"),
                         hint="rename one of them"))
    return out[0], out[1]


def _own_connections(data, W, P, inports: set, outports: set) -> list[ConnectionSpec]:
    """This level's connections (bare names are its own inports and outports), and the
    already-flat connections of its subsystems."""
    out = parse_connections(data.get("connections") or [], W, P,
                            lambda t: _endpoint(t, inports, "inport"),
                            lambda t: _endpoint(t, outports, "outport"))
    for text, where in data.pop("_inner_connections", []):
        left, _, right = text.partition("->")
        out.append(ConnectionSpec(parse_endpoint(left), parse_endpoint(right), where))
    return out


def _endpoint(text: str, bare: set, what: str) -> Endpoint:
    m = _BARE.match(text)
    if m and "." not in text:
        if m.group(1) not in bare:
            close = difflib.get_close_matches(m.group(1), sorted(bare), n=1)
            raise ValueError(f"{m.group(1)!r} is no {what} of this diagram"
                             + (f"; did you mean '{close[0]}'?" if close else
                                f" (declare it under {what}s:, or write block.port)"))
        sel = parse_endpoint(f"x.x[{m.group(2)}]").select if m.group(2) is not None else None
        return Endpoint("", m.group(1), sel)
    return parse_endpoint(text)


def _interface(sdata, conns, SW, name, prefix, where, P):
    """inport -> [(inner destination, selection of the inport)], outport -> (inner source)."""
    inports, outports = sdata.get("inports") or [], sdata.get("outports") or []
    ins: dict[str, list] = {p: [] for p in inports}
    outs: dict[str, tuple] = {}
    for c in conns:
        if not c.src.block and not c.dst.block:
            P.append(Problem(f"inport {c.src.port!r} connected straight to outport "
                             f"{c.dst.port!r}", c.where, block=prefix + name,
                             hint="pass it through a block (e.g. a gain of 1)"))
        elif not c.src.block:
            ins[c.src.port].append((c.dst, c.src.select, c.where))
        elif not c.dst.block:
            if c.dst.select is not None:
                P.append(Problem(f"outport {c.dst.port!r} is driven whole: select at the source",
                                 c.where, block=prefix + name))
            elif c.dst.port in outs:
                P.append(Problem(f"outport {c.dst.port!r} is driven twice", c.where,
                                 block=prefix + name, hint="an outport has one source"))
            else:
                outs[c.dst.port] = (c.src, c.where)
    for o in outports:
        if o not in outs:
            P.append(Problem(f"outport {o!r} of subsystem {prefix + name!r} is not driven",
                             SW("outports"), block=prefix + name,
                             hint=f"add a connection: - BLOCK.PORT -> {o}"))
    for i in inports:
        if not ins[i]:
            P.append(Problem(f"inport {i!r} of subsystem {prefix + name!r} drives nothing",
                             SW("inports"), block=prefix + name,
                             hint=f"add a connection: - {i} -> BLOCK.PORT"))
    return ins, outs


def _through(conns: list[ConnectionSpec], interfaces, blocks, W, P) -> list[ConnectionSpec]:
    """Connections into and out of this level's subsystems, made direct."""
    out = []
    driven: dict[tuple[str, str], Location | None] = {}
    for c in conns:
        src = c.src
        if src.block in interfaces:
            ins, outs, _ = interfaces[src.block]
            if src.port not in outs:
                P.append(_no_port(src, outs if src.port not in ins else {}, "outport", c.where))
                continue
            inner, _ = outs[src.port]
            try:
                src = Endpoint(f"{src.block}.{inner.block}", inner.port,
                               compose(inner.select, src.select))
            except ValueError as exc:
                P.append(Problem(str(exc), c.where, block=c.src.block, port=c.src.port))
                continue
        if c.dst.block not in interfaces:
            out.append(ConnectionSpec(src, c.dst, c.where))
            continue
        ins, outs, _ = interfaces[c.dst.block]
        if c.dst.port not in ins:
            P.append(_no_port(c.dst, ins if c.dst.port not in outs else {}, "inport", c.where))
            continue
        key = (c.dst.block, c.dst.port)
        if key in driven and c.dst.select is None:
            P.append(Problem(f"inport {c.dst} is driven twice", c.where, block=c.dst.block,
                             port=c.dst.port, hint=f"first at {driven[key]}"))
            continue
        driven[key] = c.where
        for inner, isel, iwhere in ins[c.dst.port]:
            try:
                if c.dst.select is not None and isel is not None:
                    raise ValueError(f"inport {c.dst}: select its elements outside or inside "
                                     "the subsystem, not both")
                s = Endpoint(src.block, src.port, compose(src.select, isel))
                d = Endpoint(f"{c.dst.block}.{inner.block}", inner.port,
                             compose(inner.select, c.dst.select))
            except ValueError as exc:
                P.append(Problem(str(exc), c.where, block=c.dst.block, port=c.dst.port))
                continue
            out.append(ConnectionSpec(s, d, c.where))
    for name, (ins, _, where) in interfaces.items():
        for port in ins:
            if (name, port) not in driven:
                P.append(Problem(f"inport {name}.{port} is not connected", where,
                                 block=name, port=port,
                                 hint=f"connect it: - SOURCE.PORT -> {name}.{port}"))
    return out


def _no_port(ep: Endpoint, have: dict, what: str, where) -> Problem:
    close = difflib.get_close_matches(ep.port, list(have), n=1)
    return Problem(f"subsystem {ep.block!r} has no {what} {ep.port!r}", where, block=ep.block,
                   port=ep.port, hint=(f"did you mean '{close[0]}'? " if close else "")
                   + f"{what}s: {', '.join(have) or 'none'}")


def compose(first: Selection | None, then: Selection | None) -> Selection | None:
    """``then`` chosen from the elements ``first`` chose (either may be None: all)."""
    if then is None:
        return first
    if first is None:
        return then
    if first.indices is None and first.stop is None:
        if then.indices is None:
            stop = None if then.stop is None else first.start + then.stop
            return Selection(None, first.start + then.start, stop,
                             f"{first.start + then.start}:{'' if stop is None else stop}")
        idx = tuple(first.start + i for i in then.indices)
        return Selection(idx, text=",".join(map(str, idx)))
    base = first.resolve(0)
    picked = then.resolve(len(base))
    if any(i >= len(base) for i in picked):
        raise ValueError(f"element selection [{then.text}] beyond the {len(base)} elements "
                         f"[{first.text}] chooses")
    idx = tuple(base[i] for i in picked)
    return Selection(idx, text=",".join(map(str, idx)))


def _prefixed(ep: Endpoint, prefix: str) -> Endpoint:
    return Endpoint(f"{prefix}.{ep.block}", ep.port, ep.select)


def _prefix_text(text: str, name: str) -> str:
    left, _, right = text.partition("->")
    return f"{name}.{left.strip()} -> {name}.{right.strip()}"


def _set_connections(data, marks, conns: list[ConnectionSpec]) -> None:
    """Write ``conns`` back as connection strings, each with the position it came from."""
    for k in [k for k in marks if k[:1] == ("connections",) and len(k) > 1]:
        del marks[k]
    data["connections"] = [f"{c.src} -> {c.dst}" for c in conns]
    for i, c in enumerate(conns):
        if c.where is not None:
            marks[("connections", i)] = c.where


def _rewrite_record(data, tree: dict[str, SubsystemInfo]) -> None:
    """``record: [robot.pose]`` (a subsystem's outport) records its inner source, on the
    topic ``/robot/pose``."""
    rec = data.get("record")
    sigs = rec.get("signals") if isinstance(rec, dict) else rec if isinstance(rec, list) \
        else None
    if not isinstance(sigs, list):
        return
    for i, s in enumerate(sigs):
        text = s if isinstance(s, str) else s.get("signal") if isinstance(s, dict) else None
        if not isinstance(text, str):
            continue
        try:
            ep = parse_endpoint(text)
        except ValueError:
            continue
        info = tree.get(ep.block)
        if info is None or ep.port not in info.outports:
            continue
        inner = info.outports[ep.port]
        try:
            sel = compose(inner.select, ep.select)
        except ValueError:
            continue
        entry = dict(s) if isinstance(s, dict) else {}
        entry["signal"] = str(Endpoint(inner.block, inner.port, sel))
        if "topic" not in entry:
            suffix = ""
            if ep.select is not None:
                if ep.select.indices is None and ep.select.stop is None:
                    continue          # an open slice: its topic needs the port size
                suffix = "/" + "_".join(map(str, ep.select.resolve(0)))
            kind = entry.get("as", "signal")
            entry["topic"] = "/" + "/".join(ep.block.split(".") + [ep.port]) + suffix + \
                ("" if kind == "signal" else f"/{kind}")
        sigs[i] = entry


def plain(value):
    """``value`` with every :class:`SourcedStr` made a plain ``str`` (for YAML dumps)."""
    if isinstance(value, str):
        return str(value)
    if isinstance(value, dict):
        return {plain(k): plain(v) for k, v in value.items()}
    if isinstance(value, list):
        return [plain(v) for v in value]
    return copy.copy(value)
