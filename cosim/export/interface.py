"""What an exported diagram looks like from outside: its inports (with sizes), outports,
and parameters (each scalar leaf with the block parameters it ends up in), plus the
diagram itself flattened into one self-contained mapping (``host.json`` in the FMU)."""
from __future__ import annotations

import copy
import os
import re
from pathlib import Path

from ..diagram import load_data
from ..errors import DiagramError, Location, Problem
from ..instance import coerce_params, instantiate
from ..registry import default_registry
from ..subsystem import SUBSYSTEM, flatten, plain

SUB = "system"
"""The exported diagram's name inside the host diagram (its blocks are system.NAME)."""
HOST_STOP = 1e5
"""The host diagram's stop time [s]: an FMU runs as long as its importer steps it."""
INPORT_TYPE = "fmu_inport"


def _leaves(value, name: str):
    """(FMU name, value) of each numeric leaf: robot.m, gains.kp[1] (1-based)."""
    if isinstance(value, bool):
        return
    if isinstance(value, (int, float)):
        yield name, value
    elif isinstance(value, dict):
        for k, v in value.items():
            yield from _leaves(v, f"{name}.{k}")
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from _leaves(v, f"{name}[{i + 1}]")


def _set_leaf(value, path: str, new):
    """``value`` with the leaf named ``path`` (as :func:`_leaves` names it) set to ``new``."""
    out = copy.deepcopy(value)
    node, key = _walk(out, path)
    node[key] = new
    return out


def _walk(value, path: str):
    """The container and key of the leaf ``path`` (``m``, ``kp[2]``, ``[3]``) in ``value``."""
    keys = [int(i) - 1 if i else k for k, i in re.findall(r"\.?([^.\[\]]+)|\[(\d+)\]", path)]
    node = value
    for k in keys[:-1]:
        node = node[k]
    return node, keys[-1]


def _host(path: Path, sizes: dict, params: dict) -> dict:
    sub_params = {"diagram": str(path), **params}
    blocks = {f"in_{p}": {"type": INPORT_TYPE, "params": {"size": n}} for p, n in sizes.items()}
    blocks[SUB] = {"type": SUBSYSTEM, "params": sub_params}
    return {"name": path.stem, "blocks": blocks,
            "connections": [f"in_{p}.y -> {SUB}.{p}" for p in sizes]}


def _flat(host: dict, file: str) -> tuple[dict, dict]:
    data, marks, tree = flatten(copy.deepcopy(host), {}, file)
    return data, tree


def build(diagram: str | Path, registry=None) -> dict:
    """The exported interface of ``diagram`` and its host diagram (plain data); DiagramError
    (one located line) if the diagram declares no outports or cannot be exported."""
    path = Path(os.path.abspath(diagram))
    data, marks, _ = load_data(path, [])
    where = marks.get((), Location(str(path)))
    outs = data.get("outports")
    if not outs:
        raise DiagramError(Problem("cannot export: the diagram declares no outports",
                                   marks.get(("outports",), where),
                                   hint="list what the FMU outputs: outports: [name, ...] and "
                                        "connect them: - block.port -> name"))
    ins = list(data.get("inports") or [])
    declared = data.get("parameters") or {}
    file = str(path.parent / "<host>")
    flat, tree = _flat(_host(path, {p: 1 for p in ins}, {}), file)
    reg = registry or default_registry()
    sizes = {p: _inport_size(p, tree[SUB].inport_targets[p], flat, reg, where) for p in ins}
    host = _host(path, sizes, {})
    flat, tree = _flat(host, file)
    _refuse_files(flat, where)
    sim = data.get("simulation") or {}
    flat["simulation"] = {k: v for k, v in {**sim, "stop_time": HOST_STOP}.items()
                          if k in ("step", "solver", "seed", "algebraic_loops", "stop_time")}
    flat["simulation"].setdefault("step", 1e-3)
    flat.pop("record", None)
    flat["record"] = {"enabled": False}
    params = {}
    for top, value in declared.items():
        for name, v in _leaves(value, top):
            probe = v + 1 if isinstance(v, int) else (v + 1.0) * 1.5 + 0.25
            moved, _ = _flat(_host(path, sizes, {top: _bumped(value, name, top, probe)}), file)
            params[name] = {"value": v, "type": "Integer" if isinstance(v, int) else "Real",
                            "targets": _diff(flat["blocks"], moved["blocks"])}
    info = tree[SUB]
    outports = {}
    for o, ep in info.outports.items():
        sel = ep.select.resolve(0) if ep.select is not None and (
            ep.select.indices is not None or ep.select.stop is not None) else None
        if ep.select is not None and sel is None:
            raise DiagramError(Problem(f"outport {o!r}: an open element selection "
                                       f"[{ep.select.text}] cannot be exported", where,
                                       hint="close it: [2:5]"))
        outports[o] = {"block": ep.block, "port": ep.port, "indices": sel}
    return {"name": data.get("name") or path.stem, "description": data.get("description", ""),
            "inports": {p: {"block": f"in_{p}", "size": n} for p, n in sizes.items()},
            "outports": outports, "parameters": params, "diagram": plain(flat)}


def _bumped(value, name, top, probe):
    if name == top:
        return probe
    return _set_leaf(value, name[len(top):].lstrip("."), probe)


def _diff(a: dict, b: dict, path=()) -> list[list]:
    """Where two flat block mappings differ: [[block, "params", key, ...], ...]."""
    out = []
    if isinstance(a, dict) and isinstance(b, dict):
        for k in a:
            if k in b:
                out += _diff(a[k], b[k], path + (k,))
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            out += _diff(x, y, path + (i,))
    elif a != b:
        out.append(list(path))
    return out


def _inport_size(name, targets, flat, reg, where) -> int:
    """An inport's size: from the selection of a destination, else from the input port size
    the destination block declares (once its parameters are known)."""
    for ep, isel in targets:
        if isel is not None:
            continue
        if ep.select is not None and (ep.select.indices is not None or ep.select.stop is not None):
            return len(ep.select.resolve(0))
        b = flat["blocks"][ep.block]
        try:
            cls = reg.get(b["type"])
            values, problems = coerce_params(cls, b.get("params") or {}, type_name=b["type"])
            if problems:
                continue
            ins, _ = instantiate(cls, ep.block, values).port_specs()
        except Exception:   # noqa: BLE001 - its own problem is reported by the check
            continue
        size = next((p.size for p in ins if p.name == ep.port), None)
        if isinstance(size, int) and not isinstance(size, bool) and size > 0 and \
                ep.select is None:
            return size
    raise DiagramError(Problem(f"cannot export: the size of inport {name!r} is not known from "
                               "the blocks it drives", where, hint="connect it whole to a port "
                                                                   "of fixed size"))


def _refuse_files(flat: dict, where) -> None:
    for name, b in flat["blocks"].items():
        if b.get("type") == "fmu":
            raise DiagramError(Problem("cannot export: an fmu block inside the diagram", where,
                                       block=name, hint="export the Python blocks; nest FMUs "
                                                        "with SSP (cosim ssp export)"))
