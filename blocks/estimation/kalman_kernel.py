"""The compiled form of kalman_pose: filterpy's predict and update (F = H = I) written out
over 3x3 arrays in the discrete state. It is the one second copy of a block's math the
accelerated mode allows (the interpreted block runs filterpy, as the design names);
tests/blocks/estimation/test_kalman_kernel.py holds the two equal to 1e-12 over 1e5 steps.

p: 0 T, 1 d, 2 adaptive, 3 alpha^2, 4 1/xi, 5 adapt_q, 6 wrap_innovation, 7 max_variance,
8-10 r_floor, 11-13 q_floor. z: 0-2 x, 3-11 P, 12-20 Q, 21-29 R (row by row), 30 w, 31 steps,
32-34 R estimate, 35-43 K, 44-46 residual y, 47-64 scratch.
"""
from __future__ import annotations

import math

from cosim.block import jitable

_TWO_PI = 2.0 * math.pi
X, P, Q, R, W, STEPS, REST, K, Y, SC, SC2 = 0, 3, 12, 21, 30, 31, 32, 35, 44, 47, 56
SIZE = 65


def kalman_state(x, P_, Q_, R_, w) -> list[float]:
    """z for the kernel from filterpy's arrays (x 3x1, P, Q, R 3x3) and the weight w."""
    z = [0.0] * SIZE
    z[X:X + 3] = [float(v) for v in x.ravel()]
    z[P:P + 9] = [float(v) for v in P_.ravel()]
    z[Q:Q + 9] = [float(v) for v in Q_.ravel()]
    z[R:R + 9] = [float(v) for v in R_.ravel()]
    z[W] = w
    z[REST:REST + 3] = [R_[i, i] for i in range(3)]
    return z


def kalman_output(t, p, x, z, u, y):
    """pose, variance (diag P), R estimate: the estimate of the last update."""
    for i in range(3):
        y[0][i] = z[X + i]
        y[1][i] = z[P + 4 * i]
        y[2][i] = z[REST + i]


def kalman_update(t, p, x, z, u, y):
    """filterpy predict(u) with B(phi), then (adaptive R) update(z) in Joseph form."""
    T, d = p[0], p[1]
    phi = z[X + 2]
    c, s = math.cos(phi), math.sin(phi)
    u0, u1 = u[0][0], u[0][1]
    # predict: x = x + B u, P = alpha^2 P + Q  (F = I)
    z[X] = z[X] + (T * c * u0 + -T * d * s * u1)
    z[X + 1] = z[X + 1] + (T * s * u0 + T * d * c * u1)
    z[X + 2] = z[X + 2] + (0.0 * u0 + T * u1)
    for i in range(9):
        z[P + i] = p[3] * z[P + i] + z[Q + i]
    zx, zy, zphi = u[1][0], u[1][1], u[1][2]
    if p[6] == 1.0:
        prior = z[X + 2]
        zphi = prior + math.pi - (math.pi - zphi + prior) % _TWO_PI
    meas = (zx, zy, zphi)
    if p[2] == 1.0:   # eq 35, EWMA of the innovations
        w = z[W] * p[4] + 1.0
        z[W] = w
        dd = 1.0 / w
        for i in range(3):
            nu = meas[i] - z[X + i]
            r = z[REST + i]
            v = r + dd * (nu * nu - z[P + 4 * i] - r)
            r = v if v > p[8 + i] else p[8 + i]
            z[REST + i] = r
            z[R + 4 * i] = r
    for i in range(3):
        z[Y + i] = meas[i] - z[X + i]
    # S = P + R, K = P S^-1
    for i in range(9):
        z[SC + i] = z[P + i] + z[R + i]
    inv3(z, SC, SC2)
    for i in range(3):
        for j in range(3):
            acc = 0.0
            for m in range(3):
                acc += z[P + 3 * i + m] * z[SC + 3 * m + j]
            z[K + 3 * i + j] = acc
    for i in range(3):
        acc = 0.0
        for m in range(3):
            acc += z[K + 3 * i + m] * z[Y + m]
        z[X + i] = z[X + i] + acc
    joseph(z)
    if p[2] == 1.0 and p[5] == 1.0:
        dd = 1.0 / z[W]
        for i in range(3):
            acc = 0.0
            for m in range(3):
                acc += z[K + 3 * i + m] * z[Y + m]
            q = z[Q + 4 * i]
            v = q + dd * (acc * acc - q)
            q = v if v > p[11 + i] else p[11 + i]
            z[Q + 4 * i] = q
    z[STEPS] += 1.0
    total = 0.0
    worst = 0.0
    for i in range(3):
        total += z[X + i] + z[P + 4 * i]
        if z[P + 4 * i] > worst:
            worst = z[P + 4 * i]
    if not (total - total == 0.0 and worst <= p[7]):   # diverged: NaN stops the run
        for i in range(3):
            z[X + i] = math.nan


@jitable
def inv3(z, o, w):
    """Invert the 3x3 matrix at z[o:o+9] in place by Gauss-Jordan elimination with partial
    pivoting, z[w:w+9] as work (a diagonal matrix gets exactly 1/a, as LAPACK's)."""
    for i in range(9):
        z[w + i] = 1.0 if i % 4 == 0 else 0.0
    for col in range(3):
        piv, best = col, abs(z[o + 4 * col])
        for r in range(col + 1, 3):
            if abs(z[o + 3 * r + col]) > best:
                piv, best = r, abs(z[o + 3 * r + col])
        if piv != col:
            for j in range(3):
                a, b = o + 3 * col + j, o + 3 * piv + j
                z[a], z[b] = z[b], z[a]
                a, b = w + 3 * col + j, w + 3 * piv + j
                z[a], z[b] = z[b], z[a]
        d = z[o + 4 * col]
        for j in range(3):
            z[o + 3 * col + j] = z[o + 3 * col + j] / d
            z[w + 3 * col + j] = z[w + 3 * col + j] / d
        for r in range(3):
            f = z[o + 3 * r + col]
            if r != col and f != 0.0:
                for j in range(3):
                    z[o + 3 * r + j] -= f * z[o + 3 * col + j]
                    z[w + 3 * r + j] -= f * z[w + 3 * col + j]
    for i in range(9):
        z[o + i] = z[w + i]


@jitable
def joseph(z):
    """P = (I - K) P (I - K)^T + K R K^T (filterpy's update, H = I)."""
    for i in range(3):          # SC = (I - K) P
        for j in range(3):
            acc = 0.0
            for m in range(3):
                ikh = (1.0 if i == m else 0.0) - z[K + 3 * i + m]
                acc += ikh * z[P + 3 * m + j]
            z[SC + 3 * i + j] = acc
    for i in range(3):          # P = SC (I - K)^T + K R K^T
        for j in range(3):
            acc = 0.0
            for m in range(3):
                acc += z[SC + 3 * i + m] * ((1.0 if j == m else 0.0) - z[K + 3 * j + m])
            krk = 0.0
            for m in range(3):
                kr = 0.0
                for n in range(3):
                    kr += z[K + 3 * i + n] * z[R + 3 * n + m]
                krk += kr * z[K + 3 * j + m]
            z[P + 3 * i + j] = acc + krk
