"""The metric expression language: a small, safe subset of Python expressions.

    max(abs(ref.pose[0] - plant.pose[0]))
    mean(hypot(ref.pose[0] - kf.pose[0], ref.pose[1] - kf.pose[1]))
    rms(plant.y - ref.y) * 1e3
    final(plant.y)

The text is parsed with :mod:`ast` and every node is checked against a whitelist; it is
evaluated by walking that tree, never with ``eval``. A *signal* is ``block.port`` (its one
field, or every field of a vector port), ``block.port[i]`` (the i-th field, 0-based) or
``block.port.field`` (a named field, e.g. ``plant.pose.x``). Block names may hold dots (a
subsystem's ``robot.plant``): a dotted name is read as the longest prefix that is a recorded
``block.port``, the one name after it (if any) as a field, so ``robot.plant.pose.x`` is the
field ``x`` of ``robot.plant.pose`` (:meth:`SignalRef.resolve`). Arithmetic (``+ - * / ** %``,
unary ``-``) works element-wise on series and numbers; ``abs``, ``sqrt`` and ``hypot`` are
element-wise; ``max``, ``min``, ``rms``, ``mean``, ``std``, ``final`` reduce a series to one
number (``max(a, b)`` of several arguments is the element-wise maximum). A metric must end
in one number. Series are taken on the time base of the first signal named, inside the
metric's ``window: [t0, t1]``; other signals are interpolated onto it.
"""
from __future__ import annotations

import ast
import difflib
import math
from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

MAX_EXPR_CHARS = 2000
MAX_NODES = 400

REDUCTIONS: dict[str, Callable[[np.ndarray], float]] = {
    "max": lambda a: float(np.nanmax(a)) if np.isfinite(a).any() else math.nan,
    "min": lambda a: float(np.nanmin(a)) if np.isfinite(a).any() else math.nan,
    "mean": lambda a: float(np.nanmean(a)) if np.isfinite(a).any() else math.nan,
    "rms": lambda a: float(math.sqrt(np.nanmean(a * a))) if np.isfinite(a).any() else math.nan,
    "std": lambda a: float(np.nanstd(a)) if np.isfinite(a).any() else math.nan,
    "final": lambda a: float(a[-1]) if a.size else math.nan,
}
ELEMENTWISE: dict[str, tuple[int, Callable]] = {   # name -> (arguments, function)
    "abs": (1, np.abs),
    "sqrt": (1, np.sqrt),
    "hypot": (2, np.hypot),
}
FUNCTIONS = tuple(sorted(set(REDUCTIONS) | set(ELEMENTWISE)))

_BINOPS = {ast.Add: np.add, ast.Sub: np.subtract, ast.Mult: np.multiply,
           ast.Div: np.divide, ast.Pow: np.power, ast.Mod: np.mod}
_UNARY = {ast.USub: np.negative, ast.UAdd: np.positive}


class MetricError(ValueError):
    """A metric that cannot be parsed or names something unknown; ``col`` is 1-based."""

    def __init__(self, message: str, col: int = 0, hint: str | None = None):
        super().__init__(message)
        self.col, self.hint = col, hint


@dataclass(frozen=True)
class SignalRef:
    """A dotted name, ``block.port`` optionally followed by ``.field``, with an optional
    field index; which dots split block, port and field is known only against the signals a
    diagram records (:meth:`resolve`)."""

    path: str
    index: int | None = None

    def __str__(self) -> str:
        return self.path if self.index is None else f"{self.path}[{self.index}]"

    def prefixes(self) -> list[str]:
        """The names this may denote a signal by, longest first (each has >= 2 parts)."""
        parts = self.path.split(".")
        return [".".join(parts[:k]) for k in range(len(parts), 1, -1)]

    def resolve(self, names) -> tuple[str, str | None] | None:
        """(signal ``block.port``, field name or None): the longest prefix of the path that
        is in ``names`` and at most one name after it (none if indexed); None if no fit."""
        for name in self.prefixes():
            if name in names:
                rest = self.path[len(name) + 1:]
                if not rest:
                    return name, None
                return (name, rest) if "." not in rest and self.index is None else None
        return None


@dataclass(frozen=True)
class Metric:
    name: str
    text: str
    tree: ast.Expression
    signals: tuple[SignalRef, ...]
    window: tuple[float, float | None] = (0.0, None)

    def evaluate(self, signals: Mapping[str, object]) -> float:
        """The metric's value from ``{"block.port": Signal}`` (``read_signals`` results keyed
        by ``block.port``)."""
        return evaluate(self, signals)


def parse_metric(name: str, text: str, window=(0.0, None)) -> Metric:
    """Parse and check a metric; raise MetricError for anything outside the language."""
    if not isinstance(text, str) or not text.strip():
        raise MetricError("a metric is an expression such as max(abs(ref.y - plant.y))")
    if len(text) > MAX_EXPR_CHARS:
        raise MetricError(f"longer than {MAX_EXPR_CHARS} characters")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise MetricError(f"not a valid expression: {exc.msg}", exc.offset or 0) from None
    if sum(1 for _ in ast.walk(tree)) > MAX_NODES:
        raise MetricError(f"more than {MAX_NODES} terms")
    refs: list[SignalRef] = []
    kind = _check(tree.body, refs)
    if kind != "number":
        raise MetricError("the metric is a series, not one number",
                          hint="reduce it: max(...), min(...), mean(...), rms(...), final(...)")
    if not refs:
        raise MetricError("the metric names no signal", hint="e.g. max(abs(plant.y))")
    return Metric(name, text.strip(), tree, tuple(dict.fromkeys(refs)), window)


def _col(node) -> int:
    return getattr(node, "col_offset", -1) + 1


def _signal(node) -> SignalRef | None:
    """A signal reference, or None if ``node`` is not one."""
    if isinstance(node, ast.Subscript):
        base = _signal(node.value)
        if base is None or base.index is not None:
            return None
        idx = node.slice
        if not (isinstance(idx, ast.Constant) and type(idx.value) is int and idx.value >= 0):
            raise MetricError("an index is a whole number >= 0, e.g. plant.pose[0]", _col(idx))
        return SignalRef(base.path, index=idx.value)
    if isinstance(node, ast.Attribute):
        parts = [node.attr]
        while isinstance(node.value, ast.Attribute):
            node = node.value
            parts.append(node.attr)
        if isinstance(node.value, ast.Name):
            return SignalRef(".".join([node.value.id, *reversed(parts)]))
    return None


def _check(node, refs: list[SignalRef]) -> str:
    """'number' or 'series'; MetricError for a node outside the language."""
    if isinstance(node, ast.Constant):
        if type(node.value) in (int, float):
            return "number"
        raise MetricError(f"only numbers are allowed as constants, got {node.value!r}", _col(node))
    if isinstance(node, (ast.Attribute, ast.Subscript)):
        ref = _signal(node)
        if ref is None:
            raise MetricError("expected a signal block.port, block.port[i] or block.port.field",
                              _col(node))
        refs.append(ref)
        return "series"
    if isinstance(node, ast.Name):
        hint = "a signal is block.port, e.g. plant.y" if node.id not in FUNCTIONS else \
            f"call it: {node.id}(...)"
        raise MetricError(f"unknown name {node.id!r}", _col(node), hint)
    if isinstance(node, ast.BinOp):
        if type(node.op) not in _BINOPS:
            raise MetricError("operator not allowed (use + - * / ** %)", _col(node))
        a, b = _check(node.left, refs), _check(node.right, refs)
        return "series" if "series" in (a, b) else "number"
    if isinstance(node, ast.UnaryOp):
        if type(node.op) not in _UNARY:
            raise MetricError("operator not allowed (use + - * / ** %)", _col(node))
        return _check(node.operand, refs)
    if isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name):
            raise MetricError("only the listed functions can be called", _col(node),
                              f"functions: {', '.join(FUNCTIONS)}")
        fn = node.func.id
        if fn not in FUNCTIONS:
            close = difflib.get_close_matches(fn, FUNCTIONS, n=1)
            raise MetricError(f"unknown function {fn!r}", _col(node),
                              f"did you mean '{close[0]}'?" if close else
                              f"functions: {', '.join(FUNCTIONS)}")
        if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
            raise MetricError(f"{fn}() takes plain arguments only", _col(node))
        kinds = [_check(a, refs) for a in node.args]
        if fn in ELEMENTWISE:
            n = ELEMENTWISE[fn][0]
            if len(kinds) != n:
                raise MetricError(f"{fn}() takes {n} argument{'s' if n > 1 else ''}, "
                                  f"got {len(kinds)}", _col(node))
            return "series" if "series" in kinds else "number"
        if not kinds:
            raise MetricError(f"{fn}() needs an argument", _col(node))
        if len(kinds) > 1:
            if fn not in ("max", "min"):
                raise MetricError(f"{fn}() takes one argument, got {len(kinds)}", _col(node))
            return "series" if "series" in kinds else "number"
        return "number"
    raise MetricError(f"{type(node).__name__.lower()} is not allowed in a metric", _col(node),
                      f"use numbers, signals, + - * / ** and {', '.join(FUNCTIONS)}")


# -- evaluation -------------------------------------------------------------------------
def field_names(signal) -> list[str]:
    return list(signal.fields)


def check_signal(ref: SignalRef, signals: Mapping[str, object]) -> str | None:
    """Why ``ref`` names no channel of ``signals`` (by ``block.port``), or does not fit its
    fields (None: it fits)."""
    found = ref.resolve(signals)
    if found is None:
        return f"no signal {ref} in the trace"
    name, field = found
    fields = field_names(signals[name])
    if ref.index is not None and ref.index >= len(fields):
        return f"{ref} is out of range: {name} has {len(fields)} fields ({', '.join(fields)})"
    if field is not None and field not in fields:
        return f"{name} has no field {field!r} (fields: {', '.join(fields)})"
    return None


def _column(signal, ref: SignalRef, field: str | None) -> np.ndarray:
    names = field_names(signal)
    if ref.index is not None:
        return np.asarray(signal[names[ref.index]], dtype=float)
    if field is not None:
        return np.asarray(signal[field], dtype=float)
    if len(names) == 1:
        return np.asarray(signal[names[0]], dtype=float)
    return np.column_stack([signal[n] for n in names]).astype(float)


def evaluate(metric: Metric, signals: Mapping[str, object]) -> float:
    first = signals[metric.signals[0].resolve(signals)[0]]
    t = np.asarray(first.t, dtype=float)
    t0, t1 = metric.window
    keep = (t >= t0) & (t <= (math.inf if t1 is None else t1))
    tw = t[keep]
    cache: dict[SignalRef, np.ndarray] = {}

    def series(ref: SignalRef) -> np.ndarray:
        if ref not in cache:
            name, field = ref.resolve(signals)
            sig = signals[name]
            col = _column(sig, ref, field)
            st = np.asarray(sig.t, dtype=float)
            if st.shape == t.shape and np.array_equal(st, t):
                cache[ref] = col[keep]
            elif col.ndim == 1:
                cache[ref] = np.interp(tw, st, col, left=math.nan, right=math.nan)
            else:
                cache[ref] = np.column_stack([np.interp(tw, st, c, left=math.nan, right=math.nan)
                                              for c in col.T])
        return cache[ref]

    def ev(node):
        if isinstance(node, ast.Constant):
            return float(node.value)
        if isinstance(node, (ast.Attribute, ast.Subscript)):
            return series(_signal(node))
        if isinstance(node, ast.BinOp):
            return _BINOPS[type(node.op)](ev(node.left), ev(node.right))
        if isinstance(node, ast.UnaryOp):
            return _UNARY[type(node.op)](ev(node.operand))
        fn = node.func.id
        args = [ev(a) for a in node.args]
        if fn in ELEMENTWISE:
            return ELEMENTWISE[fn][1](*args)
        if len(args) > 1:
            out = args[0]
            for a in args[1:]:
                out = (np.fmax if fn == "max" else np.fmin)(out, a)
            return out
        a = np.asarray(args[0], dtype=float)
        return REDUCTIONS[fn](a.reshape(-1) if a.ndim > 1 else a) if a.ndim else float(a)

    with np.errstate(all="ignore"):
        value = ev(metric.tree.body)
    value = np.asarray(value, dtype=float)
    return float(value) if value.ndim == 0 else math.nan
