"""What a picture of a diagram shows, from the engine's own analysis (no geometry here).

A :class:`Scene` holds every block (name, type, ports, sample-time class, FMU badge), every
connection (signal size, element selection, one-step delay), the algebraic loops (allowed or
refused) and the validation problems. It is built from the checked Model when the diagram
is valid; a diagram that fails validation is built from its spec and the block types'
declared ports, with the problems attached to the blocks, ports and connections they name.
Rates come from the elaborated nodes, loops from :func:`cosim.graph.find_loops` (through
:func:`cosim.elaborate.elaborate`), delays from :func:`cosim.schedule.wire_delays` (the
texts ``cosim explain`` prints).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from ..diagram import DiagramSpec, load
from ..elaborate import elaborate
from ..errors import DiagramError, Problem
from ..graph import describe_loop, loop_allowed
from ..model import Model
from ..registry import Registry, default_registry
from ..schedule import wire_delays

GROUP_SEPARATOR = "."
"""Hierarchical block names ``group/inner`` (sub-diagrams) are drawn grouped by prefix."""


def group_of(name: str) -> str:
    """The group a block belongs to: its name up to the last separator ('' = top level)."""
    return name.rpartition(GROUP_SEPARATOR)[0]


@dataclass
class PortView:
    name: str
    size: int | None = None      # None: not known (the diagram failed before sizing)
    problem: bool = False


@dataclass
class BlockView:
    name: str
    type: str
    inputs: list[PortView]
    outputs: list[PortView]
    rate: str = "unknown"        # a key of Scene.rates
    badge: str = ""              # e.g. "FMU cs, FMI 2.0"
    loop: int | None = None      # index into Scene.loops
    problems: list[str] = field(default_factory=list)
    group: str = ""


@dataclass
class EdgeView:
    src: str
    src_port: str
    dst: str
    dst_port: str
    label: str = ""              # size and element selection, e.g. "2 [0:2]"
    delay: str = ""              # "", "delay", "hold" or "rate" (cosim explain's delays)
    delay_text: str = ""
    loop: int | None = None
    problem: bool = False


@dataclass
class LoopView:
    blocks: list[str]
    allowed: bool
    text: str


@dataclass
class Scene:
    name: str
    file: str
    blocks: dict[str, BlockView]
    edges: list[EdgeView]
    rates: dict[str, str]        # legend: key -> label, in legend order
    loops: list[LoopView] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)   # located messages, as validate says
    delays: list[str] = field(default_factory=list)

    @property
    def valid(self) -> bool:
        return not self.problems


def build_scene(path: str | Path, overrides: list[str] | None = None, *,
                registry: Registry | None = None, no_modules: bool = False,
                group: Callable[[str], str] = group_of) -> Scene:
    """The scene of the diagram file ``path``. Raises DiagramError only when the file cannot
    be read as a diagram at all (YAML syntax, not a mapping): then there is nothing to draw."""
    reg = registry or default_registry()

    def fresh() -> DiagramSpec:
        spec = load(path, list(overrides or []))
        spec.allow_modules = not no_modules
        return spec

    spec = fresh()
    policy = spec.simulation.loops
    try:
        return _from_model(elaborate(spec, reg), [], policy, group)
    except DiagramError as exc:
        problems = exc.problems
    solved = fresh()   # refused loops: the same diagram with every loop allowed shows them
    solved.simulation.loops = dataclasses.replace(policy, mode="solve")
    try:
        model = elaborate(solved, reg)
    except DiagramError:
        return _from_spec(fresh(), reg, problems, group)
    return _from_model(model, problems, policy, group)


def _rate_key(node) -> str:
    if node.continuous:
        return "continuous"
    return "base" if node.period == 1 and not node.offset else f"d{node.period}o{node.offset}"


def _rate_label(key: str, h: float) -> str:
    if key == "continuous":
        return "continuous"
    if key == "base":
        return f"base step {h:g} s"
    period, offset = (int(v) for v in key[1:].split("o"))
    off = f", offset {offset * h:g} s" if offset else ""
    return f"every {period * h:g} s{off}"


def _rates(keys, h: float) -> dict[str, str]:
    def order(k: str):
        if k == "continuous":
            return (0, 0, 0)
        if k == "base":
            return (1, 0, 0)
        p, o = (int(v) for v in k[1:].split("o"))
        return (2, p, o)
    return {k: _rate_label(k, h) for k in sorted(set(keys), key=order)}


def _indices(idx: list[int], size: int) -> str:
    """'' for the whole port, else '[a:b]' or '[i,j]' (the diagram's selection syntax)."""
    if idx == list(range(size)):
        return ""
    if len(idx) > 1 and idx == list(range(idx[0], idx[-1] + 1)):
        return f"[{idx[0]}:{idx[-1] + 1}]"
    return "[" + ",".join(map(str, idx)) + "]"


def _fmu_badge(node) -> str:
    fmi = getattr(node.block, "fmi", None)
    if not isinstance(fmi, tuple):
        return ""
    return f"FMU {fmi[0]}, FMI {fmi[1]}"


def _from_model(model: Model, problems: list[Problem], policy, group) -> Scene:
    h = model.spec.simulation.step
    blocks = {}
    for name, n in model.nodes.items():
        blocks[name] = BlockView(
            name, n.type_name,
            [PortView(p, n.in_sizes.get(p)) for p in n.inputs],
            [PortView(p, n.out_sizes.get(p)) for p in n.outputs],
            _rate_key(n), _fmu_badge(n), group=group(name))
    edges = []
    for w in model.wires:
        size = len(w.src_idx)
        sel = _indices(w.src_idx, model.nodes[w.src].out_sizes.get(w.src_port, size))
        into = _indices(w.dst_idx, model.nodes[w.dst].in_sizes.get(w.dst_port, size))
        label = f"{size}{sel}" + (f" \u2192 {into}" if into else "")
        edges.append(EdgeView(w.src, w.src_port, w.dst, w.dst_port, label))
    by_wire = {id(w): e for w, e in zip(model.wires, edges)}
    texts = []
    for w, kind, text in wire_delays(model):
        e = by_wire[id(w)]
        if not e.delay or kind == "delay":   # a true one-step delay wins over a hold
            e.delay = kind
        e.delay_text = (e.delay_text + "; " if e.delay_text else "") + text
        texts.append(text)
    loops = []
    for lp in model.loops:   # with mode 'solve' (a refused loop): every loop
        i = len(loops)
        loops.append(LoopView(list(lp.blocks), loop_allowed(lp.blocks, policy),
                              describe_loop(lp)))
        for b in lp.blocks:
            blocks[b].loop = i
        for w, e in zip(model.wires, edges):
            if (w.src, w.src_port) in lp.ports and w.dst in lp.blocks \
                    and model.nodes[w.dst].inputs[w.dst_port].feedthrough:
                e.loop = i
    scene = Scene(model.spec.name, model.spec.file, blocks, edges,
                  _rates((b.rate for b in blocks.values()), h), loops, delays=texts)
    _attach(scene, problems, model.spec)
    return scene


def _from_spec(spec: DiagramSpec, reg: Registry, problems: list[Problem], group) -> Scene:
    """A diagram that cannot be elaborated: blocks with their declared ports, connections as
    written; every port a connection names is shown (unknown ones are marked by problems)."""
    blocks = {}
    for name, bs in spec.blocks.items():
        ins, outs = [], []
        if bs.type in reg:
            try:
                cls = reg.get(bs.type)
                ins = [PortView(p.name) for p in cls.inputs]
                outs = [PortView(p.name) for p in cls.outputs]
            except Exception:   # a type that cannot load: its problem says so
                pass
        badge = ""
        if bs.type == "fmu":   # as written: the FMU itself was not read
            kind, version = bs.params.get("kind", "auto"), bs.params.get("fmi_version", "auto")
            badge = "FMU" + (f" {kind}" if kind != "auto" else "") + \
                (f", FMI {version}" if str(version) != "auto" else "")
        blocks[name] = BlockView(name, bs.type, ins, outs, badge=badge, group=group(name))
    edges = []
    for c in spec.connections:
        for ep, side in ((c.src, "outputs"), (c.dst, "inputs")):
            b = blocks.get(ep.block)
            if b is None:   # an unknown block: drawn so that the connection has an end
                b = blocks[ep.block] = BlockView(ep.block, "?", [], [], group=group(ep.block))
            ports = getattr(b, side)
            if ep.port not in {p.name for p in ports}:
                ports.append(PortView(ep.port))
        sel = f"[{c.src.select.text}]" if c.src.select else ""
        into = f" \u2192 [{c.dst.select.text}]" if c.dst.select else ""
        edges.append(EdgeView(c.src.block, c.src.port, c.dst.block, c.dst.port,
                              (sel + into).strip()))
    scene = Scene(spec.name, spec.file, blocks, edges,
                  {"unknown": "sample time unknown (the diagram is not valid)"})
    _attach(scene, problems, spec)
    return scene


def _attach(scene: Scene, problems: list[Problem], spec: DiagramSpec) -> None:
    """Mark what each problem names: its block, its port, the connection at its location."""
    scene.problems = [str(p) if p.where else f"cosim: {p}" for p in problems]
    conn_where = {}
    for c in spec.connections:
        if c.where is not None:
            conn_where.setdefault((c.where.file, c.where.line), []).append(c)
    for p in problems:
        b = scene.blocks.get(p.block) if p.block else None
        if b is not None:
            b.problems.append(p.message)
            for port in b.inputs + b.outputs:
                if port.name == p.port:
                    port.problem = True
        hits = conn_where.get((p.where.file, p.where.line), []) if p.where else []
        for c in hits:
            for e in scene.edges:
                if (e.src, e.src_port, e.dst, e.dst_port) == (c.src.block, c.src.port,
                                                              c.dst.block, c.dst.port):
                    e.problem = True
        if b is None and not hits and p.where is not None:
            for name, bs in spec.blocks.items():   # a problem located inside a block
                if bs.where is not None and (bs.where.file, bs.where.line) == \
                        (p.where.file, p.where.line):
                    scene.blocks[name].problems.append(p.message)
