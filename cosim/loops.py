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

The algorithm is written once, in :func:`make_solver`: plain functions over float64
sequences (indexing only, so Python lists here and numpy arrays in the accelerated mode,
which compiles the very same functions with numba; docs/accelerated.md).
"""
from __future__ import annotations

import math

from typing import Callable, Sequence

import numpy as np

from .errors import RunError

# A loop's state row ``st`` (LoopSolver.state; a row of the accelerated mode's LS array):
RESIDUAL, HELD, SWEEPS, SOLVES, JACOBIANS, TOL, MAX_ITER, METHOD = range(8)
HEAD = 8             # st[HEAD + a * n + b]: (I - dG/dz)^-1 row by row, valid if st[HELD]
MEMORY = 5           # Anderson's memory
NEWTON = 1.0         # st[METHOD]: 1 newton, 0 anderson
EPS = 2.220446049250313e-16   # numpy's float64 eps: lstsq's rcond is EPS * max(rows, cols)


def plain(fn):
    """The interpreted mode's ``jit``: the function itself."""
    return fn


def work_sizes(n: int, memory: int = MEMORY) -> tuple[int, int]:
    """Lengths of a solve's ``tmp`` and ``hist`` work sequences for n tear values."""
    return 2 * n, 2 * (memory + 1) * n


def make_solver(sweep, read, write, jit=plain, hot=None, memory: int = MEMORY):
    """``solve(env, t, st, z, g, tmp, hist) -> bool`` (False: not converged, the residual
    in ``st[RESIDUAL]``) over a loop given as three functions of an opaque ``env``:
    ``sweep(env, t)`` evaluates the loop's blocks, ``read(env, v)`` copies the tear values
    into v, ``write(env, v)`` copies v into them. ``z``, ``g`` (n each), ``tmp`` and
    ``hist`` (:func:`work_sizes`) are work space; nothing is allocated per solve on the
    Newton path. ``jit`` is applied to every function (numba's ``register_jitable``),
    ``hot`` (default ``jit``) instead to those of the Newton path inside ``solve`` (the
    accelerated mode inlines them)."""
    hot = hot or jit

    @hot
    def probe(env, t, st, v, out):
        """out[:n] <- G(v[:n]) (one sweep)."""
        write(env, v)
        sweep(env, t)
        st[SWEEPS] += 1.0
        read(env, out)

    @jit
    def jacobian(env, t, st, z, tmp):
        """(I - dG/dz)^-1 into st by central differences around z (restores the tear values
        to G(z)); False if singular. Central differences are exact for a linear loop up to
        rounding, so one Newton update then meets a tight tolerance; the 2n sweeps are paid
        once, not per step."""
        n = len(z)
        J = np.empty((n, n))
        for j in range(n):
            eps = 1e-4 * max(1.0, abs(z[j]))
            for a in range(n):
                tmp[a] = z[a]
            tmp[j] += eps
            probe(env, t, st, tmp, tmp)
            for a in range(n):
                tmp[n + a] = tmp[a]     # G(z + eps e_j)
                tmp[a] = z[a]
            tmp[j] += -eps
            probe(env, t, st, tmp, tmp)      # G(z - eps e_j)
            for a in range(n):
                J[a, j] = (tmp[n + a] - tmp[a]) / (2.0 * eps)
        write(env, z)
        sweep(env, t)
        st[SWEEPS] += 1.0
        st[JACOBIANS] += 1.0
        return keep_inverse(J, st)

    @hot
    def newton(env, t, st, z, g, tmp):
        """1 converged, 0 fall back to Anderson, 2 failed (residual in st)."""
        n = len(z)
        tol = st[TOL]
        prev = -1.0
        for _ in range(int(st[MAX_ITER])):
            if st[HELD] == 0.0 and not jacobian(env, t, st, z, tmp):
                return 0
            for a in range(n):
                tmp[a] = g[a] - z[a]
            for a in range(n):
                acc = 0.0
                row = HEAD + a * n
                for b in range(n):
                    acc = acc + st[row + b] * tmp[b]
                z[a] = z[a] + acc
            probe(env, t, st, z, g)
            if residual(z, g, tol) <= 0.0:
                return 1
            size = largest(z, g)
            if size != size:
                return 0
            if prev >= 0.0 and size > 0.1 * prev:
                st[HELD] = 0.0   # slow: refresh the Jacobian at the current point
            prev = size
        st[RESIDUAL] = largest(z, g)
        return 2

    @jit
    def anderson(env, t, st, z, g, hist):
        """Type II, ``memory`` differences; history rows (x, then G(x)) in hist."""
        n = len(z)
        tol = st[TOL]
        gs = (memory + 1) * n          # hist[r * n + e]: x_r; hist[gs + r * n + e]: G(x_r)
        for e in range(n):
            hist[e] = z[e]
            hist[gs + e] = g[e]
        cnt = 1
        for _ in range(1, int(st[MAX_ITER])):
            m = min(memory, cnt - 1)
            last = (cnt - 1) * n
            if m == 0:
                for e in range(n):
                    z[e] = hist[gs + last + e]
            else:
                dF = np.empty((n, m))
                dG = np.empty((n, m))
                f_last = np.empty(n)
                for c in range(m):
                    a, b = (cnt - m + c) * n, (cnt - m + c - 1) * n
                    for e in range(n):
                        dF[e, c] = ((hist[gs + a + e] - hist[a + e])
                                    - (hist[gs + b + e] - hist[b + e]))
                        dG[e, c] = hist[gs + a + e] - hist[gs + b + e]
                for e in range(n):
                    f_last[e] = hist[gs + last + e] - hist[last + e]
                gamma = np.linalg.lstsq(dF, f_last, rcond=EPS * max(n, m))[0]
                step = dG @ gamma
                for e in range(n):
                    z[e] = float(hist[gs + last + e] - step[e])
            probe(env, t, st, z, g)
            if residual(z, g, tol) <= 0.0:
                return True
            if not finite(g):
                break
            if cnt == memory + 1:
                for r in range((cnt - 1) * n):
                    hist[r] = hist[r + n]
                    hist[gs + r] = hist[gs + r + n]
                cnt -= 1
            row = cnt * n
            for e in range(n):
                hist[row + e] = z[e]
                hist[gs + row + e] = g[e]
            cnt += 1
        st[RESIDUAL] = largest(z, g)
        return False

    @jit
    def solve(env, t, st, z, g, tmp, hist):
        read(env, z)
        sweep(env, t)
        st[SWEEPS] += 1.0
        read(env, g)
        st[SOLVES] += 1.0
        if residual(z, g, st[TOL]) <= 0.0:
            return True
        if st[METHOD] == NEWTON:
            r = newton(env, t, st, z, g, tmp)
            if r == 1:
                return True
            if r == 2:
                return False
        return anderson(env, t, st, z, g, hist)

    return solve


class LoopSolver:
    """Callable ``solve(t)``: evaluates the loop's tasks until the tear values settle."""

    def __init__(self, label: str, tasks: Sequence[Callable[[float], None]],
                 tear: Sequence[list], tol: float, max_iter: int, method: str = "newton",
                 memory: int = MEMORY):
        self.label = label
        self.tasks = tuple(tasks)
        self.tear = list(tear)
        self.max_iter = max_iter
        self.method = method
        n = sum(len(b) for b in self.tear)
        self.n = n
        self.state = [0.0] * (HEAD + n * n)
        st = self.state
        st[TOL], st[MAX_ITER] = tol, float(max_iter)
        st[METHOD] = NEWTON if method == "newton" else 0.0
        self.z, self.g = [0.0] * n, [0.0] * n
        ntmp, nhist = work_sizes(n, memory)
        self.tmp, self.hist = [0.0] * ntmp, [0.0] * nhist
        self._solve = make_solver(*_tear_access(self.tasks, self.tear), memory=memory)

    tol = property(lambda self: self.state[TOL])
    iterations = property(lambda self: int(self.state[SWEEPS]))   # for statistics
    solves = property(lambda self: int(self.state[SOLVES]))
    jacobians = property(lambda self: int(self.state[JACOBIANS]))

    def get_state(self):
        """What carries from one step to the next: the chord Jacobian's inverse (or None)."""
        st, n = self.state, self.n
        if not st[HELD]:
            return None
        return [st[HEAD + a * n:HEAD + (a + 1) * n] for a in range(n)]

    def set_state(self, jinv) -> None:
        st, n = self.state, self.n
        st[HELD] = 0.0 if jinv is None else 1.0
        if jinv is not None:
            st[HEAD:HEAD + n * n] = [float(v) for row in jinv for v in row]

    def __call__(self, t: float) -> None:
        if not self._solve(None, t, self.state, self.z, self.g, self.tmp, self.hist):
            raise failure(self.label, self.max_iter, self.state[RESIDUAL], self.tol, t)


def _tear_access(tasks, tear):
    """The interpreted (sweep, read, write) of a loop over its task tuple and tear lists."""
    def sweep(env, t):
        for f in tasks:
            f(t)
    env = {f"b{i}": b for i, b in enumerate(tear)}
    flat = " + ".join(f"b{i}" for i in range(len(tear))) or "[]"
    writes, i = [], 0
    for k, b in enumerate(tear):
        writes.append(f"  b{k}[:] = v[{i}:{i + len(b)}]")
        i += len(b)
    n = sum(len(b) for b in tear)
    exec(f"def read(env, v):\n  v[0:{n}] = {flat}\n"                  # noqa: S102 - list copies
         f"def write(env, v):\n" + ("\n".join(writes) or "  pass") + "\n", env)
    return sweep, env["read"], env["write"]


def failure(label: str, max_iter: int, res: float, tol: float, t: float) -> RunError:
    """The error of a loop that did not converge (both modes)."""
    return RunError(f"algebraic loop [{label}] did not converge in {max_iter} iterations "
                    f"(residual {res:.3g}, tolerance {tol:g}); check the loop gain or break "
                    f"the loop with a unit_delay", time=t)


def keep_inverse(J, st) -> bool:
    """(I - J)^-1 into st (False, nothing kept, if singular or not finite). The inverse is
    numpy's (LAPACK gesv against the identity), in both modes."""
    n = J.shape[0]
    A = np.eye(n) - J
    if not np.all(np.isfinite(A)) or np.linalg.cond(A) > 1e12:
        st[HELD] = 0.0
        return False
    inv = np.linalg.solve(A, np.eye(n))
    for a in range(n):
        for b in range(n):
            st[HEAD + a * n + b] = float(inv[a, b])
    st[HELD] = 1.0
    return True


def largest(z, g) -> float:
    """max|g - z|, NaN if any difference is NaN."""
    m = 0.0
    for a in range(len(z)):
        d = abs(g[a] - z[a])
        if d > m or d != d:
            m = d
    return m


def finite(v) -> bool:
    for a in range(len(v)):
        if v[a] - v[a] != 0.0:
            return False
    return True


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
