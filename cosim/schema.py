"""The JSON Schema of the diagram format, with per-block-type parameter completion.

``cosim schema -o diagram.schema.json`` writes it; point yaml-language-server at it with a
first line ``# yaml-language-server: $schema=../docs/diagram.schema.json``.
"""
from __future__ import annotations

from .block import REQUIRED
from .diagram import FMU_ISOLATION, FMU_LIMITS, LOOP_KEYS, MODES, RECORD_KINDS, SOLVERS
from .registry import Registry, default_registry
from .subsystem import SUBSYSTEM

_NUM = {"type": "number"}


def _param_schema(p) -> dict:
    kind = p.kind
    s: dict = {"description": (p.doc + (f" [{p.unit}]" if p.unit else "")).strip()}
    num = {"type": "number"}
    if p.low is not None:
        num["minimum"] = p.low
    if p.high is not None:
        num["maximum"] = p.high
    ref = {"type": "string", "pattern": r"^\$[A-Za-z_]"}
    if kind == "float":
        s["anyOf"] = [num, ref]
    elif kind == "int":
        s["anyOf"] = [dict(num, type="integer"), ref]
    elif kind == "bool":
        s["anyOf"] = [{"type": "boolean"}, ref]
    elif kind == "str":
        s["type"] = "string"
    elif kind == "choice":
        s["anyOf"] = [{"enum": list(p.choices)}, ref]
    elif kind == "vector":
        arr = {"type": "array", "items": {"anyOf": [num, ref]}}
        if p.size:
            arr.update(minItems=p.size, maxItems=p.size)
        s["anyOf"] = [arr, num, ref]
    elif kind == "matrix":
        s["anyOf"] = [{"type": "array", "items": {"anyOf": [
            {"type": "array", "items": {"anyOf": [_NUM, ref]}}, ref]}}, num, ref]
    if p.default is not REQUIRED and isinstance(p.default, (int, float, str, bool, list)):
        s["default"] = p.default
    return s


def diagram_schema(registry: Registry | None = None) -> dict:
    reg = registry or default_registry()
    block_variants = []
    for name in reg.names():
        try:
            cls = reg.get(name)
        except Exception:  # noqa: BLE001
            continue
        props = {p.name: _param_schema(p) for p in cls.params}
        params = {"anyOf": [{"type": "object", "properties": props,
                             "additionalProperties": False},
                            {"type": "string"}, {"type": "array"}]}
        block_variants.append({
            "if": {"properties": {"type": {"const": name}}, "required": ["type"]},
            "then": {"properties": {"params": params}},
        })
    block_variants.append({
        "if": {"properties": {"type": {"const": SUBSYSTEM}}, "required": ["type"]},
        "then": {"properties": {"params": {"type": "object",
                                           "properties": {"diagram": {
                                               "type": "string",
                                               "description": "the sub-diagram file"}}}}}})
    sample_time = {"anyOf": [{"type": "number", "minimum": -1},
                             {"type": "array", "items": _NUM, "minItems": 2, "maxItems": 2}],
                   "description": "0 continuous, -1 every step (discrete), else a period [s] "
                                  "or [period, offset]"}
    block = {"type": "object", "required": ["type"], "additionalProperties": False,
             "properties": {"type": {"enum": reg.names() + [SUBSYSTEM],
                                     "description": "block type (a name registered under "
                                                    "subsystems: is not listed)"},
                            "params": {}, "sample_time": sample_time,
                            "doc": {"type": "string"}},
             "allOf": block_variants}
    path = r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)*"   # a block, or robot.plant inside a subsystem
    sel = r"(\[[0-9:, ]+\])?"
    endpoint = rf"^{path}\.[A-Za-z_]\w*{sel}$"
    end = rf"{path}{sel}"    # bare: an inport or outport of a sub-diagram
    conn = {"type": "string", "pattern": rf"^\s*{end}\s*->\s*{end}(\s*,\s*{end})*\s*$"}
    names = {"type": "array", "items": {"type": "string", "pattern": r"^[A-Za-z_]\w*$"}}
    signal = {"anyOf": [{"type": "string", "pattern": endpoint},
                        {"type": "object", "required": ["signal"], "additionalProperties": False,
                         "properties": {"signal": {"type": "string"},
                                        "as": {"enum": list(RECORD_KINDS)},
                                        "topic": {"type": "string"}, "frame": {"type": "string"},
                                        "parent": {"type": "string"}, "child": {"type": "string"},
                                        "fields": {"type": "array", "items": {"type": "string"}}}}]}
    loops = {"anyOf": [{"enum": ["error", "solve"]},
                       {"type": "object", "additionalProperties": False,
                        "properties": {k: {} for k in LOOP_KEYS}}]}
    loops["anyOf"][1]["properties"].update({
        "mode": {"enum": ["error", "solve"]}, "method": {"enum": ["newton", "anderson"]},
        "tolerance": {"type": "number", "exclusiveMinimum": 0},
        "max_iterations": {"type": "integer", "minimum": 1},
        "allow": {"type": "array", "items": {"type": "array", "items": {"type": "string"}}}})
    return {
        "$schema": "http://json-schema.org/draft-07/schema#",
        "title": "wmr-cosim block diagram",
        "type": "object",
        "additionalProperties": False,
        "properties": {
            "name": {"type": "string"},
            "description": {"type": "string"},
            "extends": {"type": "string", "description": "base diagram, merged under this one"},
            "simulation": {"type": "object", "additionalProperties": False, "properties": {
                "step": {"type": "number", "exclusiveMinimum": 0, "description": "base step [s]"},
                "stop_time": {"anyOf": [{"type": "number", "minimum": 0}, {"const": "auto"}],
                              "description": "[s]; auto: the longest block duration + 1 s"},
                "solver": {"enum": list(SOLVERS)},
                "seed": {"type": "integer", "minimum": 0},
                "fmu_isolation": {"enum": list(FMU_ISOLATION),
                                  "description": "default of every fmu block's isolate: auto"},
                "mode": {"enum": list(MODES), "description": "interpreted; auto: compiled "
                         "when every block has a kernel; accelerated: compiled or exit 2"},
                "fmu_limits": {"enum": list(FMU_LIMITS),
                               "description": "default of every fmu block's limits: auto "
                                              "(min/max of the model description)"},
                "algebraic_loops": loops}},
            "parameters": {"type": "object", "description": "shared values, used as $name"},
            "inports": dict(names, description="a sub-diagram's inputs (see subsystems.md)"),
            "outports": dict(names, description="a sub-diagram's outputs"),
            "subsystems": {"type": "object", "additionalProperties": {"type": "string"},
                           "description": "block type name -> sub-diagram file"},
            "blocks": {"type": "object",
                       "additionalProperties": {"anyOf": [block, {"type": "null"}]}},
            "connections": {"type": "array", "items": conn},
            "record": {"anyOf": [
                {"const": "all"},
                {"type": "object", "additionalProperties": False, "properties": {
                    "signals": {"anyOf": [{"const": "all"},
                                          {"type": "array", "items": signal}]},
                    "every": {"type": "number", "exclusiveMinimum": 0},
                    "enabled": {"type": "boolean"},
                    "chunk_size": {"type": "integer", "minimum": 1}}}]},
        },
    }
