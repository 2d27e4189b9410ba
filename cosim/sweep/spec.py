"""The sweep file: reading, validation with file:line:column, and its JSON Schema.

    diagram: ../paper/rac_afc_kf_none.yaml     # relative to this file (or a list: swept)
    set: {simulation.stop_time: 10}             # fixed overrides (--set paths)
    grid: {kf.xi: [1, 2, 3, 4, 5]}              # every combination
    zip: {simulation.step: [1e-3, 5e-4], record.every: [1e-2, 1e-2]}   # varied together
    samples: {n: 8, seed: 3, params: {rac.kp: {uniform: [1, 3]}}}
    repeat: 20                                   # Monte Carlo over simulation.seed
    seed: 1                                      # seed of the first repeat
    window: [5, null]                            # default metric window [s]
    metrics:
      max_ex: max(abs(ref.pose[0] - plant.pose[0]))
      dist: {expr: "mean(hypot(ref.pose[0]-kf.pose[0], ref.pose[1]-kf.pose[1]))", window: [0, 64]}

Every problem is a :class:`~cosim.errors.Problem` with the sweep file's line and column and
a hint, raised together as one :class:`~cosim.errors.DiagramError` (exit code 2).
"""
from __future__ import annotations

import difflib
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cosim
from cosim.errors import DiagramError, Location, Problem
from cosim.yamlsrc import KEY, load_file

from .metrics import FUNCTIONS, Metric, MetricError, parse_metric

TOP_KEYS = ("name", "description", "diagram", "from", "set", "grid", "zip", "samples",
            "repeat", "seed", "window", "metrics")
DISTRIBUTIONS = {"uniform": "[low, high]", "normal": "[mean, std]",
                 "loguniform": "[low, high]", "choice": "[value, value, ...]"}
MAX_RUNS = 100_000
SEED_PATH = "simulation.seed"
DIAGRAM_KEY = "diagram"
"""The table column of a sweep over a list of diagrams (the path as the sweep file gives it)."""


@dataclass(frozen=True)
class Distribution:
    kind: str
    args: tuple


@dataclass
class SweepSpec:
    file: str
    name: str
    diagram: str                                   # the (first) diagram's path
    diagrams: dict[str, str] = field(default_factory=dict)   # as written -> path (cwd-relative)
    fixed: dict[str, Any] = field(default_factory=dict)
    grid: dict[str, list] = field(default_factory=dict)
    zipped: dict[str, list] = field(default_factory=dict)
    samples: int = 0
    sample_seed: int = 0
    distributions: dict[str, Distribution] = field(default_factory=dict)
    repeat: int | None = None
    seed: int = 1
    metrics: list[Metric] = field(default_factory=list)
    where: dict[str, Location] = field(default_factory=dict)   # swept path -> its key
    start_from: str | None = None                  # ``from:``: a checkpoint (cwd-relative)

    @property
    def swept(self) -> list[str]:
        """The swept parameter paths, in table order (``diagram`` first when several)."""
        return ([DIAGRAM_KEY] if len(self.diagrams) > 1 else []) + list(self.grid) \
            + list(self.zipped) + list(self.distributions)


def set_item(path: str, value: Any) -> str:
    """``path=value`` for ``cosim.load(overrides=...)`` (JSON is YAML)."""
    return f"{path}={json.dumps(value)}"


class _P:
    def __init__(self, file: str, marks):
        self.file, self.marks, self.problems = file, marks, []

    def at(self, *path) -> Location:
        path = tuple(path)
        while path:
            if path in self.marks:
                return self.marks[path]
            path = path[:-1]
        return self.marks.get((), Location(self.file, 1, 1))

    def key(self, *path) -> Location:
        return self.marks.get(tuple(path) + (KEY,)) or self.at(*path)

    def add(self, message: str, where: Location, hint: str | None = None) -> None:
        self.problems.append(Problem(message, where, hint=hint))


def _is_num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _int(v, P: _P, path, what: str, low: int) -> int | None:
    if isinstance(v, bool) or not isinstance(v, int) or v < low:
        P.add(f"{what} must be a whole number >= {low}, got {v!r}", P.at(*path))
        return None
    return v


def _window(v, P: _P, path) -> tuple[float, float | None] | None:
    ok = isinstance(v, list) and len(v) == 2 and _is_num(v[0]) and \
        (v[1] is None or _is_num(v[1])) and (v[1] is None or v[1] > v[0]) and v[0] >= 0
    if not ok:
        P.add(f"window must be [t0, t1] with 0 <= t0 < t1 (t1 null: to the end), got {v!r}",
              P.at(*path), "e.g. window: [5, 64]")
        return None
    return float(v[0]), None if v[1] is None else float(v[1])


def _path_ok(p, P: _P, path) -> bool:
    if not isinstance(p, str) or not p or "=" in p or any(not s for s in p.split(".")) \
            or len(p.split(".")) < 2:
        P.add(f"{p!r} is not a --set path", P.key(*path),
              "e.g. kf.xi, parameters.robot.m, simulation.step")
        return False
    return True


def load_sweep(path: str | os.PathLike) -> SweepSpec:
    """Read and check a sweep file's structure (not yet against its diagram)."""
    data, marks, _ = load_file(path)
    file = os.fspath(path)
    P = _P(file, marks)
    if not isinstance(data, dict):
        raise DiagramError(Problem("a sweep file is a mapping (diagram:, grid:, metrics: ...)",
                                   P.at(), hint="see docs/sweeps.md"))
    for k in data:
        if k not in TOP_KEYS:
            close = difflib.get_close_matches(str(k), TOP_KEYS, n=1)
            P.add(f"unknown key {k!r}", P.key(k),
                  f"did you mean '{close[0]}'?" if close else f"allowed: {', '.join(TOP_KEYS)}")
    spec = SweepSpec(file, str(data.get("name") or Path(file).stem), "")
    diagram = data.get("diagram")
    names = diagram if isinstance(diagram, list) else [diagram]
    if diagram is None or not names or not all(isinstance(n, str) and n for n in names):
        P.add("the sweep names no diagram" if diagram is None else
              "diagram must be a path or a non-empty list of paths", P.at("diagram"),
              "diagram: path/to/diagram.yaml (relative to the sweep file)")
    else:
        for i, name in enumerate(names):
            where = P.at("diagram", i) if isinstance(diagram, list) else P.at("diagram")
            d = Path(os.path.normpath(Path(file).parent / name))
            if name in spec.diagrams:
                P.add(f"diagram {name!r} is listed twice", where, "list each diagram once")
            elif not d.is_file():
                P.add(f"diagram {name!r} not found (looked for {d})", where,
                      "paths are relative to the sweep file")
            spec.diagrams[name] = str(d)
        spec.diagram = spec.diagrams[names[0]]
        if len(names) > 1:
            spec.where[DIAGRAM_KEY] = P.key("diagram")

    if "from" in data:   # a checkpoint every run starts from (docs/sweeps.md)
        given = data["from"]
        ckpt = Path(os.path.normpath(Path(file).parent / str(given)))
        if not isinstance(given, str) or not given or not ckpt.is_file():
            P.add(f"from: checkpoint {given!r} not found (looked for {ckpt})", P.at("from"),
                  "a file written by cosim run --checkpoint-every, relative to the sweep file")
        spec.start_from = str(ckpt)

    fixed = data.get("set") or {}
    if not isinstance(fixed, dict):
        P.add("set must be a mapping of --set paths to values", P.at("set"),
              "e.g. set: {simulation.stop_time: 10}")
    else:
        spec.fixed = {k: v for k, v in fixed.items() if _path_ok(k, P, ("set", k))}

    for section in ("grid", "zip"):
        g = data.get(section)
        if g is None:
            continue
        if not isinstance(g, dict) or not g:
            P.add(f"{section} must be a mapping of --set paths to lists of values",
                  P.at(section), f"e.g. {section}: {{kf.xi: [1, 2, 3]}}")
            continue
        out = spec.grid if section == "grid" else spec.zipped
        for k, values in g.items():
            if not _path_ok(k, P, (section, k)):
                continue
            if not isinstance(values, list) or not values:
                P.add(f"{section} {k}: expected a non-empty list of values, got {values!r}",
                      P.at(section, k), f"e.g. {k}: [1, 2, 3]")
                continue
            out[k] = values
            spec.where[k] = P.key(section, k)
        if section == "zip" and len({len(v) for v in out.values()}) > 1:
            P.add("zip lists must have the same length, got " +
                  ", ".join(f"{k}: {len(v)}" for k, v in out.items()), P.at("zip"),
                  "zip varies its parameters together, value i of each in run i")

    s = data.get("samples")
    if s is not None:
        _samples(s, spec, P)

    if "repeat" in data:
        spec.repeat = _int(data["repeat"], P, ("repeat",), "repeat", 1)
    if "seed" in data:
        spec.seed = _int(data["seed"], P, ("seed",), "seed", 0) or 0
        if "repeat" not in data:
            P.add("seed is the seed of the first repeat: it needs repeat", P.key("seed"),
                  "add repeat: N, or set the seed with set: {simulation.seed: S}")

    for k in spec.swept:
        if k == SEED_PATH and spec.repeat is not None:
            P.add(f"{k} is swept and repeat sets it too", spec.where.get(k, P.at()),
                  "drop repeat, or stop sweeping simulation.seed")
    dup = [k for k in spec.swept if spec.swept.count(k) > 1]
    for k in dict.fromkeys(dup):
        P.add(f"{k} is swept twice", spec.where.get(k, P.at()), "sweep each path once")
    for k in spec.fixed:
        if k in spec.swept:
            P.add(f"{k} is both set and swept", P.key("set", k), "remove it from set")

    window = (0.0, None)
    if "window" in data:
        window = _window(data["window"], P, ("window",)) or window
    _metrics(data.get("metrics"), spec, window, P)

    if not P.problems:
        n = count_runs(spec)
        if n > MAX_RUNS:
            P.add(f"{n} runs: more than {MAX_RUNS}", P.at(), "sweep fewer values")
    if P.problems:
        raise DiagramError(P.problems)
    return spec


def _samples(s, spec: SweepSpec, P: _P) -> None:
    if not isinstance(s, dict):
        P.add("samples must be a mapping {n: N, seed: S, params: {...}}", P.at("samples"))
        return
    for k in s:
        if k not in ("n", "seed", "params"):
            P.add(f"unknown key {k!r} in samples", P.key("samples", k), "allowed: n, seed, params")
    spec.samples = _int(s.get("n"), P, ("samples", "n"), "samples.n", 1) or 0
    spec.sample_seed = _int(s.get("seed", 0), P, ("samples", "seed"), "samples.seed", 0) or 0
    params = s.get("params")
    if not isinstance(params, dict) or not params:
        P.add("samples.params must map --set paths to distributions", P.at("samples", "params"),
              "e.g. params: {rac.kp: {uniform: [1, 3]}}")
        return
    for k, d in params.items():
        path = ("samples", "params", k)
        if not _path_ok(k, P, path):
            continue
        kinds = ", ".join(f"{n}: {a}" for n, a in DISTRIBUTIONS.items())
        if not isinstance(d, dict) or len(d) != 1 or next(iter(d)) not in DISTRIBUTIONS:
            P.add(f"{k}: expected one distribution, got {d!r}", P.at(*path), kinds)
            continue
        kind, args = next(iter(d.items()))
        where = P.at(*path, kind)
        bad = None
        if kind == "choice":
            if not isinstance(args, list) or not args:
                bad = "choice needs a non-empty list of values"
        elif not (isinstance(args, list) and len(args) == 2 and all(_is_num(a) for a in args)):
            bad = f"{kind} needs two numbers {DISTRIBUTIONS[kind]}, got {args!r}"
        elif kind == "uniform" and not args[0] < args[1]:
            bad = f"uniform needs low < high, got {args!r}"
        elif kind == "normal" and not args[1] > 0:
            bad = f"normal needs std > 0, got {args!r}"
        elif kind == "loguniform" and not 0 < args[0] < args[1]:
            bad = f"loguniform needs 0 < low < high, got {args!r}"
        if bad:
            P.add(f"{k}: {bad}", where, f"{kind}: {DISTRIBUTIONS[kind]}")
            continue
        spec.distributions[k] = Distribution(kind, tuple(args))
        spec.where[k] = P.key(*path)
    if spec.distributions and "n" not in s:   # a bad n is reported where it stands
        P.add("samples.n is missing", P.at("samples"), "e.g. n: 10")


def _metrics(m, spec: SweepSpec, window, P: _P) -> None:
    if not isinstance(m, dict) or not m:
        P.add("the sweep declares no metrics", P.at("metrics"),
              "metrics: {max_err: max(abs(ref.y - plant.y))}")
        return
    for name, v in m.items():
        path = ("metrics", name)
        if not isinstance(name, str) or not name.isidentifier():
            P.add(f"metric name {name!r} must be a word (letters, digits, _)", P.key(*path))
            continue
        w = window
        if isinstance(v, dict):
            for k in v:
                if k not in ("expr", "window"):
                    P.add(f"unknown key {k!r} in metric {name}", P.key(*path, k),
                          "allowed: expr, window")
            if "window" in v:
                w = _window(v["window"], P, path + ("window",)) or window
            text, where = v.get("expr"), P.at(*path, "expr")
        else:
            text, where = v, P.at(*path)
        spec.where[f"metrics.{name}"] = where
        try:
            spec.metrics.append(parse_metric(name, text, w))
        except MetricError as exc:
            col = where.column + (exc.col - 1 if exc.col > 0 and isinstance(v, str) else 0)
            P.add(f"metric {name}: {exc}", Location(where.file, where.line, col),
                  exc.hint or f"functions: {', '.join(FUNCTIONS)}; signals: block.port[i]")


def count_runs(spec: SweepSpec) -> int:
    n = max(1, len(spec.diagrams))
    for v in spec.grid.values():
        n *= len(v)
    if spec.zipped:
        n *= len(next(iter(spec.zipped.values())))
    if spec.distributions:
        n *= spec.samples
    return n * (spec.repeat or 1)


# -- against the diagram ------------------------------------------------------------------
def check_against_diagram(spec: SweepSpec) -> dict[str, cosim.DiagramSpec]:
    """Load each diagram with the fixed overrides; check each swept path (with its first
    value) and each metric's signals. Raises DiagramError; returns the loaded diagrams by
    path."""
    fixed = [set_item(k, v) for k, v in spec.fixed.items()]
    out: dict[str, cosim.DiagramSpec] = {}
    problems: list[Problem] = []
    for path in dict.fromkeys(spec.diagrams.values() or [spec.diagram]):
        out[path] = diagram = cosim.load(path, fixed)   # its own problems, located there
        cosim.check(diagram)
        problems += _against(spec, path, diagram, fixed)
    if problems:
        raise DiagramError(problems)
    return out


def _against(spec: SweepSpec, path: str, diagram, fixed: list[str]) -> list[Problem]:
    problems: list[Problem] = []
    of = f" (in {Path(path).name})" if len(spec.diagrams) > 1 else ""
    firsts = {k: v[0] for k, v in {**spec.grid, **spec.zipped}.items()}
    for k, d in spec.distributions.items():
        firsts[k] = d.args[0]
    for k, v in firsts.items():
        why = _unknown_path(diagram, k)
        if why is None:
            try:
                cosim.check(cosim.load(path, fixed + [set_item(k, v)]))
            except DiagramError as exc:
                why = "; ".join(p.message if not p.block else f"block '{p.block}': {p.message}"
                                for p in exc.problems)
        if why:
            problems.append(Problem(f"{k}: {why}{of}", spec.where.get(k),
                                    hint="a swept path is a --set path of the diagram: "
                                         "block.param, parameters.name, simulation.key"))
    recorded = _recorded(diagram)
    for m in spec.metrics:
        for ref in m.signals:
            block = _block_of(ref, diagram.blocks)
            if block is None:
                first = ref.path.rsplit(".", 1)[0]          # block.port: all but the port
                close = difflib.get_close_matches(first, list(diagram.blocks), n=1)
                problems.append(Problem(f"metric {m.name}: no block named {first!r}{of}",
                                        _metric_where(spec, m.name),
                                        hint=f"did you mean '{close[0]}'?" if close else
                                        f"blocks: {', '.join(diagram.blocks)}"))
            elif recorded is not None and ref.resolve(recorded) is None:
                close = difflib.get_close_matches(ref.path, sorted(recorded), n=1)
                problems.append(Problem(f"metric {m.name}: signal {ref} is not recorded "
                                        f"by the diagram{of}", _metric_where(spec, m.name),
                                        hint=(f"did you mean '{close[0]}'? " if close else "")
                                        + "add it to the diagram's record.signals, e.g. "
                                          f"set: {{record.signals: [...]}}"))
    return problems


def _block_of(ref, blocks) -> str | None:
    """The longest dotted prefix of the metric signal's path that names a block (a port name
    must follow it), or None."""
    for name in ref.prefixes()[1:] + [ref.path.split(".")[0]]:
        if name in blocks:
            return name
    return None


def _metric_where(spec: SweepSpec, name: str) -> Location | None:
    return spec.where.get(f"metrics.{name}")


def _unknown_path(diagram, path: str) -> str | None:
    parts = path.split(".")
    if parts[0] != "parameters":
        return None                           # cosim.load / cosim.check judge the others
    node: Any = diagram.parameters
    for i, p in enumerate(parts[1:], 1):
        if not isinstance(node, dict) or p not in node:
            have = list(node) if isinstance(node, dict) else []
            close = difflib.get_close_matches(p, have, n=1)
            return (f"the diagram has no shared parameter {'.'.join(parts[:i + 1])!r}"
                    + (f" (did you mean '{close[0]}'?)" if close else ""))
        node = node[p]
    return None


def _recorded(diagram) -> set[str] | None:
    """``block.port`` of every recorded signal channel (None: every output is recorded)."""
    out = set()
    for s in diagram.record.signals:
        if s.kind != "signal":
            continue
        if s.signal is None:
            return None
        out.add(f"{s.signal.block}.{s.signal.port}")
    return out


# -- JSON Schema ----------------------------------------------------------------------------
def sweep_schema() -> dict:
    """The sweep file format as JSON Schema (docs/sweep.schema.json)."""
    value = {"description": "a value, as --set reads it"}
    path = {"type": "string", "pattern": r"^[^.=\s]+(\.[^.=\s]+)+$",
            "description": "a --set path: block.param, parameters.name, simulation.key"}
    window = {"type": "array", "minItems": 2, "maxItems": 2,
              "prefixItems": [{"type": "number", "minimum": 0},
                              {"type": ["number", "null"]}],
              "description": "[t0, t1] in seconds; t1 null: to the end of the run"}
    pair = {"type": "array", "items": {"type": "number"}, "minItems": 2, "maxItems": 2}
    dist = {"oneOf": [
        {"type": "object", "properties": {"uniform": pair}, "required": ["uniform"],
         "additionalProperties": False},
        {"type": "object", "properties": {"normal": pair}, "required": ["normal"],
         "additionalProperties": False},
        {"type": "object", "properties": {"loguniform": pair}, "required": ["loguniform"],
         "additionalProperties": False},
        {"type": "object", "properties": {"choice": {"type": "array", "minItems": 1}},
         "required": ["choice"], "additionalProperties": False}]}
    lists = {"type": "object", "minProperties": 1, "propertyNames": path,
             "additionalProperties": {"type": "array", "minItems": 1, "items": value}}
    expr = {"type": "string", "minLength": 1,
            "description": "a metric expression: " + ", ".join(FUNCTIONS) +
                           ", + - * / ** %, signals block.port, block.port[i], block.port.field"}
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://wmr-cosim/sweep.schema.json",
        "title": "wmr-cosim sweep file",
        "description": "A parameter sweep / Monte Carlo study over one diagram (docs/sweeps.md).",
        "type": "object",
        "required": ["diagram", "metrics"],
        "additionalProperties": False,
        "properties": {
            "name": {"type": "string"},
            "description": {"type": "string"},
            "diagram": {"oneOf": [{"type": "string", "minLength": 1},
                                  {"type": "array", "minItems": 1, "uniqueItems": True,
                                   "items": {"type": "string", "minLength": 1}}],
                        "description": "diagram file, relative to this file; a list: every "
                                       "run on each diagram (the outermost axis, column "
                                       "'diagram')"},
            "from": {"type": "string", "minLength": 1,
                     "description": "a checkpoint (cosim run --checkpoint-every) every run "
                                    "starts from, relative to this file (docs/sweeps.md)"},
            "set": {"type": "object", "propertyNames": path, "additionalProperties": value,
                    "description": "fixed overrides of every run"},
            "grid": {**lists, "description": "every combination of these values"},
            "zip": {**lists, "description": "lists of equal length, varied together"},
            "samples": {"type": "object", "required": ["n", "params"],
                        "additionalProperties": False,
                        "properties": {"n": {"type": "integer", "minimum": 1},
                                       "seed": {"type": "integer", "minimum": 0},
                                       "params": {"type": "object", "minProperties": 1,
                                                  "propertyNames": path,
                                                  "additionalProperties": dist}}},
            "repeat": {"type": "integer", "minimum": 1,
                       "description": "Monte Carlo repeats: simulation.seed = seed + i"},
            "seed": {"type": "integer", "minimum": 0, "description": "seed of the first repeat"},
            "window": window,
            "metrics": {"type": "object", "minProperties": 1,
                        "propertyNames": {"pattern": "^[A-Za-z_][A-Za-z0-9_]*$"},
                        "additionalProperties": {"oneOf": [
                            expr,
                            {"type": "object", "required": ["expr"],
                             "additionalProperties": False,
                             "properties": {"expr": expr, "window": window}}]}},
        },
    }


if __name__ == "__main__":  # python -m cosim.sweep.spec > docs/sweep.schema.json
    print(json.dumps(sweep_schema(), indent=2))
