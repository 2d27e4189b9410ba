"""From FMU variables to block ports: vector naming rule, renaming, feedthrough, units.

Naming rule: scalar variables ``name[i]`` whose indices form one contiguous integer range
(``name[0]..name[n-1]``, ``name[1]..name[n]``, ...) are ONE port ``name`` of size n, in index
order; its element names (the recorded fields) are the FMU's variable names. Indices with a
gap or a duplicate, or elements mixing causality or type, stay scalar ports (``name_3``),
with a note (:func:`port_groups`). An FMI 3.0 array variable (fixed ``<Dimension>``) is one
port of size prod(dimensions). Other names become ports with non-identifier characters
replaced by ``_`` (``motorR.tau`` -> ``motorR_tau``). Only causality input/output variables
of numeric or Boolean type are ports.

Renaming: ``ports: {tau: "motorR.tau"}`` maps a block port name to an FMU variable or vector
base name; a list concatenates several (``tau: ["motorR.tau", "motorL.tau"]``).

Dependencies: each output port ``depends`` on the input ports whose variables its
variables list in ModelStructure ``dependencies`` (``dependencies=""``: on no input; no
attribute, or an output missing from the list: on all inputs); an input port is
feedthrough when some output depends on it. ``feedthrough: {u: false}`` removes ``u`` from
every output's dependencies, ``{u: true}`` adds it to every output's.

Inputs: an input port's ``default`` is NaN (:data:`UNDRIVEN`); the engine fills an
unconnected input with it, so the block sees which elements no connection drives and
leaves those FMU inputs unwritten (they keep their start values, ``PortMap.starts``).

Units: the variable's unit or its declaredType's, in project notation (``N.m`` -> ``N m``,
``m/s2`` -> ``m/s^2``, ``1`` -> dimensionless).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

from ..block import Port
from ..errors import ParameterError
from .model import FmuSpec, did_you_mean

_ELEMENT = re.compile(r"^(?P<base>.+)\[(?P<index>[0-9]+)\]$")
REAL_TYPES = {"Real", "Float64", "Float32"}
INT_TYPES = {"Integer", "Enumeration", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32",
             "Int64", "UInt64"}
PORT_TYPES = REAL_TYPES | INT_TYPES | {"Boolean"}
UNDRIVEN = float("nan")
"""Default of every FMU input port: an element still NaN at the first evaluation is driven
by no connection (see the module doc)."""


@dataclass
class Group:
    """FMU variables sharing one FMU (base) name, in element order."""

    fmu_name: str
    causality: str
    vtype: str
    variables: list = field(default_factory=list)
    sizes: list = field(default_factory=list)
    vector: bool = False          # made by the naming rule from name[i] scalars


@dataclass
class PortMap:
    """One block port and the FMU variables behind it."""

    name: str
    causality: str
    vtype: str
    groups: list[Group]
    unit: str | tuple | None
    discrete: bool
    feedthrough: bool = True
    default: float = 0.0
    elements: tuple[str, ...] = ()
    optional: bool = False
    depends: tuple[str, ...] | None = None      # outputs: input ports read at the same time

    @property
    def label(self) -> str:
        """The FMU variables, a vector as ``u[0..2]``."""
        return ", ".join(_group_label(g) for g in self.groups)

    @property
    def starts(self) -> list[float]:
        """Per element, the FMU's start value (0.0 where it declares none)."""
        return [x for v in self.variables for x in start_values(v)]

    @property
    def variables(self) -> list:
        return [v for g in self.groups for v in g.variables]

    @property
    def sizes(self) -> list[int]:
        return [n for g in self.groups for n in g.sizes]

    @property
    def size(self) -> int:
        return sum(self.sizes)

    @property
    def fmu_name(self) -> str:
        return ", ".join(g.fmu_name for g in self.groups)

    def port(self) -> Port:
        vs = self.variables
        desc = (vs[0].description or "") if len(vs) == 1 else ""
        doc = f"FMU {self.causality} {self.label}" + (f": {desc}" if desc else "")
        elements = self.elements
        if not elements and self.size > 1 and all(g.vector for g in self.groups):
            elements = tuple(v.name for v in vs)       # the FMU's own indices
        default = UNDRIVEN if self.causality == "input" else self.default
        return Port(self.name, size=self.size, unit=self.unit, doc=doc,
                    feedthrough=self.feedthrough, optional=self.optional, default=default,
                    elements=elements,
                    depends=self.depends if self.causality == "output" else None)


def _group_label(g: Group) -> str:
    if not g.vector:
        return g.fmu_name
    first, last = split_name(g.variables[0].name)[1], split_name(g.variables[-1].name)[1]
    return f"{g.fmu_name}[{first}..{last}]"


def split_name(name: str) -> tuple[str, int | None]:
    """``'tau[2]'`` -> ``('tau', 2)``; ``'kt'`` -> ``('kt', None)``."""
    m = _ELEMENT.match(name)
    return (m["base"], int(m["index"])) if m else (name, None)


def variable_size(v) -> int:
    return int(math.prod(v.shape)) if getattr(v, "shape", None) else 1


def sanitize(name: str) -> str:
    s = re.sub(r"_+", "_", re.sub(r"\W", "_", name)).strip("_")
    return ("v_" + s) if s[:1].isdigit() else s


def normalize_unit(unit: str | None) -> str | None:
    """FMI/Modelica unit string -> project notation; None stays None (any)."""
    if unit is None:
        return None
    u = unit.strip()
    if u in ("1", ""):
        return ""
    u = u.replace(".", " ")
    u = re.sub(r"([A-Za-z])(-?[0-9]+)", r"\1^\2", u)
    return u


def _unit_of(v) -> str | None:
    u = v.unit
    if u is None and v.declaredType is not None:
        u = v.declaredType.unit
    return u


def start_values(v) -> list[float]:
    """A variable's start value(s) as floats, one per element (0.0 where none parses)."""
    n = variable_size(v)
    words = str(v.start).split() if v.start is not None else []
    out = []
    for w in words[:n]:
        try:
            out.append(float({"true": 1.0, "false": 0.0}.get(w, w)))
        except ValueError:
            out.append(0.0)
    return out + [out[-1] if len(words) == 1 and out else 0.0] * (n - len(out))


def _start_float(v) -> float:
    return start_values(v)[0]


def port_groups(spec: FmuSpec) -> tuple[dict[str, Group], list[str]]:
    """Input/output groups by FMU base name, and notes (skipped variables, vectors that
    stay scalar ports); see the naming rule in the module doc."""
    elements: dict[str, list] = {}
    notes = []
    for v in spec.md.modelVariables:
        if v.causality not in ("input", "output") or getattr(v, "alias", None) is not None:
            continue
        if v.type not in PORT_TYPES:
            notes.append(f"{v.name!r} ({v.type}) is not a port: only numeric and Boolean "
                         "variables are")
            continue
        base, index = split_name(v.name)
        elements.setdefault(base, []).append((index, v))
    groups = {}
    for base, items in elements.items():
        scalars = [v for i, v in items if i is None]
        if scalars and len(items) > 1:
            raise ParameterError(
                f"{spec.label}: variable {base!r} exists both as a scalar and as vector "
                f"elements {base}[k]; cannot map it onto one port", "path")
        if scalars:
            v = scalars[0]
            groups[base] = Group(base, v.causality, v.type, [v], [variable_size(v)])
            continue
        items.sort(key=lambda iv: iv[0])
        indices = [i for i, _ in items]
        kinds = {(v.causality, v.type) for _, v in items}
        why = None
        if indices != list(range(indices[0], indices[0] + len(items))):
            why = f"its indices {indices} are not one contiguous range, each once"
        elif len(kinds) > 1:
            why = "its elements mix causalities or types"
        if why is None:
            vs = [v for _, v in items]
            groups[base] = Group(base, vs[0].causality, vs[0].type, vs,
                                 [variable_size(v) for v in vs], vector=True)
            continue
        ports = ", ".join(sanitize(v.name) for _, v in items)
        notes.append(f"{base!r} stays {len(items)} scalar ports ({ports}): {why}")
        for _, v in items:
            groups[v.name] = Group(v.name, v.causality, v.type, [v], [variable_size(v)])
    return groups, notes


def _targets(port: str, target: Any, label: str) -> list[str]:
    names = [target] if isinstance(target, str) else target
    if not isinstance(names, list) or not names or not all(isinstance(n, str) for n in names):
        raise ParameterError(f"{label}: ports.{port} must be an FMU variable name or a list "
                             f"of names, got {target!r}", "ports")
    return names


def map_ports(spec: FmuSpec, renames: dict, feedthrough: dict, is_reserved,
              elements: dict | None = None, optional: Any = (),
              notes: list | None = None) -> tuple[list[PortMap], list[PortMap]]:
    """The block's input and output PortMaps (renames applied, feedthrough decided,
    element names and optional inputs from the FMU's annotation or the params)."""
    label = spec.label
    groups, _ = port_groups(spec)
    chosen: list[tuple[str, list[Group]]] = []
    used: dict[str, str] = {}
    for port, target in renames.items():
        if not isinstance(port, str) or not port.isidentifier():
            raise ParameterError(f"{label}: ports key {port!r} is not a valid port name", "ports")
        gs = []
        for name in _targets(port, target, label):
            g = groups.get(name)
            if g is None:
                raise ParameterError(f"{label}: ports.{port}: the FMU has no input or output "
                                     f"{name!r}", "ports", hint=_unknown_hint(spec, name, groups))
            if name in used:
                raise ParameterError(f"{label}: FMU variable {name!r} is mapped twice "
                                     f"(ports {used[name]!r} and {port!r})", "ports")
            used[name] = port
            gs.append(g)
        if len({(g.causality, g.vtype) for g in gs}) > 1:
            raise ParameterError(f"{label}: ports.{port} joins variables of different causality "
                                 "or type", "ports")
        chosen.append((port, gs))
    taken = {port for port, _ in chosen} | {sanitize(b) for b in groups if b not in used}
    for base, g in groups.items():
        if base not in used:
            port = sanitize(base)
            if port and is_reserved(port):       # a block attribute: mapped automatically
                new = f"{port}_fmu"
                while new in taken or is_reserved(new):
                    new += "_"
                taken.add(new)
                if notes is not None:
                    notes.append(f"FMU variable {base!r} is port {new!r} ({port!r} is a name "
                                 f"the block uses itself; rename with ports: {{name: {base!r}}})")
                port = new
            chosen.append((port, [g]))
    seen: dict[str, str] = {}
    for port, gs in chosen:
        fmu = ", ".join(g.fmu_name for g in gs)
        if not port or is_reserved(port):
            raise ParameterError(
                f"{label}: FMU variable {fmu!r} would become port {port!r}, a name the block "
                "uses itself", "ports", hint=f"rename it: ports: {{{port or 'p'}_fmu: {fmu!r}}}")
        if port in seen:
            raise ParameterError(f"{label}: FMU variables {seen[port]!r} and {fmu!r} both "
                                 f"become port {port!r}", "ports",
                                 hint="rename one of them with params.ports")
        seen[port] = fmu
    maps = [_port_map(port, gs) for port, gs in chosen]
    ins = [m for m in maps if m.causality == "input"]
    outs = [m for m in maps if m.causality == "output"]
    _set_dependencies(spec, ins, outs, feedthrough)
    _set_notes(spec, maps, ins, elements or {}, optional)
    return ins, outs


def _set_notes(spec: FmuSpec, maps: list[PortMap], ins: list[PortMap], elements: dict,
               optional: Any) -> None:
    label = spec.label
    for m in maps:
        notes = [spec.port_notes.get(g.fmu_name, {}) for g in m.groups]
        names = tuple(n for note in notes for n in note.get("elements", ()))
        if len(names) == m.size and all(note.get("elements") for note in notes):
            m.elements = names
        m.optional = m.causality == "input" and all(note.get("optional") for note in notes)
    by_name = {m.name: m for m in maps}
    for port, names in elements.items():
        m = by_name.get(port)
        if m is None:
            raise ParameterError(f"{label}: elements.{port}: no such port", "elements",
                                 hint=did_you_mean(str(port), by_name))
        if not isinstance(names, list) or len(names) != m.size or \
                not all(isinstance(n, str) for n in names):
            raise ParameterError(f"{label}: elements.{port} must list {m.size} names",
                                 "elements")
        m.elements = tuple(names)
    if optional is True:
        optional = [m.name for m in ins]
    if not isinstance(optional, (list, tuple)):
        raise ParameterError(f"{label}: optional must be a list of input ports or true",
                             "optional")
    in_names = {m.name: m for m in ins}
    for port in optional:
        if port not in in_names:
            raise ParameterError(f"{label}: optional: {port!r} is not an input port", "optional",
                                 hint=did_you_mean(str(port), in_names))
        in_names[port].optional = True


def _port_map(port: str, gs: list[Group]) -> PortMap:
    vs = [v for g in gs for v in g.variables]
    per = [normalize_unit(_unit_of(v)) for v in vs for _ in range(variable_size(v))]
    unit = per[0] if len(set(per)) == 1 else tuple(per)   # one unit per element if they differ
    discrete = gs[0].vtype not in REAL_TYPES or any(
        v.variability in ("discrete", "fixed", "tunable", "constant") for v in vs)
    return PortMap(port, gs[0].causality, gs[0].vtype, gs, unit, discrete,
                   default=_start_float(vs[0]))


def output_dependencies(spec: FmuSpec, ins: list[PortMap],
                        outs: list[PortMap]) -> dict[str, tuple[str, ...] | None]:
    """Per output port, the input ports it depends on by the ModelStructure (None = all).

    An output port depends on the input ports of every variable its own variables list in
    ``dependencies`` (states and other knowns are not ports and drop out); an empty list
    means no input; no ``dependencies`` attribute, an output missing from the list, or no
    outputs list at all means all inputs (as the standard reads)."""
    md = spec.md
    listed = {id(u.variable): u.dependencies for u in md.outputs}
    whole = not md.outputs
    input_of = {id(v): m.name for m in ins for v in m.variables}
    out: dict[str, tuple[str, ...] | None] = {}
    for m in outs:
        names: set[str] | None = set()
        for v in m.variables:
            deps = None if whole else listed.get(id(v))
            if deps is None:
                names = None
                break
            names.update(input_of[id(d)] for d in deps if id(d) in input_of)
        out[m.name] = None if names is None else tuple(i.name for i in ins if i.name in names)
    return out


def _set_dependencies(spec: FmuSpec, ins: list[PortMap], outs: list[PortMap],
                      override: dict) -> None:
    """Outputs' ``depends`` and inputs' ``feedthrough`` from the ModelStructure, then the
    ``feedthrough`` override (false: no output depends on the input; true: all do)."""
    deps = output_dependencies(spec, ins, outs)
    all_names = tuple(m.name for m in ins)
    reached = {n for d in deps.values() for n in (all_names if d is None else d)}
    for m in ins:
        m.feedthrough = m.name in reached
    names = {m.name: m for m in ins}
    for port, value in override.items():
        if port not in names:
            raise ParameterError(f"{spec.label}: feedthrough.{port}: no such input port",
                                 "feedthrough", hint=did_you_mean(str(port), names)
                                 or f"inputs: {', '.join(names) or 'none'}")
        if not isinstance(value, bool):
            raise ParameterError(f"{spec.label}: feedthrough.{port} must be true or false",
                                 "feedthrough")
        names[port].feedthrough = value
    forced = {p for p, v in override.items() if v}
    for m in outs:
        d = deps[m.name]
        m.depends = None if d is None else tuple(
            i.name for i in ins if i.feedthrough and (i.name in d or i.name in forced))


def _unknown_hint(spec: FmuSpec, name: str, groups: dict[str, Group]) -> str | None:
    v = spec.variable(name)
    if v is not None:
        base, index = split_name(name)
        if index is not None and base in groups:
            return f"{name!r} is an element of vector {base!r}: map the whole vector"
        return f"{name!r} has causality={v.causality}; only inputs and outputs are ports"
    return did_you_mean(name, groups) or f"inputs/outputs: {', '.join(groups) or 'none'}"


INT_RANGES = {"Int8": 8, "UInt8": -8, "Int16": 16, "UInt16": -16, "Int32": 32, "UInt32": -32,
              "Int64": 64, "UInt64": -64, "Integer": 32}
"""Bits of each FMI integer type (negative: unsigned); FMI 2 Enumeration is 32-bit, 3 64."""


class OutOfRange(ValueError):
    """A value an FMU input of this type cannot hold (raised by the input converters)."""

    def __init__(self, value: float, vtype: str, allowed: str):
        super().__init__(value)
        self.value, self.vtype, self.allowed = value, vtype, allowed


def input_converter(vtype: str, fmi3: bool):
    """float -> the value an FMU input of ``vtype`` gets; OutOfRange where it cannot hold
    the value (integers outside the type's range, NaN/Inf into Integer or Boolean)."""
    if vtype == "Boolean":
        def conv(x: float) -> bool:
            if x != x or x in (math.inf, -math.inf):
                raise OutOfRange(x, vtype, "a finite number (0 = false)")
            return bool(x)
        return conv
    bits = INT_RANGES.get(vtype, 64 if fmi3 else 32)
    lo, hi = (0, 2 ** -bits - 1) if bits < 0 else (-2 ** (bits - 1), 2 ** (bits - 1) - 1)
    low, high = lo - 0.5, hi + 0.5

    def conv(x: float) -> int:
        if not low <= x < high:          # NaN fails too
            raise OutOfRange(x, vtype, f"{lo}..{hi}")
        return int(round(x))
    return conv


# ---- start values --------------------------------------------------------------------
def _settable(v) -> bool:
    if v.variability == "constant" or v.causality in ("independent", "calculatedParameter"):
        return False
    return v.causality in ("parameter", "structuralParameter", "input") or \
        v.initial in ("exact", "approx")


def _coerce(v, value: Any, label: str, shown: str):
    t = v.type
    bad = None
    if t in REAL_TYPES:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            bad = "a number"
        else:
            return float(value)
    elif t in INT_TYPES:
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                (isinstance(value, float) and not value.is_integer()):
            bad = "an integer"
        else:
            try:
                return input_converter(t, True)(value)
            except OutOfRange as e:
                raise ParameterError(f"{label}: start.{shown}: {value!r} is outside the range "
                                     f"of {t} ({e.allowed})", "start") from None
    elif t == "Boolean":
        if isinstance(value, bool) or value in (0, 1):
            return bool(value)
        bad = "true or false"
    elif t == "String":
        if isinstance(value, str):
            return value
        bad = "a string"
    else:
        raise ParameterError(f"{label}: start.{shown}: variables of type {t} cannot be set",
                             "start")
    raise ParameterError(f"{label}: start.{shown} must be {bad} ({t}), got {value!r}", "start")


def resolve_starts(spec: FmuSpec, starts: dict) -> list[tuple[Any, list]]:
    """``start: {name: value}`` -> [(variable, [values...])]; did-you-mean on unknown names.

    A name is a variable (``kt``, ``command[1]``, an FMI 3.0 array with a list value) or a
    vector base of the naming rule (``i`` for ``i[1]``, ``i[2]``) with a list or one value
    for every element.
    """
    label = spec.label
    by_name = {v.name: v for v in spec.md.modelVariables}
    bases: dict[str, list] = {}
    for v in spec.md.modelVariables:
        base, index = split_name(v.name)
        if index is not None:
            bases.setdefault(base, []).append((index, v))
    out = []
    for name, value in starts.items():
        if not isinstance(name, str):
            raise ParameterError(f"{label}: start keys must be variable names, got {name!r}",
                                 "start")
        if name in by_name:
            targets = [by_name[name]]
        elif name in bases:
            targets = [v for _, v in sorted(bases[name], key=lambda iv: iv[0])]
        else:
            hint = did_you_mean(name, list(by_name) + list(bases))
            raise ParameterError(f"{label}: start.{name}: the FMU has no variable {name!r}",
                                 "start", hint=hint)
        n = sum(variable_size(v) for v in targets)
        values = list(value) if isinstance(value, (list, tuple)) else [value] * n
        if len(values) != n:
            raise ParameterError(f"{label}: start.{name} needs {n} values, got {len(values)}",
                                 "start")
        k = 0
        for v in targets:
            if not _settable(v):
                raise ParameterError(
                    f"{label}: start.{name}: {v.name!r} (causality={v.causality}, "
                    f"variability={v.variability}, initial={v.initial}) is computed by the FMU "
                    "and has no settable start value", "start")
            m = variable_size(v)
            out.append((v, [_coerce(v, x, label, name) for x in values[k:k + m]]))
            k += m
    return out


# ---- hints for the diagram validator --------------------------------------------------
def port_hint(spec: FmuSpec, ins: list[PortMap], outs: list[PortMap], name: str,
              want_input: bool) -> str | None:
    """Why ``name`` is not an input (``want_input``) / output port of this FMU block."""
    in_names = {m.name: m for m in ins}
    out_names = {m.name: m for m in outs}
    if want_input and name in out_names:
        return (f"{name!r} is an output of the FMU (FMU variable {out_names[name].fmu_name}, "
                "causality=output): it cannot be driven; connect from it instead")
    if not want_input and name in in_names:
        return f"{name!r} is an input of the FMU: it has no value to read"
    for m in ins + outs:
        for v in m.variables:
            if v.name == name or m.fmu_name == name:
                if split_name(v.name)[1] is not None and v.name == name:
                    return (f"FMU variable {name!r} is element {split_name(name)[1]} of port "
                            f"{m.name!r} (size {m.size}); connect the whole vector")
                return f"FMU variable {name!r} is exposed as port {m.name!r}"
    v = spec.variable(name) or spec.variable(f"{name}[1]")
    if v is not None:
        if v.causality in ("input", "output") and v.type not in PORT_TYPES:
            return (f"{name!r} is a {v.type} {v.causality} of the FMU: only numeric and "
                    "Boolean variables are ports" + (" (set a String input with "
                                                     f"params.start: {{{name}: ...}})"
                                                     if v.causality == "input" else ""))
        if v.causality in ("parameter", "structuralParameter"):
            return (f"{name!r} is an FMU parameter, not a port: set it with "
                    f"params.start: {{{name}: ...}}")
        return f"{name!r} is a {v.causality} variable of the FMU, not an input or output"
    pool = in_names if want_input else out_names
    return did_you_mean(name, pool) or (
        f"the FMU's {'inputs' if want_input else 'outputs'}: {', '.join(pool) or 'none'}")
