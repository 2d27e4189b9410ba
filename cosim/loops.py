"""Solving an allowed algebraic loop in every step (and solver stage).

The loop's blocks are evaluated in a fixed order (a sweep). The tear variables z are the
outputs that feed back to a block at or before their own in the sweep; one sweep maps z to
G(z), and the solver seeks z = G(z), starting from the previous solution, until
``max|G(z) - z| <= tol * max(1, max|G(z)|)``.

Two methods (``simulation.algebraic_loops.method``):

- ``newton`` (default): chord Newton. The Jacobian dG/dz is taken by finite differences
  (two sweeps per tear value) the first time it is needed and kept while it works:
  z <- z + (I - dG/dz)^-1 (G(z) - z). For a linear loop (the paper's AFC loop is one) this
  converges in one update, so a step costs two sweeps; when convergence slows (the
  residual shrinks less than 10x per update) the Jacobian is taken again at the current z.
- ``anderson``: fixed-point iteration with Anderson acceleration (type II, memory 5);
  needs no Jacobian but several sweeps per solve.

A singular I - dG/dz falls back to Anderson. Non-convergence raises RunError naming the
loop, the time and the residual.
"""
from __future__ import annotations

import math

from typing import Callable, Sequence

import numpy as np

from .errors import RunError


class LoopSolver:
    """Callable ``solve(t)``: evaluates the loop's tasks until the tear values settle."""

    def __init__(self, label: str, tasks: Sequence[Callable[[float], None]],
                 tear: Sequence[list], tol: float, max_iter: int, method: str = "newton",
                 memory: int = 5):
        self.label = label
        self.tasks = tuple(tasks)
        self.tear = list(tear)
        self.tol = tol
        self.max_iter = max_iter
        self.method = method
        self.memory = memory
        self.iterations = 0   # sweeps, for statistics
        self.solves = 0
        self.jacobians = 0
        self._jinv: list[list[float]] | None = None
        env = {f"b{i}": b for i, b in enumerate(self.tear)}
        flat = " + ".join(f"b{i}" for i in range(len(self.tear))) or "[]"
        if len(self.tear) == 1:
            flat = "b0[:]"  # a copy, never the live buffer
        self._flatten = eval(f"lambda: {flat}", env)  # noqa: S307 - list concatenation

    def get_state(self):
        """What carries from one step to the next: the chord Jacobian's inverse (or None)."""
        return self._jinv

    def set_state(self, jinv) -> None:
        self._jinv = None if jinv is None else [list(map(float, r)) for r in jinv]

    # -- the per-step entry ---------------------------------------------------------------
    def __call__(self, t: float) -> None:
        z = self._flatten()
        self._sweep(t)
        g = self._flatten()
        self.solves += 1
        if self._residual(z, g) <= 0.0:
            return
        if self.method == "newton" and self._newton(t, z, g):
            return
        self._anderson(t, z, g)

    def _sweep(self, t: float) -> None:
        for f in self.tasks:
            f(t)
        self.iterations += 1

    def _residual(self, z, g) -> float:
        return residual(z, g, self.tol)

    def _write(self, values) -> None:
        i = 0
        for b in self.tear:
            n = len(b)
            b[:] = values[i:i + n]
            i += n

    # -- chord Newton -----------------------------------------------------------------
    def _newton(self, t, z, g) -> bool:
        """Return True when converged; False to fall back to Anderson."""
        prev = None
        for _ in range(self.max_iter):
            if self._jinv is None and not self._jacobian(t, z, g):
                return False
            r = [b - a for a, b in zip(z, g)]
            z = [a + sum(m * v for m, v in zip(row, r)) for a, row in zip(z, self._jinv)]
            self._write(z)
            self._sweep(t)
            g = self._flatten()
            res = self._residual(z, g)
            if res <= 0.0:
                return True
            size = max(abs(b - a) for a, b in zip(z, g))
            if size != size:
                return False
            if prev is not None and size > 0.1 * prev:
                self._jinv = None  # slow: refresh the Jacobian at the current point
            prev = size
        self._fail(t, z, g)
        return True  # not reached

    def _jacobian(self, t, z, g) -> bool:
        """(I - dG/dz)^-1 by central differences around z (restores the buffers).

        Central differences are exact for a linear loop up to rounding, so one Newton update
        then meets a tight tolerance; the 2n sweeps are paid once, not per step."""
        n = len(z)
        J = np.empty((n, n))
        for j in range(n):
            eps = 1e-4 * max(1.0, abs(z[j]))
            cols = []
            for sign in (1.0, -1.0):
                zj = list(z)
                zj[j] += sign * eps
                self._write(zj)
                self._sweep(t)
                cols.append(np.array(self._flatten()))
            J[:, j] = (cols[0] - cols[1]) / (2.0 * eps)
        self._write(z)
        self._sweep(t)  # buffers back to G(z)
        self.jacobians += 1
        A = np.eye(n) - J
        if not np.all(np.isfinite(A)) or np.linalg.cond(A) > 1e12:
            self._jinv = None
            return False
        self._jinv = np.linalg.inv(A).tolist()
        return True

    # -- Anderson ---------------------------------------------------------------------
    def _anderson(self, t, z, g) -> None:
        xs, gs = [np.array(z)], [np.array(g)]
        x_new = g_new = gs[-1]
        for _ in range(1, self.max_iter):
            f_hist = [gg - xx for xx, gg in zip(xs, gs)]
            m = min(self.memory, len(xs) - 1)
            if m == 0:
                x_new = gs[-1]
            else:
                dF = np.column_stack([f_hist[-i] - f_hist[-i - 1] for i in range(m, 0, -1)])
                dG = np.column_stack([gs[-i] - gs[-i - 1] for i in range(m, 0, -1)])
                gamma, *_ = np.linalg.lstsq(dF, f_hist[-1], rcond=None)
                x_new = gs[-1] - dG @ gamma
            self._write(x_new.tolist())
            self._sweep(t)
            g_new = np.array(self._flatten())
            if self._residual(x_new.tolist(), g_new.tolist()) <= 0.0:
                return
            if not np.all(np.isfinite(g_new)):
                break
            xs.append(x_new)
            gs.append(g_new)
            if len(xs) > self.memory + 1:
                xs.pop(0)
                gs.pop(0)
        self._fail(t, x_new.tolist(), g_new.tolist())

    def _fail(self, t, z, g) -> None:
        res = max((abs(b - a) for a, b in zip(z, g)), default=0.0)
        raise RunError(f"algebraic loop [{self.label}] did not converge in {self.max_iter} "
                       f"iterations (residual {res:.3g}, tolerance {self.tol:g}); check the "
                       f"loop gain or break the loop with a unit_delay", time=t)


def residual(z, g, tol: float) -> float:
    """max|g - z| minus tol * max(1, max|g|) (<= 0: converged; inf when not a number).
    Plain indexing only: the accelerated mode compiles this same function."""
    err, scale = 0.0, 1.0
    for i in range(len(z)):
        a, b = z[i], g[i]
        d = a - b
        if d < 0.0:
            d = -d
        if not d <= err:  # also catches NaN
            err = d
        if b > scale:
            scale = b
        elif -b > scale:
            scale = -b
    if err != err:
        return math.inf
    return err - tol * scale
