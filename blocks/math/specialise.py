"""Per-instance specialised step functions, generated once in ``initialize``.

A generic block (gain, sum, sine, mux, ...) knows its sizes and constants only after sizes
are resolved. In ``initialize`` it hands its one definition to :class:`ElementMath`, which
generates the body of a fast ``output`` for those sizes (element code unrolled up to
``UNROLL`` elements, a loop beyond) and installs it with :func:`compile_function`: a
closure over the block's bound port lists and constants, with no attribute lookups,
branches on modes or per-call loops. No block writes generated source by hand. The instance
attribute overrides the class's ``output``; the engine takes ``output`` after
``initialize``. Ports are never rebound, so closures may capture the lists.

The math is written once: a block states it as a small per-element function of one return
expression (gain: ``k * u``, sum: ``s * u`` added up, sine: ``bias + amplitude *
sin(frequency * t + phase)`` ...) and :class:`ElementMath` both evaluates it as plain calls
(the class's ``output``, the readable reference) and derives the fast ``output`` from it
by inlining the expression per element.

Generated code must compute exactly what the reference method does (same operations in
the same order, so the same floats, signed zeros and NaNs). Only exact rewrites are made:
``1.0 * x`` is ``x``, ``-1.0 * x`` is ``-x``, ``x + -0.0`` is ``x``.
"""
from __future__ import annotations

import ast
import copy
import inspect
import itertools
import linecache
import math
import textwrap
from typing import Any, Callable, Sequence

UNROLL = 8
"""Element count up to which element code is unrolled; a loop beyond."""

_serial = itertools.count(1)


def compile_function(name: str, args: str, lines: list[str], env: dict[str, Any],
                     owner: Any = None) -> Callable:
    """A function ``name(args)`` with body ``lines``, closing over the values in ``env``.

    ``owner`` (the block) is kept in the frame's locals as ``self`` so that the engine's
    error reports still name the block when the generated code raises. The source is
    registered with ``linecache`` (tracebacks show it) and kept as ``fn.source``.
    """
    env = dict(env)
    if owner is not None:
        env["self"] = owner
    names = sorted(env)
    body = [f"        {line}" for line in (lines or ["pass"])]
    if owner is not None:  # unreachable reference: makes `self` a free variable of the frame
        body += ["        return", "        self"]
    src = "\n".join([f"def _factory({', '.join(names)}):", f"    def {name}({args}):", *body,
                     f"    return {name}", ""])
    filename = f"<specialised {name} #{next(_serial)}>"
    namespace: dict[str, Any] = {}
    exec(compile(src, filename, "exec"), namespace)  # noqa: S102 - source built from numbers
    linecache.cache[filename] = (len(src), None, src.splitlines(True), filename)
    fn = namespace["_factory"](**{k: env[k] for k in names})
    fn.source = src
    return fn


def literal(value: float, env: dict[str, Any]) -> str:
    """Source for the float ``value``: an exact literal if finite, else a name put in env."""
    v = float(value)
    if math.isfinite(v):
        text = repr(v)  # repr round-trips exactly
        return f"({text})" if text.startswith("-") else text
    name = f"_c{len(env)}"
    env[name] = v
    return name


# ---- the math once: per-element functions, evaluated or inlined ------------------------

TIME = "t"
"""Binding of an element-function argument to the time argument of ``output(t)``."""


def expression_of(fn: Callable) -> ast.expr:
    """The return expression of ``fn``, whose body is (a docstring and) one ``return``."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(fn)))
    body = [s for s in tree.body[0].body
            if not (isinstance(s, ast.Expr) and isinstance(s.value, ast.Constant))]
    if len(body) != 1 or not isinstance(body[0], ast.Return):
        raise TypeError(f"{fn.__name__}: an element function is one return expression")
    return body[0].value


def _const(node) -> float | None:
    if isinstance(node, ast.Constant) and isinstance(node.value, float):
        return node.value
    return None


def _is(node, value: float) -> bool:
    c = _const(node)
    return c is not None and c == value and math.copysign(1.0, c) == math.copysign(1.0, value)


class _Inline(ast.NodeTransformer):
    """Substitute the arguments, then make only exact rewrites: ``1.0 * x`` is x, ``-1.0 * x``
    is -x, ``x + -0.0`` is x, ``x - 0.0`` is x, ``x + -y`` is x - y; where the sign of a zero
    result cannot show (under ``c + ...`` with c not -0.0, through products with constants,
    negation and odd functions like sin), ``x + 0.0`` is x too."""

    ODD = {"sin", "tan", "asin", "atan", "sinh", "tanh"}

    def __init__(self, values: dict[str, ast.expr]):
        self.values = values

    def visit_Name(self, node):
        return copy.deepcopy(self.values[node.id]) if node.id in self.values else node


def _rewrite(node, blind):
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        node.operand = _rewrite(node.operand, blind)
        return node
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) \
            and node.func.id in _Inline.ODD and len(node.args) == 1:
        node.args = [_rewrite(node.args[0], blind)]
        return node
    if not isinstance(node, ast.BinOp):
        for name, value in ast.iter_fields(node):
            if isinstance(value, ast.expr):
                setattr(node, name, _rewrite(value, False))
            elif isinstance(value, list):
                setattr(node, name, [_rewrite(v, False) if isinstance(v, ast.expr) else v
                                     for v in value])
        return node
    op, left, right = node.op, node.left, node.right
    if isinstance(op, ast.Mult):
        lc, rc = _const(left), _const(right)
        left = _rewrite(left, blind if rc is not None else False)
        right = _rewrite(right, blind if lc is not None else False)
        for c, other in ((lc, right), (rc, left)):
            if c is not None and c == 1.0:
                return other
            if c is not None and c == -1.0:
                return ast.UnaryOp(op=ast.USub(), operand=other)
    elif isinstance(op, ast.Add):
        lc, rc = _const(left), _const(right)
        left = _rewrite(left, rc is not None and not _is(right, -0.0) or blind)
        right = _rewrite(right, lc is not None and not _is(left, -0.0) or blind)
        if _is(right, -0.0) or (blind and _is(right, 0.0)):
            return left
        if _is(left, -0.0) or (blind and _is(left, 0.0)):
            return right
        if isinstance(right, ast.UnaryOp) and isinstance(right.op, ast.USub):
            return ast.BinOp(left=left, op=ast.Sub(), right=right.operand)
    elif isinstance(op, ast.Sub):
        left, right = _rewrite(left, blind), _rewrite(right, False)
        if _is(right, 0.0):
            return left
    else:
        left, right = _rewrite(left, False), _rewrite(right, False)
    node.left, node.right = left, right
    return node


class ElementMath:
    """A block's math, written once as a per-element function ``fn`` (one return
    expression), and the output it defines: ``y[i] = fn(**row_i)``, or with several terms
    per row ``y[i] = start + fn(**term_1) + fn(**term_2) ...`` summed left to right.

    Each argument of a term is a float constant, a signal element ``(list, index)`` read at
    call time, or :data:`TIME`. :meth:`evaluate` runs the definition as plain calls (the
    readable reference); :meth:`compile` derives the fast ``output`` from the same
    function: its expression inlined per element with the constants as exact literals and
    only exact rewrites (the same floats, signed zeros and NaNs), unrolled up to ``UNROLL``
    elements, beyond as one loop when every row has the same shape.
    """

    def __init__(self, fn: Callable, y: list | None, rows: Sequence[Sequence[dict]],
                 start: float | None = None, targets: Sequence[tuple[list, int]] | None = None):
        self.fn, self.y, self.start = fn, y, start
        self.rows = [list(terms) for terms in rows]
        # where row i is stored: y[i], or targets[i] = (list, index) (e.g. a demux's outputs)
        self.targets = list(targets) if targets is not None else [(y, i)
                                                                   for i in range(len(rows))]
        self._own_targets = targets is None
        # all rows are computed before any is stored when a row reads another row's element
        # (y may be an input list itself, e.g. a matrix gain in a loop)
        stored = {(id(lst), j) for lst, j in self.targets}
        self._crossed = any(isinstance(v, tuple) and (id(v[0]), v[1]) in stored
                            and (v[0], v[1]) != self.targets[i]
                            for i, terms in enumerate(self.rows) for term in terms
                            for v in term.values())

    def evaluate(self, t: float) -> None:
        """The definition run as it reads (also the reference the tests compare with)."""
        fn, start, values = self.fn, self.start, []
        for i, terms in enumerate(self.rows):
            acc = start
            for term in terms:
                v = fn(**{k: t if a is TIME else a[0][a[1]] if isinstance(a, tuple) else a
                          for k, a in term.items()})
                acc = v if acc is None else acc + v
            if self._crossed:
                values.append(acc)
            else:
                lst, j = self.targets[i]
                lst[j] = acc
        for (lst, j), v in zip(self.targets, values):
            lst[j] = v

    def constant(self) -> bool:
        """No row reads a signal or the time: the output never changes after the first
        evaluation."""
        return not any(a is TIME or isinstance(a, tuple)
                       for terms in self.rows for term in terms for a in term.values())

    def compile(self, name: str, owner: Any = None, once: bool = False) -> Callable:
        """The fast ``output(t)`` derived from ``fn``.

        Derived, exact shortcuts: with ``once`` (for outputs no one else writes), a constant
        definition is evaluated here and the per-step output does nothing; runs of more
        than ``UNROLL`` plain copies of consecutive elements (``fn`` returning its argument)
        become one slice copy."""
        if once and self.constant():
            self.evaluate(0.0)
            return compile_function(name, "t", [], {}, owner=owner)
        expr = expression_of(self.fn)
        if isinstance(expr, ast.Name) and not self._crossed and all(
                len(terms) == 1 and self.start is None for terms in self.rows):
            return self._copies(name, expr.id, owner)
        uses = {}
        for node in ast.walk(expr):
            if isinstance(node, ast.Name):
                uses[node.id] = uses.get(node.id, 0) + 1
        env = {k: v for k, v in self.fn.__globals__.items()
               if k in uses and k not in inspect.signature(self.fn).parameters}
        lists: dict[int, str] = {}
        n = len(self.rows)
        loop = n > UNROLL and self._own_targets and self._uniform()
        if loop:
            env["y"] = self.y
        if not loop and (n > UNROLL * UNROLL or sum(map(len, self.rows)) > UNROLL * UNROLL):
            env["evaluate"] = self.evaluate
            return compile_function(name, "t", ["evaluate(t)"], env, owner=owner)

        def signal(lst: list, index) -> str:
            key = lists.setdefault(id(lst), f"s{len(lists)}")
            env[key] = lst
            return f"{key}[{index}]"

        def target(i: int) -> str:
            return signal(*self.targets[i])

        def row_source(i, terms, lines):
            parts = [] if self.start is None else [ast.Constant(float(self.start))]
            for j, term in enumerate(terms):
                values = {}
                for k, a in term.items():
                    if a is TIME:
                        values[k] = ast.Name(id="t")
                        continue
                    if isinstance(a, tuple):
                        text = signal(a[0], "i" if loop else a[1])
                    elif loop and len({repr(float(r[j][k])) for r in self.rows}) > 1:
                        table = f"c{j}_{k}"
                        env[table] = tuple(r[j][k] for r in self.rows)
                        text = f"{table}[i]"
                    else:
                        text = literal(a, env)
                        if not text.startswith("_c"):
                            values[k] = ast.Constant(float(a))
                            continue
                    if uses.get(k, 0) > 1:  # read once, like the definition does
                        local = f"v{j}_{k}"
                        lines.append(f"{local} = {text}")
                        text = local
                    values[k] = ast.parse(text, mode="eval").body
                node = _Inline(values).visit(copy.deepcopy(expr))
                parts.append(node)
            tree = parts[0]
            for part in parts[1:]:
                tree = ast.BinOp(left=tree, op=ast.Add(), right=part)
            return ast.unparse(_rewrite(tree, False))

        lines: list[str] = []
        if loop:
            body: list[str] = []
            value = row_source("i", self.rows[0], body)
            lines = [f"for i in range({n}):"] + [f"    {ln}" for ln in body + [f"y[i] = {value}"]]
        else:
            stores = []
            for i, terms in enumerate(self.rows):
                value = row_source(i, terms, lines)
                if self._crossed:
                    lines.append(f"a{i} = {value}")
                    stores.append(f"{target(i)} = a{i}")
                else:
                    lines.append(f"{target(i)} = {value}")
            lines += stores
        return compile_function(name, "t", lines, env, owner=owner)

    def _copies(self, name: str, arg: str, owner: Any) -> Callable:
        """Rows that copy one element each: element stores, a slice per longer run."""
        env: dict[str, Any] = {}
        names: dict[int, str] = {}

        def key(lst: list) -> str:
            k = names.setdefault(id(lst), f"s{len(names)}")
            env[k] = lst
            return k

        runs: list[list] = []  # [dst list, dst start, src list, src start, length]
        for (dst, i), terms in zip(self.targets, self.rows):
            a = terms[0][arg]
            src, j = (a if isinstance(a, tuple) else (None, a))
            last = runs[-1] if runs else None
            if last and src is not None and last[0] is dst and last[2] is src \
                    and last[1] + last[4] == i and last[3] + last[4] == j:
                last[4] += 1
            else:
                runs.append([dst, i, src, j, 1])
        lines = []
        for dst, i, src, j, n in runs:
            d = key(dst)
            if src is None:
                lines.append(f"{d}[{i}] = {'t' if j is TIME else literal(j, env)}")
            elif n > UNROLL:
                lines.append(f"{d}[{i}:{i + n}] = {key(src)}[{j}:{j + n}]")
            else:
                lines += [f"{d}[{i + m}] = {key(src)}[{j + m}]" for m in range(n)]
        return compile_function(name, "t", lines, env, owner=owner)

    def _uniform(self) -> bool:
        """Every row has the same terms reading the same lists at the row's own index."""
        first = self.rows[0]
        for i, terms in enumerate(self.rows):
            if len(terms) != len(first):
                return False
            for term, model in zip(terms, first):
                for k, a in term.items():
                    m = model[k]
                    if isinstance(a, tuple) != isinstance(m, tuple) or (a is TIME) != (m is TIME):
                        return False
                    if isinstance(a, tuple) and (a[0] is not m[0] or a[1] != i):
                        return False
        return not self._crossed
