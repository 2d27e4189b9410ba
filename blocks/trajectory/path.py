"""Path helpers for the trajectory block: an arc-length cubic spline and a speed profile.

Built once with numpy/scipy; evaluated per step in plain floats (uniform knots, so the
segment is found by one division, no search).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.interpolate import CubicHermiteSpline, CubicSpline

from cosim.block import jitable
from cosim.errors import ParameterError

_TWO_PI = 2.0 * math.pi
_GL_X, _GL_W = np.polynomial.legendre.leggauss(5)


class ArcLengthSpline:
    """C2 planar path p(s) parametrised by arc length s in [0, length].

    Step 1: natural cubic spline through the waypoints in chord length u. Step 2: arc
    length s(u) by Gauss-Legendre quadrature on a fine grid, inverted with a cubic Hermite
    interpolant (du/ds = 1/|p'(u)|). Step 3: a natural cubic spline through p(u(s_k)) at
    uniform s_k = k * spacing, so |dp/ds| = 1 up to the interpolation error (~1e-6 at
    spacing 0.02 m, ~1e-5 at 0.05 m; largest next to the waypoints).
    """

    def __init__(self, waypoints, spacing: float):
        pts = np.asarray(waypoints, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2:
            raise ParameterError(f"needs at least 2 points [x, y], got shape "
                                 f"{list(pts.shape)}", "waypoints")
        chord = np.hypot(*np.diff(pts, axis=0).T)
        if np.any(chord < 1e-9):
            i = int(np.argmin(chord))
            raise ParameterError(f"points {i} and {i + 1} coincide", "waypoints")
        u = np.concatenate(([0.0], np.cumsum(chord)))
        first = CubicSpline(u, pts, bc_type="natural")
        sub = 64 * (len(u) - 1)
        uf = np.interp(np.linspace(0, len(u) - 1, sub + 1), np.arange(len(u)), u)
        mid, half = 0.5 * (uf[1:] + uf[:-1]), 0.5 * np.diff(uf)
        nodes = mid[:, None] + half[:, None] * _GL_X[None, :]
        speed = np.hypot(*first(nodes, 1).transpose(2, 0, 1))
        sf = np.concatenate(([0.0], np.cumsum((speed * _GL_W).sum(axis=1) * half)))
        u_of_s = CubicHermiteSpline(sf, uf, 1.0 / np.hypot(*first(uf, 1).T))
        self.length = float(sf[-1])
        n = max(2, math.ceil(self.length / spacing))
        sk = np.linspace(0.0, self.length, n + 1)
        second = CubicSpline(sk, first(u_of_s(sk)), bc_type="natural")
        self._dx = self.length / n
        self._n = n
        c = second.c                                  # (4, n, 2): cubic, square, lin, const
        d1 = second(sk[:-1], 1)
        heads = np.unwrap(np.arctan2(d1[:, 1], d1[:, 0]))
        self._segs = [tuple(float(v) for v in (*c[:, i, 0], *c[:, i, 1], heads[i]))
                      for i in range(n)]
        self._packed = self.packed

    @property
    def packed(self) -> list[float]:
        """[length, knot spacing, n, then 9 numbers per segment]: what :func:`spline_at` reads."""
        return [self.length, self._dx, float(self._n)] + [v for seg in self._segs for v in seg]

    def at(self, s: float):
        """(x, y, x', y', x'', y'', phi, phi', phi'') at arc length s (clamped to the path)."""
        return spline_at(self._packed, 0, s)


@jitable
def spline_at(p, o, s):
    """:meth:`ArcLengthSpline.at` over ``p[o:]`` = the spline's ``packed`` form."""
    length, step, n = p[o], p[o + 1], int(p[o + 2])
    i = int(s / step)
    if i < 0:
        i = 0
    elif i >= n:
        i = n - 1
    if s > length:
        s = length
    elif s < 0.0:
        s = 0.0
    b = o + 3 + 9 * i
    x3, x2, x1, x0 = p[b], p[b + 1], p[b + 2], p[b + 3]
    y3, y2, y1, y0, h = p[b + 4], p[b + 5], p[b + 6], p[b + 7], p[b + 8]
    q = s - i * step
    x = ((x3 * q + x2) * q + x1) * q + x0
    y = ((y3 * q + y2) * q + y1) * q + y0
    dx = (3.0 * x3 * q + 2.0 * x2) * q + x1
    dy = (3.0 * y3 * q + 2.0 * y2) * q + y1
    ddx = 6.0 * x3 * q + 2.0 * x2
    ddy = 6.0 * y3 * q + 2.0 * y2
    n2 = dx * dx + dy * dy
    cross = dx * ddy - dy * ddx
    k = cross / n2
    dk = (dx * 6.0 * y3 - dy * 6.0 * x3) / n2 - 2.0 * cross * (dx * ddx + dy * ddy) / (n2 * n2)
    phi = h + math.remainder(math.atan2(dy, dx) - h, _TWO_PI)
    return x, y, dx, dy, ddx, ddy, phi, k, dk


class SpeedProfile:
    """s(t) at speed v with smooth ramps of duration t_ramp at the start and end.

    Ramp: s_dot = v (3 u^2 - 2 u^3), u = t/t_ramp, covering v t_ramp/2. An open path
    (finite length) ramps down symmetrically to stop at its end at t_end, then holds.
    """

    def __init__(self, v: float, t_ramp: float, length: float):
        self.v, self.t_ramp, self.length = v, t_ramp, length
        self.t_end = length / v + t_ramp if math.isfinite(length) else math.inf

    @property
    def packed(self) -> list[float]:
        """[v, t_ramp, length, t_end]: what :func:`profile_at` reads."""
        return [self.v, self.t_ramp, self.length, self.t_end]

    def at(self, t: float) -> tuple[float, float, float]:
        """(s, s_dot, s_ddot) at time t."""
        return profile_at(self.packed, 0, t)


@jitable
def _ramp(v, tr, t):
    u = t / tr
    return v * tr * u ** 3.0 * (1.0 - 0.5 * u), v * u * u * (3.0 - 2.0 * u), \
        6.0 * v / tr * u * (1.0 - u)


@jitable
def profile_at(p, o, t):
    """:meth:`SpeedProfile.at` over ``p[o:]`` = the profile's ``packed`` form."""
    v, tr, length, t_end = p[o], p[o + 1], p[o + 2], p[o + 3]
    if t >= t_end:
        return length, 0.0, 0.0
    if t < tr:
        return _ramp(v, tr, t) if t > 0.0 else (0.0, 0.0, 0.0)
    if t > t_end - tr:
        s, sd, sdd = _ramp(v, tr, t_end - t)
        return length - s, sd, -sdd
    return v * (t - 0.5 * tr), v, 0.0
