"""``cosim blocks [TYPE]``: the block types and their ports and parameters, from the
classes' own declarations (so the text cannot drift from the code).

The port tables come from the ``Port`` declarations only (name, size, unit, doc,
feedthrough, elements); a block's docstring carries the summary and the equations."""
from __future__ import annotations

import inspect

from .block import BASE, CONTINUOUS, INHERIT, REQUIRED, Block, Port, unit_text
from .errors import DiagramError, Problem
from .registry import Registry, default_registry


def summary(cls: type[Block]) -> str:
    doc = inspect.getdoc(cls) or ""
    return doc.splitlines()[0] if doc else ""


def list_blocks(registry: Registry | None = None) -> str:
    reg = registry or default_registry()
    rows = []
    for name in reg.names():
        try:
            rows.append((name, summary(reg.get(name))))
        except Exception as exc:  # noqa: BLE001 - list what loads, flag the rest
            rows.append((name, f"(cannot load: {exc})"))
    width = max(len(n) for n, _ in rows) if rows else 0
    return "\n".join(f"{n:<{width}}  {s}" for n, s in rows)


def _size(s) -> str:
    return "*" if s == INHERIT else str(s)


_unit = unit_text  # any | - | m | m, m, rad (one per element)


def port_line(p: Port, is_input: bool) -> str:
    """One line of a port table: name [size] (unit)  doc  [feedthrough, elements ...]."""
    flags = []
    if is_input:
        flags.append("feedthrough" if p.feedthrough else "no feedthrough")
        if p.optional:
            flags.append(f"optional, default {p.default:g}")
    if p.elements:
        flags.append("elements " + " ".join(p.elements))
    return (f"  {p.name:<16} [{_size(p.like and 'like ' + p.like or p.size)}] "
            f"({_unit(p.unit)})  {p.doc}" + (f"  [{', '.join(flags)}]" if flags else ""))


def _block_class(type_name: str, registry: Registry | None) -> type[Block]:
    reg = registry or default_registry()
    if type_name not in reg:
        s = reg.suggest(type_name)
        raise DiagramError(Problem(f"unknown block type {type_name!r}",
                                   hint=(f"did you mean '{s}'? " if s else "")
                                   + "`cosim blocks` lists the types"))
    return reg.get(type_name)


def port_table(type_name: str, registry: Registry | None = None) -> str:
    """The declared ports as a Markdown table, for the docs (``cosim blocks TYPE --markdown``;
    docs/*.md embed it between ``<!-- ports: TYPE -->`` and ``<!-- /ports -->``)."""
    cls = _block_class(type_name, registry)
    rows = ["| port | dir | size | unit | feedthrough / depends on | elements | meaning |",
            "|---|---|---|---|---|---|---|"]
    for direction, ports in (("in", cls.inputs), ("out", cls.outputs)):
        for p in ports:
            if direction == "out":  # the feedthrough inputs this output reads at time t
                through = ("all feedthrough inputs" if p.depends is None else
                           ", ".join(f"`{d}`" for d in p.depends) or "no input")
            else:
                through = "yes" if p.feedthrough else "no"
            if direction == "in" and p.optional:
                through += f" (optional, default {p.default:g})"
            rows.append(f"| `{p.name}` | {direction} | {_size(p.like and 'like ' + p.like or p.size)}"
                        f" | {_unit(p.unit)} | {through} | {' '.join(p.elements)} | {p.doc} |")
    return "\n".join(rows)


def describe(type_name: str, registry: Registry | None = None) -> str:
    cls = _block_class(type_name, registry)
    out = [f"{type_name}  ({cls.__module__}.{cls.__name__})", ""]
    out.append(inspect.getdoc(cls) or "(no description)")
    out.append("")
    st = cls.sample_time
    out.append("sample time: " + ("continuous" if st == CONTINUOUS else
                                  "discrete, every step" if st == BASE else f"{st:g} s")
               + " (a diagram may set sample_time)")
    for title, ports in (("inputs", cls.inputs), ("outputs", cls.outputs)):
        out.append(f"{title}:")
        if not ports:
            out.append("  (none declared" + (", depend on parameters)" if
                                             cls.port_specs is not Block.port_specs else ")"))
        out += [port_line(p, title == "inputs") for p in ports]
    out.append("parameters:")
    if not cls.params:
        out.append("  (none)")
    for p in cls.params:
        default = "required" if p.default is REQUIRED else f"default {p.default!r}"
        bounds = ""
        if p.low is not None or p.high is not None:
            bounds = f", in [{'' if p.low is None else f'{p.low:g}'}, " \
                     f"{'' if p.high is None else f'{p.high:g}'}]"
        unit = f" [{p.unit}]" if p.unit else ""
        out.append(f"  {p.name:<16} {p.describe_type()}{unit}, {default}{bounds}: {p.doc}")
    return "\n".join(out)
