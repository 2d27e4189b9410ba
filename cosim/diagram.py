"""The diagram format: reading YAML into a checked :class:`DiagramSpec`.

Top level: ``name``, ``description``, ``extends`` (a base diagram, merged under this one),
``simulation``, ``parameters`` (shared values, referenced from block params as ``$name`` or
``$name.key``), ``blocks``, ``connections`` (``"src.port -> dst.port"``, element selection
``src.y[0:2]``, ``src.y[0,2]``, several destinations ``"a.y -> b.u, c.u"``) and ``record``.
See docs/diagram-format.md; ``cosim schema`` prints the JSON Schema.
"""
from __future__ import annotations

import copy
import difflib
import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from .errors import DiagramError, Location, Problem
from .solvers import METHODS
from .yamlsrc import KEY, Marks, load_file, load_text

TOP_KEYS = ("name", "description", "extends", "modules", "simulation", "parameters", "blocks",
            "connections", "record")
SIM_KEYS = ("step", "stop_time", "solver", "seed", "algebraic_loops", "fmu_isolation",
            "fmu_limits", "mode")
MODES = ("interpreted", "auto", "accelerated")  # docs/accelerated.md
FMU_ISOLATION = ("none", "process")
FMU_LIMITS = ("warn", "fail", "off")
LOOP_KEYS = ("mode", "method", "tolerance", "max_iterations", "allow")
LOOP_METHODS = ("newton", "anderson")
BLOCK_KEYS = ("type", "params", "sample_time", "doc")
RECORD_KEYS = ("signals", "every", "enabled", "chunk_size")
SIGNAL_KEYS = ("signal", "as", "topic", "frame", "parent", "child", "fields")
SOLVERS = tuple(METHODS)  # ("euler", "rk4", "bs3"): the methods cosim.solvers defines
RECORD_KINDS = ("signal", "pose2d", "transform2d")
_NAME = r"[A-Za-z_][A-Za-z0-9_]*"
_PATH = rf"{_NAME}(?:\.{_NAME})*"   # a block inside subsystems: robot.plant
_END = re.compile(rf"^\s*({_PATH})\.({_NAME})\s*(?:\[\s*([^\]]*)\s*\])?\s*$")


@dataclass(frozen=True)
class Selection:
    """Element indices chosen from a vector port (0-based), as written."""

    indices: tuple[int, ...] | None  # None: a slice whose end is the port size
    start: int = 0
    stop: int | None = None
    text: str = ""

    def resolve(self, size: int) -> list[int]:
        if self.indices is not None:
            return list(self.indices)
        stop = size if self.stop is None else self.stop
        return list(range(self.start, stop))


@dataclass(frozen=True)
class Endpoint:
    block: str
    port: str
    select: Selection | None = None

    def __str__(self) -> str:
        sel = f"[{self.select.text}]" if self.select else ""
        return f"{self.block}.{self.port}{sel}"


@dataclass(frozen=True)
class ConnectionSpec:
    src: Endpoint
    dst: Endpoint
    where: Location | None


@dataclass
class LoopPolicy:
    mode: str = "error"
    method: str = "newton"
    tolerance: float = 1e-10
    max_iterations: int = 50
    allow: list[list[str]] = field(default_factory=list)


AUTO_STOP_EXTRA = 1.0
MAX_STEPS = 10**9
"""Most base steps in one run (about 10 h of wall time at 36 us per step)."""
MAX_STEP = 1e6
"""Longest base step [s] (about 11.6 days; its nanoseconds stay exact integers)."""
MAX_PORT_SIZE = 1_000_000
"""Most elements in one port or element selection."""
MAX_INT = 2**53
"""Largest integer accepted where the diagram format wants a number (exact as a float)."""
"""``stop_time: auto`` runs this long [s] past the longest block ``duration`` (settling)."""


@dataclass
class SimulationSpec:
    step: float = 1e-3
    stop_time: float = 10.0
    stop_auto: bool = False  # stop_time: auto (resolved by the validator from block durations)
    solver: str = "rk4"
    seed: int = 0
    loops: LoopPolicy = field(default_factory=LoopPolicy)
    fmu_isolation: str | None = None  # the default of every fmu block's isolate: auto
    fmu_limits: str | None = None     # the default of every fmu block's limits: auto
    mode: str = "interpreted"         # interpreted | auto | accelerated (docs/accelerated.md)


@dataclass
class BlockSpec:
    name: str
    type: str
    params: dict[str, Any]
    sample_time: Any
    where: Location | None
    param_where: dict[str, Location]


@dataclass
class SignalSpec:
    signal: Endpoint | None  # None means "every output"
    kind: str = "signal"
    topic: str | None = None
    options: dict[str, Any] = field(default_factory=dict)
    where: Location | None = None


@dataclass
class RecordSpec:
    signals: list[SignalSpec] = field(default_factory=list)
    every: float | None = None
    enabled: bool = True
    chunk_size: int = 1 << 20


@dataclass
class DiagramSpec:
    name: str
    file: str
    simulation: SimulationSpec
    parameters: dict[str, Any]
    blocks: dict[str, BlockSpec]
    connections: list[ConnectionSpec]
    record: RecordSpec
    texts: dict[str, str] = field(default_factory=dict)
    marks: Marks = field(default_factory=dict)
    problems: list[Problem] = field(default_factory=list)  # found while parsing
    modules: list["ModuleRef"] = field(default_factory=list)  # user blocks (``modules:``)
    allow_modules: bool = True  # False: refuse ``modules:`` (``--no-modules``)
    module_types: dict[str, str] = field(default_factory=dict)  # type -> module, once loaded
    subsystems: dict[str, Any] = field(default_factory=dict)  # path -> SubsystemInfo (flattened)

    def where(self, *path) -> Location | None:
        return self.marks.get(tuple(path))

    def where_key(self, *path) -> Location | None:
        """Where the key of ``path`` stands (falls back to its value)."""
        return self.marks.get(tuple(path) + (KEY,)) or self.marks.get(tuple(path))


def step_count(spec: "DiagramSpec") -> tuple[int, Problem | None]:
    """The number of base steps to ``stop_time``, or a problem: a stop time short of one
    step, not a whole number of steps, or more than MAX_STEPS steps."""
    sim = spec.simulation
    where = spec.where("simulation", "stop_time") or spec.where("simulation")
    h, stop = sim.step, sim.stop_time
    n = stop / h
    k = round(n) if n <= MAX_STEPS else MAX_STEPS + 1   # n may be inf (a subnormal step)
    if k > MAX_STEPS:
        return 0, Problem(f"stop_time {stop:g} s is {n:.3g} steps of {h:g} s; at most "
                          f"{MAX_STEPS:.0e} steps", where,
                          hint="shorten stop_time or lengthen the step")
    if 0 < stop < h:
        return 0, Problem(f"stop_time {stop:g} s is shorter than the step {h:g} s", where,
                          hint="make stop_time at least one step")
    if abs(n - k) > 1e-6 * max(1.0, n):
        lo, hi = math.floor(n) * h, math.ceil(n) * h
        return 0, Problem(f"stop_time {stop:g} s is not a whole number of steps of {h:g} s",
                          where, hint=f"use {lo:.12g} or {hi:.12g}")
    return int(k), None


# ---------------------------------------------------------------------------------------
def load(path: str | Path, overrides: list[str] | None = None) -> DiagramSpec:
    """Read a diagram file (following ``extends``, flattening subsystems), apply ``--set``
    overrides, check it."""
    data, marks, texts = load_data(Path(path), [])
    data, marks, tree = _flatten(data, marks, str(path), overrides, texts)
    spec = parse(data, marks, str(path), texts)
    spec.subsystems = tree
    return spec


def load_merged(path: str | Path, overrides: list[str] | None = None) -> dict:
    """The diagram as one plain mapping: ``extends`` merged in, subsystems flattened and
    overrides applied (what :func:`load` parses); ``yaml.safe_dump`` of it is a standalone,
    fully resolved diagram."""
    from .subsystem import plain
    data, marks, texts = load_data(Path(path), [])
    return plain(_flatten(data, marks, str(path), overrides, texts)[0])


def loads(text: str, file: str = "<diagram>", overrides: list[str] | None = None) -> DiagramSpec:
    """Parse a diagram from text (``extends`` is resolved relative to the current folder)."""
    data, marks = load_text(text, file)
    texts = {file: text}
    data, marks = _resolve_extends(data, marks, Path(file).parent, [file], texts)
    data, marks, tree = _flatten(data, marks, file, overrides, texts)
    spec = parse(data, marks, file, texts)
    spec.subsystems = tree
    return spec


def _flatten(data, marks, file, overrides, texts):
    from .subsystem import flatten   # builds on this module: imported when used
    return flatten(data, marks, file, list(overrides or []), texts)


def load_data(path: Path, chain: list[str]) -> tuple[dict, Marks, dict[str, str]]:
    """A diagram file as plain data with its ``extends`` merged in: (data, marks, texts)."""
    path = Path(os.path.normpath(path))
    data, marks, text = load_file(path)
    texts = {str(path): text}
    data, marks = _resolve_extends(data, marks, path.parent, chain + [str(path)], texts)
    return data, marks, texts


def _resolve_extends(data, marks, folder: Path, chain, texts):
    if not isinstance(data, dict):
        where = marks.get((), Location(chain[-1]))
        raise DiagramError(Problem("a diagram must be a mapping (name:, simulation:, blocks: ...)",
                                   where, hint="see docs/diagram-format.md"))
    base_ref = data.pop("extends", None)
    if base_ref is None:
        return data, marks
    where = marks.get(("extends",))
    if not isinstance(base_ref, str):
        raise DiagramError(Problem("extends must be a file path", where))
    base_path = Path(os.path.normpath(folder / base_ref))
    if str(base_path) in chain:
        raise DiagramError(Problem(f"extends cycle: {' -> '.join(chain + [str(base_path)])}", where))
    if not base_path.exists():
        raise DiagramError(Problem(f"base diagram {base_ref!r} not found", where,
                                   hint=f"paths are relative to {folder or '.'}: "
                                        f"looked for {base_path}"))
    try:
        bdata, bmarks, btexts = load_data(base_path, chain)
    except DiagramError as exc:  # a base that is no diagram file: say which line named it
        if any(p.where and p.where.line for p in exc.problems):
            raise
        raise DiagramError([Problem(f"extends {base_ref!r}: {p.message}", where, p.block,
                                    p.port, p.hint) for p in exc.problems]) from None
    texts.update(btexts)
    merged_marks = dict(bmarks)
    merged = _merge(bdata, data, (), merged_marks, marks)
    return merged, merged_marks


def _merge(base, child, path, out_marks: Marks, child_marks: Marks):
    """Deep-merge ``child`` over ``base``; connections append (same destination replaces)."""
    if isinstance(base, dict) and isinstance(child, dict):
        out = dict(base)
        for k, v in child.items():
            sub = path + (k,)
            if path == () and k == "connections" and isinstance(base.get(k), list) \
                    and isinstance(v, list):
                out[k] = _merge_connections(base[k], v, sub, out_marks, child_marks)
            elif v is None and path == ("blocks",):
                out.pop(k, None)
                _drop_marks(out_marks, sub)
            elif path == ("blocks",) and isinstance(v, dict) and isinstance(out.get(k), dict) \
                    and v.get("type", out[k].get("type")) != out[k].get("type"):
                out[k] = v  # another block type: replace the block, do not merge params
                _drop_marks(out_marks, sub)
                _copy_marks(child_marks, out_marks, sub)
            elif k in out:
                out[k] = _merge(out[k], v, sub, out_marks, child_marks)
            else:
                out[k] = v
                _copy_marks(child_marks, out_marks, sub)
        if path in child_marks:
            out_marks.setdefault(path, child_marks[path])
        return out
    _drop_marks(out_marks, path)
    _copy_marks(child_marks, out_marks, path)
    return child


def _merge_connections(base: list, child: list, path, out_marks, child_marks):
    def dst_of(text):
        if isinstance(text, str) and "->" in text:
            return tuple(d.strip() for d in text.split("->", 1)[1].split(","))
        return None
    child_dsts = set()
    for c in child:
        d = dst_of(c)
        if d:
            child_dsts.update(d)
    kept = []
    for i, c in enumerate(base):
        d = dst_of(c)
        if d and set(d) & child_dsts:
            continue
        kept.append((c, out_marks.get(path + (i,))))
    result = [c for c, _ in kept] + list(child)
    _drop_marks(out_marks, path)
    for i, (_, m) in enumerate(kept):
        if m:
            out_marks[path + (i,)] = m
    for j in range(len(child)):
        m = child_marks.get(path + (j,))
        if m:
            out_marks[path + (len(kept) + j,)] = m
    return result


def _drop_marks(marks: Marks, prefix: tuple) -> None:
    n = len(prefix)
    for k in [k for k in marks if k[:n] == prefix]:
        del marks[k]


def _copy_marks(src: Marks, dst: Marks, prefix: tuple) -> None:
    n = len(prefix)
    for k, v in src.items():
        if k[:n] == prefix:
            dst[k] = v


# ---------------------------------------------------------------------------------------
def apply_overrides(data: dict, marks: Marks, overrides: list[str],
                    labels: list[str] | None = None) -> None:
    """Apply ``--set KEY=VALUE``: ``blk.param=3``, ``simulation.step=1e-4``,
    ``parameters.robot.m=40``, ``blk.sample_time=0.01``, or a whole block
    ``blk={type: fmu, params: {...}}`` (replaced). Values are read as YAML. ``labels``: how
    each item is named in errors (default ``--set ITEM``)."""
    problems = []
    for n, item in enumerate(overrides):
        where = Location(labels[n] if labels else f"--set {item}")
        key, eq, raw = item.partition("=")
        parts = [p for p in key.strip().split(".") if p]
        if not eq or not parts:
            problems.append(Problem("expected KEY=VALUE such as rac.kp=3 or simulation.step=1e-4",
                                    where))
            continue
        try:
            value, _ = load_text(raw, where.file)
        except DiagramError as exc:
            problems.extend(exc.problems)
            continue
        if len(parts) == 1:  # a whole block: --set "motor={type: fmu, params: {...}}"
            blocks = data.get("blocks") or {}
            if parts[0] not in blocks or not isinstance(value, dict) or "type" not in value:
                problems.append(Problem("expected BLOCK={type: ..., params: {...}} (replaces the "
                                        "block) or KEY.PATH=VALUE", where,
                                        hint="e.g. --set rac.kp=3 or "
                                             "--set 'motor={type: fmu, params: {path: fmus/dc_motor}}'"))
                continue
            blocks[parts[0]] = value
            _drop_marks(marks, ("blocks", parts[0]))
            marks[("blocks", parts[0])] = where
            marks[("blocks", parts[0], KEY)] = where
            continue
        if parts[0] in ("simulation", "parameters", "record"):
            path = tuple(parts)
        else:
            blocks = data.get("blocks") or {}
            if parts[0] not in blocks:
                close = difflib.get_close_matches(parts[0], list(blocks), n=1)
                problems.append(Problem(f"no block named {parts[0]!r}", where,
                                        hint=f"did you mean '{close[0]}'?" if close else
                                        "the first part names a block, or simulation/parameters"))
                continue
            if parts[1] in ("sample_time", "type"):
                path = ("blocks", parts[0], parts[1])
            else:
                path = ("blocks", parts[0], "params") + tuple(parts[1:])
        node = data
        for p in path[:-1]:
            nxt = node.get(p) if isinstance(node, dict) else None
            if not isinstance(nxt, dict):
                nxt = {}
                node[p] = nxt
            node = nxt
        node[path[-1]] = value
        _drop_marks(marks, path)
        marks[path] = where
        marks[path + (KEY,)] = where
    if problems:
        raise DiagramError(problems)


# ---------------------------------------------------------------------------------------
def parse(data: Any, marks: Marks, file: str, texts: dict[str, str] | None = None) -> DiagramSpec:
    """Check the structure of plain diagram data and build a DiagramSpec.

    Problems that leave the structure usable are kept in ``spec.problems`` (the validator
    reports them together with its own); only an unusable structure raises here."""
    P: list[Problem] = []
    W = Where(marks, file)
    if not isinstance(data, dict):
        raise DiagramError(Problem("a diagram must be a mapping", Location(file)))
    _unknown_keys(data, TOP_KEYS, (), W, P, "top-level key")
    name = data.get("name", Path(file).stem)
    if not isinstance(name, str):
        P.append(Problem("name must be a string", W("name")))
        name = str(name)
    sim = _parse_simulation(data.get("simulation") or {}, W, P)
    params = data.get("parameters") or {}
    if not isinstance(params, dict):
        P.append(Problem("parameters must be a mapping of shared values", W("parameters")))
        params = {}
    blocks = _parse_blocks(data.get("blocks"), params, W, P)
    conns = parse_connections(data.get("connections") or [], W, P)
    record = _parse_record(data.get("record"), W, P)
    spec = DiagramSpec(name, file, sim, params, blocks, conns, record, texts or {}, marks, P)
    spec.modules = _parse_modules(data.get("modules"), W, P)
    return spec


@dataclass(frozen=True)
class ModuleRef:
    """One entry of ``modules:``: a ``.py`` file (``path``, resolved from the YAML file that
    names it) or an importable module name (``path`` None)."""

    text: str
    path: Path | None
    where: Location | None


def _parse_modules(m, W, P) -> list[ModuleRef]:
    if m is None:
        return []
    if not isinstance(m, list):
        m = [m]
    out = []
    for i, item in enumerate(m):
        where = W("modules", i) if ("modules", i) in W.marks else W("modules")
        if not isinstance(item, str) or not item.strip():
            P.append(Problem("a modules: entry is a .py file or a module name", where,
                             hint="e.g. modules: [pendulum.py, mypkg.blocks]"))
            continue
        if item.endswith(".py") or "/" in item or os.sep in item:
            out.append(ModuleRef(item, resolve_relative(sourced(item, where)), where))
        elif re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*", item):
            out.append(ModuleRef(item, None, where))
        else:
            P.append(Problem(f"modules: {item!r} is neither a .py file nor a module name",
                             where, hint="e.g. modules: [pendulum.py, mypkg.blocks]"))
    return out


class Where:
    """``W(*path)``: where a value stands; ``W.key(*path)``: where its key stands."""

    def __init__(self, marks: Marks, file: str):
        self.marks, self.default = marks, marks.get((), Location(file))

    def __call__(self, *path) -> Location:
        """Where ``path`` stands, else its nearest recorded parent (values copied in by a
        ``$ref`` have no position of their own)."""
        path = tuple(path)
        while path:
            if path in self.marks:
                return self.marks[path]
            path = path[:-1]
        return self.default

    def key(self, *path) -> Location:
        return self.marks.get(tuple(path) + (KEY,)) or self(*path)


def _unknown_keys(d: dict, allowed, path, W, P, what: str) -> None:
    for k in d:
        if k not in allowed:
            close = difflib.get_close_matches(str(k), allowed, n=1)
            hint = f"did you mean '{close[0]}'?" if close else f"allowed: {', '.join(allowed)}"
            P.append(Problem(f"unknown {what} {k!r}", W.key(*path, k), hint=hint))


def _number(v, path, W, P, what, positive=False, integer=False):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        P.append(Problem(f"{what} must be a number, got {v!r}", W(*path)))
        return None
    if isinstance(v, int) and abs(v) > MAX_INT or isinstance(v, float) and not math.isfinite(v):
        P.append(Problem(f"{what} must be a finite number, got {v!r}", W(*path)))
        return None
    if integer and not float(v).is_integer():
        P.append(Problem(f"{what} must be an integer, got {v!r}", W(*path)))
        return None
    if positive and v <= 0:
        P.append(Problem(f"{what} must be > 0, got {v!r}", W(*path)))
        return None
    return v


def _parse_simulation(s, W, P) -> SimulationSpec:
    out = SimulationSpec()
    if not isinstance(s, dict):
        P.append(Problem("simulation must be a mapping (step, stop_time, solver, seed)",
                         W("simulation")))
        return out
    _unknown_keys(s, SIM_KEYS, ("simulation",), W, P, "simulation key")
    if "step" in s:
        v = _number(s["step"], ("simulation", "step"), W, P, "step", positive=True)
        if v is not None and v > MAX_STEP:
            P.append(Problem(f"step {v!r} s is longer than {MAX_STEP:g} s",
                             W("simulation", "step"), hint="steps are seconds, e.g. 0.001"))
        elif v is not None:
            ns = v * 1e9
            if abs(ns - round(ns)) > 1e-3 * max(1.0, ns) * 1e-6 + 1e-6:
                P.append(Problem(f"step {v!r} s is not a whole number of nanoseconds",
                                 W("simulation", "step"), hint="use e.g. 0.001 or 0.0005"))
            out.step = float(v)
    if s.get("stop_time") == "auto":
        out.stop_auto = True
    elif "stop_time" in s:
        v = _number(s["stop_time"], ("simulation", "stop_time"), W, P, "stop_time")
        if v is not None:
            if v < 0:
                P.append(Problem("stop_time must be >= 0", W("simulation", "stop_time")))
            out.stop_time = float(v)
    if "solver" in s:
        v = s["solver"]
        if v not in SOLVERS:
            close = difflib.get_close_matches(str(v), SOLVERS, n=1)
            P.append(Problem(f"unknown solver {v!r}", W("simulation", "solver"),
                             hint=(f"did you mean '{close[0]}'? " if close else "")
                             + f"choose one of {', '.join(SOLVERS)}"))
        else:
            out.solver = v
    if "seed" in s:
        v = _number(s["seed"], ("simulation", "seed"), W, P, "seed", integer=True)
        if v is not None:
            if v < 0:
                P.append(Problem("seed must be >= 0", W("simulation", "seed")))
            out.seed = int(v)
    for key, choices, hint in (
            ("fmu_isolation", FMU_ISOLATION,
             "process runs every fmu block with isolate: auto in its own process"),
            ("fmu_limits", FMU_LIMITS, "what an fmu block does with an input or start value "
             "outside the model description's min/max"),
            ("mode", MODES, "see docs/accelerated.md")):
        if key in s:
            if s[key] not in choices:
                P.append(Problem(f"{key} must be one of {', '.join(choices)}, got {s[key]!r}",
                                 W("simulation", key), hint=hint))
            else:
                setattr(out, key, s[key])
    if "algebraic_loops" in s:
        out.loops = _parse_loops(s["algebraic_loops"], W, P)
    return out


def _parse_loops(v, W, P) -> LoopPolicy:
    path = ("simulation", "algebraic_loops")
    pol = LoopPolicy()
    if isinstance(v, str):
        v = {"mode": v}
    if not isinstance(v, dict):
        P.append(Problem("algebraic_loops must be 'error', 'solve' or a mapping", W(*path)))
        return pol
    _unknown_keys(v, LOOP_KEYS, path, W, P, "algebraic_loops key")
    mode = v.get("mode", "error")
    if mode not in ("error", "solve"):
        P.append(Problem(f"algebraic_loops mode must be 'error' or 'solve', got {mode!r}",
                         W(*path, "mode")))
    else:
        pol.mode = mode
    if "method" in v:
        if v["method"] not in LOOP_METHODS:
            P.append(Problem(f"algebraic_loops method must be one of {', '.join(LOOP_METHODS)}, "
                             f"got {v['method']!r}", W(*path, "method")))
        else:
            pol.method = v["method"]
    if "tolerance" in v:
        t = _number(v["tolerance"], path + ("tolerance",), W, P, "tolerance", positive=True)
        if t is not None:
            pol.tolerance = float(t)
    if "max_iterations" in v:
        m = _number(v["max_iterations"], path + ("max_iterations",), W, P, "max_iterations",
                    positive=True, integer=True)
        if m is not None:
            pol.max_iterations = int(m)
    allow = v.get("allow", [])
    if not isinstance(allow, list) or not all(
            isinstance(a, list) and a and all(isinstance(b, str) for b in a) for a in allow):
        P.append(Problem("allow must be a list of block-name lists, e.g. [[afc, plant]]",
                         W(*path, "allow")))
    else:
        pol.allow = allow
    return pol


def resolve_refs(value: Any, params: dict, path, W, P, active: tuple = ()) -> Any:
    """Replace ``$name`` / ``$name.key`` strings by shared parameter values (deep copies).

    ``active`` holds the references being expanded, so a cycle (``a: $b``, ``b: $a``) is
    reported instead of recursing for ever."""
    if isinstance(value, str) and value.startswith("$") and len(value) > 1 \
            and not value.startswith("$$"):
        if value in active:
            P.append(Problem(f"reference cycle: {' -> '.join(active + (value,))}", W(*path),
                             hint="a shared parameter cannot refer to itself"))
            return None
        node: Any = params
        keys = value[1:].split(".")
        for i, k in enumerate(keys):
            if isinstance(node, dict) and k in node:
                node = node[k]
            elif isinstance(node, list) and k.isdigit() and int(k) < len(node):
                node = node[int(k)]
            else:
                have = list(node) if isinstance(node, dict) else []
                close = difflib.get_close_matches(k, have, n=1)
                P.append(Problem(f"reference {value!r}: no shared parameter "
                                 f"{'.'.join(keys[:i + 1])!r}", W(*path),
                                 hint=f"did you mean '{close[0]}'?" if close else
                                 "define it under parameters:"))
                return None
        return resolve_refs(copy.deepcopy(node), params, path, W, P, active + (value,))
    if isinstance(value, str) and value.startswith("$$"):
        return value[1:]
    if isinstance(value, dict):
        return {k: resolve_refs(v, params, path + (k,), W, P, active) for k, v in value.items()}
    if isinstance(value, list):
        return [resolve_refs(v, params, path + (i,), W, P, active)
                for i, v in enumerate(value)]
    return value


def _parse_blocks(b, params, W, P) -> dict[str, BlockSpec]:
    out: dict[str, BlockSpec] = {}
    if b is None:
        P.append(Problem("the diagram has no blocks:", W(), hint="add a blocks: mapping"))
        return out
    if not isinstance(b, dict):
        P.append(Problem("blocks must be a mapping of name: {type, params}", W("blocks")))
        return out
    for name, spec in b.items():
        path = ("blocks", name)
        if not isinstance(name, str) or not re.fullmatch(_PATH, name):
            P.append(Problem(f"block name {name!r} must be an identifier (letters, digits, _)",
                             W(*path)))
            continue
        if isinstance(spec, str):
            spec = {"type": spec}
        if not isinstance(spec, dict):
            P.append(Problem("a block is a mapping with type: and params:", W(*path), block=name))
            continue
        _unknown_keys(spec, BLOCK_KEYS, path, W, P, "block key")
        btype = spec.get("type")
        if not isinstance(btype, str):
            P.append(Problem("missing type:", W.key(*path), block=name,
                             hint="e.g. type: gain; `cosim blocks` lists the types"))
            continue
        raw = spec.get("params") or {}
        raw = merge_param_sources(raw, params, path + ("params",), W, P, name)
        here = W(*path, "params") if (path + ("params",)) in W.marks else W.key(*path)
        pw = {k: W.marks.get(path + ("params", k), here) for k in raw}
        pw.update({(k, KEY): W.marks.get(path + ("params", k, KEY), pw[k]) for k in raw})
        raw = {k: sourced(v, pw[k]) for k, v in raw.items()}
        out[name] = BlockSpec(name, btype, raw, spec.get("sample_time"), W.key(*path), pw)
    return out


# -- path origins ------------------------------------------------------------------------
class SourcedStr(str):
    """A string parameter value that remembers the folder of the YAML file it is written in
    (``base_dir``), so that a block resolves a relative path from that file, as ``extends``
    is. Behaves as a plain ``str`` everywhere else. Values from ``--set`` or from text
    (:func:`loads`) carry no folder: they are relative to the current directory."""

    base_dir: Path | None = None

    def __reduce__(self):
        return (_sourced_str, (str(self), self.base_dir))


def _sourced_str(text: str, base_dir) -> "SourcedStr":
    s = SourcedStr(text)
    s.base_dir = base_dir
    return s


def sourced(value: Any, where: Location | None) -> Any:
    """``value`` tagged with the folder of the file ``where`` names (strings only)."""
    if type(value) is not str or where is None or not where.file:
        return value
    f = Path(where.file)
    if not f.is_file():
        return value
    return _sourced_str(value, f.resolve().parent)


def resolve_relative(value: str | os.PathLike) -> Path:
    """A path parameter as a path: absolute as given (``~`` expanded); relative from the
    folder of the YAML file it is written in (:class:`SourcedStr`), else from the current
    directory."""
    p = Path(value).expanduser()
    if p.is_absolute():
        return p
    base = getattr(value, "base_dir", None)
    return (Path(base) if base is not None else Path.cwd()) / p


def merge_param_sources(raw, params, path, W, P, name) -> dict:
    raw = resolve_refs(raw, params, path, W, P)
    if isinstance(raw, dict):
        return raw
    if isinstance(raw, list) and all(isinstance(r, dict) for r in raw):
        merged: dict = {}
        for r in raw:
            merged.update(r)
        return merged
    if raw is not None:
        P.append(Problem("params must be a mapping, a $reference to one, or a list of them",
                         W(*path), block=name))
    return {}


def parse_endpoint(text: str) -> Endpoint:
    """Parse ``block.port`` or ``block.port[sel]``; raise ValueError with a reason."""
    m = _END.match(text)
    if not m:
        raise ValueError(f"{text.strip()!r} is not block.port or block.port[index]")
    blk, port, sel = m.group(1), m.group(2), m.group(3)
    return Endpoint(blk, port, _parse_selection(sel) if sel is not None else None)


def _parse_selection(sel: str) -> Selection:
    s = sel.replace(" ", "")
    if not s:
        raise ValueError("empty element selection []")
    if ":" in s:
        a, _, b = s.partition(":")
        if ":" in b:
            raise ValueError(f"selection [{sel}]: steps are not supported, list the indices")
        try:
            start = int(a) if a else 0
            stop = int(b) if b else None
        except ValueError:
            raise ValueError(f"selection [{sel}] must be integers like [0:2]") from None
        if start < 0 or (stop is not None and stop <= start):
            raise ValueError(f"selection [{sel}] is empty or negative")
        if max(start, stop or 0) > MAX_PORT_SIZE:
            raise ValueError(f"selection [{sel}]: ports have at most {MAX_PORT_SIZE} elements")
        return Selection(None, start, stop, s)
    try:
        idx = tuple(int(x) for x in s.split(","))
    except ValueError:
        raise ValueError(f"selection [{sel}] must be integers like [0], [0,2] or [0:2]") from None
    if any(i < 0 for i in idx):
        raise ValueError(f"selection [{sel}]: indices are 0-based and >= 0")
    if max(idx) >= MAX_PORT_SIZE:
        raise ValueError(f"selection [{sel}]: ports have at most {MAX_PORT_SIZE} elements")
    return Selection(idx, text=s)


def parse_connections(c, W, P, src_end=parse_endpoint, dst_end=parse_endpoint
                       ) -> list[ConnectionSpec]:
    """The connection strings; ``src_end``/``dst_end`` parse each end (ValueError: bad)."""
    out = []
    if not isinstance(c, list):
        P.append(Problem("connections must be a list of 'src.port -> dst.port' strings",
                         W("connections")))
        return out
    for i, item in enumerate(c):
        where = W("connections", i)
        if not isinstance(item, str) or "->" not in item:
            P.append(Problem(f"connection {item!r} must read 'src.port -> dst.port'", where,
                             hint="e.g. - gain.y -> plant.u"))
            continue
        left, _, right = item.partition("->")
        try:
            src = src_end(left)
            dsts = [dst_end(d) for d in right.split(",")]
        except ValueError as exc:
            P.append(Problem(f"connection {item!r}: {exc}", where))
            continue
        for d in dsts:
            out.append(ConnectionSpec(src, d, where))
    return out


def _parse_record(r, W, P) -> RecordSpec:
    out = RecordSpec()
    if r is None:
        return out
    if isinstance(r, (str, list)):
        r = {"signals": r}
    if not isinstance(r, dict):
        P.append(Problem("record must be a mapping (signals, every)", W("record")))
        return out
    _unknown_keys(r, RECORD_KEYS, ("record",), W, P, "record key")
    if "every" in r:
        v = _number(r["every"], ("record", "every"), W, P, "record.every", positive=True)
        out.every = float(v) if v is not None else None
    if "enabled" in r:
        if not isinstance(r["enabled"], bool):
            P.append(Problem("record.enabled must be true or false", W("record", "enabled")))
        else:
            out.enabled = r["enabled"]
    if "chunk_size" in r:
        v = _number(r["chunk_size"], ("record", "chunk_size"), W, P, "chunk_size",
                    positive=True, integer=True)
        out.chunk_size = int(v) if v else out.chunk_size
    sigs = r.get("signals", [])
    if sigs == "all":
        out.signals.append(SignalSpec(None, where=W("record", "signals")))
        return out
    if not isinstance(sigs, list):
        P.append(Problem("record.signals must be a list or 'all'", W("record", "signals")))
        return out
    for i, s in enumerate(sigs):
        path = ("record", "signals", i)
        if isinstance(s, str):
            s = {"signal": s}
        if not isinstance(s, dict) or "signal" not in s:
            P.append(Problem("a recorded signal is 'block.port' or {signal: block.port, as: ...}",
                             W(*path)))
            continue
        _unknown_keys(s, SIGNAL_KEYS, path, W, P, "signal key")
        try:
            ep = parse_endpoint(str(s["signal"])) if s["signal"] != "all" else None
        except ValueError as exc:
            P.append(Problem(str(exc), W(*path, "signal")))
            continue
        kind = s.get("as", "signal")
        if kind not in RECORD_KINDS:
            P.append(Problem(f"unknown record kind {kind!r}", W(*path, "as"),
                             hint=f"choose one of {', '.join(RECORD_KINDS)}"))
            continue
        opts = {k: v for k, v in s.items() if k not in ("signal", "as", "topic")}
        out.signals.append(SignalSpec(ep, kind, s.get("topic"), opts, W(*path)))
    return out


def dump_text(spec: DiagramSpec) -> str:
    """The diagram's own text (the file it was read from), for the trace attachment."""
    return spec.texts.get(spec.file) or yaml.safe_dump({"name": spec.name})
