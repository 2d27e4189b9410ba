"""Generated step loops: the schedule compiled once into straight-line Python.

The interpreted loop (a ``for`` over task tuples and a generic Runge-Kutta over lists)
costs more per step than the blocks' own arithmetic in small diagrams. Before the run, the
master generates one function per diagram: task calls unrolled into direct calls of local
names, the solver's stages unrolled with explicit element indexing for small state vectors.
The solver's stages come from the method's tableau in :mod:`cosim.solvers` (there is no
method table here); behaviour is identical to its interpreted stepper (tests compare both).
The generated source is kept on the function as ``__source__`` for inspection.
"""
from __future__ import annotations

import math
from typing import Any, Callable, Sequence

from .solvers import tableau

UNROLL_MAX = 8  # state vectors up to this size get explicit element code


class _Src:
    def __init__(self):
        self.lines: list[str] = []
        self.env: dict[str, Any] = {}
        self._n = 0

    def bind(self, obj: Any, prefix: str) -> str:
        name = f"{prefix}{self._n}"
        self._n += 1
        self.env[name] = obj
        return name

    def emit(self, indent: int, text: str) -> None:
        self.lines.append("    " * indent + text)


def _calls(src: _Src, tasks: Sequence[Callable], indent: int, tvar: str, prefix: str) -> None:
    for f in tasks:
        src.emit(indent, f"{src.bind(f, prefix)}({tvar})")


def _stepper(src: _Src, method: str, states: Sequence[list], derivs: Sequence[Callable],
             minor: Sequence[Callable], indent: int) -> None:
    """Emit the solver step for t -> t+h (variables t, h in scope), from the method's
    :class:`~cosim.solvers.Tableau` (the terms and their order as the interpreter's)."""
    tab = tableau(method)
    xs = [src.bind(x, "X") for x in states]
    ds = [src.bind(d, "D") for d in derivs]
    sizes = [len(x) for x in states]
    # keep x0
    for i, (x, n) in enumerate(zip(xs, sizes)):
        if n <= UNROLL_MAX:
            src.emit(indent, ", ".join(f"x{i}_{j}" for j in range(n)) + f"{',' if n == 1 else ''} = {x}")
        else:
            src.emit(indent, f"x{i}_0 = {x}[:]")
    for s in range(tab.stages):
        ts = "t" if tab.c[s] == 0.0 else f"t{s}"
        if s:
            src.emit(indent, f"{ts} = t + {tab.c[s]!r} * h")
            for i, (x, n) in enumerate(zip(xs, sizes)):
                _combine(src, indent, x, i, n, tab.stage_terms(s))
            _calls(src, minor, indent, ts, "M")
        for i, d in enumerate(ds):
            src.emit(indent, f"k{s}_{i} = {d}({ts})")
    hb = "h"
    if tab.den != 1.0:
        hb = "hb"
        src.emit(indent, f"hb = h / {tab.den!r}")
    for i, (x, n) in enumerate(zip(xs, sizes)):
        _combine(src, indent, x, i, n, tab.final_terms(), hb)


def _combine(src: _Src, indent: int, x: str, i: int, n: int,
             terms: list[tuple[int, float]], h: str = "h") -> None:
    """Emit ``x = x0 + h * (sum coef * k_j)`` for state list ``x`` (number i, n elements),
    left to right like the interpreted stepper of :mod:`cosim.solvers`."""
    if n <= UNROLL_MAX:
        for e in range(n):
            rhs = " + ".join(f"{coef!r} * k{j}_{i}[{e}]" for j, coef in terms)
            src.emit(indent, f"{x}[{e}] = x{i}_{e} + {h} * ({rhs or '0.0'})")
    elif terms:
        inner = " + ".join(f"{coef!r} * q{j}" for j, coef in terms)
        zipped = ", ".join(f"k{j}_{i}" for j, _ in terms)
        qs = ", ".join(f"q{j}" for j, _ in terms)
        src.emit(indent, f"{x}[:] = [a + {h} * ({inner}) for a, {qs} in zip(x{i}_0, {zipped})]")
    else:
        src.emit(indent, f"{x}[:] = [a + {h} * 0.0 for a in x{i}_0]")


def compile_chunk(*, h: float, outputs: Sequence[Sequence[Callable]],
                  updates: Sequence[Sequence[Callable]], minor: Sequence[Callable],
                  states: Sequence[list], derivs: Sequence[Callable], method: str,
                  check: Callable[[], bool], report: Callable[[float], None],
                  captures: Sequence[Callable[[int], None]], every: int,
                  now: list) -> Callable[[int, int, int], None]:
    """Return ``run(k0, k1, last)`` executing major steps k0..k1-1 (outputs only at last).

    ``now[0]`` holds the current step index (for error messages and log timestamps)."""
    src = _Src()
    H = len(outputs)
    src.env.update(check=check, report=report, NOW=now, H=H, h=h)
    src.emit(0, "def run(k0, k1, last):")
    src.emit(1, "for k in range(k0, k1):")
    src.emit(2, "t = k * h")
    src.emit(2, "NOW[0] = k")
    if H == 1:
        _calls(src, outputs[0], 2, "t", "O")
    else:
        src.emit(2, "ph = k % H")
        src.env["OUTS"] = [tuple(o) for o in outputs]
        src.emit(2, "for f in OUTS[ph]:")
        src.emit(3, "f(t)")
    src.emit(2, "if not check():")
    src.emit(3, "report(t)")
    if captures:
        src.emit(2, f"if k % {int(every)} == 0:" if every > 1 else "if True:")
        for c in captures:
            src.emit(3, f"{src.bind(c, 'C')}(k)")
    src.emit(2, "if k == last:")
    src.emit(3, "break")
    if H == 1:
        _calls(src, updates[0], 2, "t", "U")
    elif any(updates):
        src.env["UPDS"] = [tuple(u) for u in updates]
        src.emit(2, "for f in UPDS[ph]:")
        src.emit(3, "f(t)")
    if states:
        _stepper(src, method, states, derivs, minor, 2)
    text = "\n".join(src.lines) + "\n"
    env = dict(src.env)
    env["math"] = math
    exec(compile(text, "<cosim generated step loop>", "exec"), env)  # noqa: S102
    run = env["run"]
    run.__source__ = text
    return run
