"""The algebraic-loop solver of :mod:`cosim.loops`, compiled: the same algorithm, in the same
order (chord Newton with a central-difference Jacobian kept while it works, Anderson type II
with memory 5 as the fallback), over the tear slices of ``S``.

``LS[i]`` holds loop i's settings and state: 0 residual (out), 1 Jacobian held, 2 sweeps,
3 solves, 4 Jacobians, 5 tolerance, 6 max iterations, 7 method (1 newton, 0 anderson),
8.. the inverse (I - dG/dz)^-1, row by row.

The solver functions take the loop's sweep as their first argument; a compiled diagram
gets its own copy per loop (:func:`specialised`) with the sweep called directly, because
numba can neither cache nor inline a function passed as a value.
"""
from __future__ import annotations

import inspect
import re

import numpy as np
from numba import njit

from ..loops import residual as loop_residual

HEAD = 8
MEMORY = 5


@njit(cache=True)
def flatten_tear(S, TEAR):
    n = 0
    for r in range(TEAR.shape[0]):
        n += TEAR[r, 1]
    out = np.empty(n)
    i = 0
    for r in range(TEAR.shape[0]):
        for e in range(TEAR[r, 1]):
            out[i] = S[TEAR[r, 0] + e]
            i += 1
    return out


@njit(cache=True)
def write_tear(S, TEAR, v):
    i = 0
    for r in range(TEAR.shape[0]):
        for e in range(TEAR[r, 1]):
            S[TEAR[r, 0] + e] = v[i]
            i += 1


residual = njit(cache=True)(loop_residual)   # the interpreted solver's own function


@njit(cache=True)
def solve_loop(sweep, i, TEAR, t, S, P, X, Z, LS, PO, ZO):
    """One solve at t; False when it did not converge (residual in LS[i, 0])."""
    z = flatten_tear(S, TEAR)
    sweep(t, S, P, X, Z, PO, ZO)
    LS[i, 2] += 1
    g = flatten_tear(S, TEAR)
    LS[i, 3] += 1
    tol = LS[i, 5]
    if residual(z, g, tol) <= 0.0:
        return True
    if LS[i, 7] == 1.0:
        r = _newton(sweep, i, TEAR, t, S, P, X, Z, LS, PO, ZO, z, g)
        if r == 1:
            return True
        if r == 2:
            return False
    return _anderson(sweep, i, TEAR, t, S, P, X, Z, LS, PO, ZO, z, g)


@njit(cache=True)
def _newton(sweep, i, TEAR, t, S, P, X, Z, LS, PO, ZO, z, g):
    """1 converged, 0 fall back to Anderson, 2 failed."""
    n = z.shape[0]
    tol, max_iter = LS[i, 5], int(LS[i, 6])
    prev = -1.0
    for _ in range(max_iter):
        if LS[i, 1] == 0.0 and not _jacobian(sweep, i, TEAR, t, S, P, X, Z, LS, PO, ZO, z):
            return 0
        r = g - z
        znew = np.empty(n)
        for a in range(n):
            acc = 0.0
            for b in range(n):
                acc = acc + LS[i, HEAD + a * n + b] * r[b]
            znew[a] = z[a] + acc
        z = znew
        write_tear(S, TEAR, z)
        sweep(t, S, P, X, Z, PO, ZO)
        LS[i, 2] += 1
        g = flatten_tear(S, TEAR)
        if residual(z, g, tol) <= 0.0:
            return 1
        size = 0.0
        for a in range(n):
            d = abs(g[a] - z[a])
            if d > size or d != d:
                size = d
        if size != size:
            return 0
        if prev >= 0.0 and size > 0.1 * prev:
            LS[i, 1] = 0.0
        prev = size
    LS[i, 0] = largest(z, g)
    return 2


@njit(cache=True)
def _jacobian(sweep, i, TEAR, t, S, P, X, Z, LS, PO, ZO, z):
    n = z.shape[0]
    J = np.empty((n, n))
    for j in range(n):
        eps = 1e-4 * max(1.0, abs(z[j]))
        zp = z.copy()
        zp[j] += eps
        write_tear(S, TEAR, zp)
        sweep(t, S, P, X, Z, PO, ZO)
        LS[i, 2] += 1
        c0 = flatten_tear(S, TEAR)
        zm = z.copy()
        zm[j] += -eps
        write_tear(S, TEAR, zm)
        sweep(t, S, P, X, Z, PO, ZO)
        LS[i, 2] += 1
        c1 = flatten_tear(S, TEAR)
        for a in range(n):
            J[a, j] = (c0[a] - c1[a]) / (2.0 * eps)
    write_tear(S, TEAR, z)
    sweep(t, S, P, X, Z, PO, ZO)
    LS[i, 2] += 1
    LS[i, 4] += 1
    return keep_inverse(J, i, LS)


@njit(cache=True)
def keep_inverse(J, i, LS):
    """(I - J)^-1 into LS[i] (False, nothing kept, if singular or not finite)."""
    n = J.shape[0]
    A = np.eye(n) - J
    if not np.all(np.isfinite(A)) or np.linalg.cond(A) > 1e12:
        LS[i, 1] = 0.0
        return False
    inv = np.linalg.inv(A)
    for a in range(n):
        for b in range(n):
            LS[i, HEAD + a * n + b] = inv[a, b]
    LS[i, 1] = 1.0
    return True


@njit(cache=True)
def least_squares(A, b):
    """x minimising |A x - b| (numpy's lstsq)."""
    return np.linalg.lstsq(A, b)[0]


@njit(cache=True)
def largest(z, g):
    m = 0.0
    for a in range(z.shape[0]):
        d = abs(g[a] - z[a])
        if d > m:
            m = d
    return m


@njit(cache=True)
def _anderson(sweep, i, TEAR, t, S, P, X, Z, LS, PO, ZO, z, g):
    n = z.shape[0]
    tol, max_iter = LS[i, 5], int(LS[i, 6])
    xs = np.empty((MEMORY + 2, n))
    gs = np.empty((MEMORY + 2, n))
    xs[0] = z
    gs[0] = g
    cnt = 1
    x_new = g.copy()
    g_new = g.copy()
    for _ in range(1, max_iter):
        m = min(MEMORY, cnt - 1)
        if m == 0:
            x_new = gs[cnt - 1].copy()
        else:
            dF = np.empty((n, m))
            dG = np.empty((n, m))
            for c in range(m):
                a, b = cnt - m + c, cnt - m + c - 1
                for e in range(n):
                    dF[e, c] = (gs[a, e] - xs[a, e]) - (gs[b, e] - xs[b, e])
                    dG[e, c] = gs[a, e] - gs[b, e]
            f_last = gs[cnt - 1] - xs[cnt - 1]
            gamma = least_squares(dF, f_last)
            x_new = gs[cnt - 1] - dG @ gamma
        write_tear(S, TEAR, x_new)
        sweep(t, S, P, X, Z, PO, ZO)
        LS[i, 2] += 1
        g_new = flatten_tear(S, TEAR)
        if residual(x_new, g_new, tol) <= 0.0:
            return True
        if not np.all(np.isfinite(g_new)):
            break
        if cnt == MEMORY + 1:
            for r in range(cnt - 1):
                xs[r] = xs[r + 1]
                gs[r] = gs[r + 1]
            cnt -= 1
        xs[cnt] = x_new
        gs[cnt] = g_new
        cnt += 1
    LS[i, 0] = largest(x_new, g_new)
    return False


TEMPLATES = ("solve_loop", "_newton", "_jacobian", "_anderson")


def specialised(i: int) -> str:
    """Source of loop i's solver ``solve{i}`` calling ``sweep{i}`` directly."""
    out = []
    for name in TEMPLATES:
        src = inspect.getsource(globals()[name].py_func)
        src = src.replace("def solve_loop(sweep, ", f"def solve{i}(")
        for other in TEMPLATES[1:]:
            src = src.replace(f"def {other}(sweep, ", f"def {other[1:]}{i}(")
            src = src.replace(f"{other}(sweep, ", f"{other[1:]}{i}(")
        src = re.sub(r"\bsweep\(", f"sweep{i}(", src)
        out.append(src)
    return "\n\n".join(out)
