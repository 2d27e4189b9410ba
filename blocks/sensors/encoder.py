"""Incremental wheel encoders: quantised angles, speeds (eq 29) and accelerations (eq 30)."""
from __future__ import annotations

import math

from cosim.block import BASE, Block, Param, Port

from .noise import Noise, noise_params
from blocks.robot.params import WHEELS

_EDGE_TOL = 1e-9
"""Pulses: an angle within this of an edge counts the edge (floating-point rounding)."""


class Encoder(Block):
    """Two incremental encoders sampled every period T: angle, speed and acceleration.

    The angle theta + bias + noise is quantised to whole pulses, P = floor(theta P_rf / 2 pi)
    (the pulses counted so far; P_rf = pulses_per_rev, 0 = no quantisation), and reported
    as P 2 pi / P_rf. Speed is eq 29 over the last sample instead of since the start,
    n = (P_k - P_{k-1}) / (T P_rf), in rad/s: the mean speed over (t - T, t], i.e. at
    t - T/2. Acceleration is eq 30, the second difference of successive angles,
    (theta_k - 2 theta_{k-1} + theta_{k-2}) / T^2: the acceleration at t - T, one sample
    late by construction (exact for a constant acceleration). Speed reads 0 until one
    earlier sample exists, accel until two do. Noise is drawn from ctx.rng one sample ahead.
    accel_window W > 0 (the measured AFC, docs/estimation-and-sensors.md): eq 30 over a
    span of N = round(W / T) samples, (theta_k - 2 theta_(k-N) + theta_(k-2N)) / (N T)^2,
    which equals the triangular-weighted mean (weights 1, 2, .., N, .., 2, 1) of the one-
    sample eq 30 accelerations: a low-pass with delay N T (+ T) and -3 dB at about
    0.32 / (N T); the quantisation noise falls as 1 / N^2. accel reads 0 until 2N samples.
    """

    type_name = "encoder"
    inputs = (Port("wheel_angle", size=2, unit="rad", doc="true wheel angles [right, left]",
                   elements=WHEELS),)
    outputs = (
        Port("angle", size=2, unit="rad", doc="measured (quantised) wheel angles",
             elements=WHEELS),
        Port("speed", size=2, unit="rad/s",
             doc="wheel speeds from the pulse difference over one period (eq 29)",
             elements=WHEELS),
        Port("accel", size=2, unit="rad/s^2",
             doc="wheel accelerations from the second difference (eq 30)", elements=WHEELS),
    )
    params = (
        Param("pulses_per_rev", kind="int", default=2000,
              doc="pulses per wheel revolution P_rf (0 = no quantisation)", low=0),
        Param("accel_window", kind="float", default=0.0, unit="s", low=0.0,
              doc="span N T of eq 30's second difference (0 = one sample, N = 1)"),
    ) + noise_params(2, "rad", what="the wheel angle before quantisation")
    sample_time = BASE

    def initialize(self, ctx) -> None:
        self._T = ctx.period
        ppr = self.pulses_per_rev
        self._per_pulse = 2.0 * math.pi / ppr if ppr else 0.0
        self._pulses_per_rad = ppr / (2.0 * math.pi)
        self._noise = Noise(ctx.rng, self.noise_std, self.bias)
        self._prev = [0.0, 0.0]
        self._prev2 = [0.0, 0.0]
        self._hits = 0
        self._span = n = max(1, round(self.accel_window / self._T))
        self._hist = [[0.0, 0.0] for _ in range(2 * n)]   # angles at k-1 .. k-2N, ring
        self._head = 0                                     # index of k-1
        self.angle[:] = self.speed[:] = self.accel[:] = [0.0, 0.0]

    def _measure(self) -> tuple[float, float]:
        n = self._noise.values
        a_r = self.wheel_angle[0] + n[0]
        a_l = self.wheel_angle[1] + n[1]
        if self._per_pulse:
            k, q = self._pulses_per_rad, self._per_pulse
            try:
                return math.floor(a_r * k + _EDGE_TOL) * q, math.floor(a_l * k + _EDGE_TOL) * q
            except (ValueError, OverflowError):   # NaN/Inf angle (the plant diverged):
                pass                              # passed on for the engine's NaN check
        return a_r, a_l

    def output(self, t: float) -> None:
        a_r, a_l = self._measure()
        self.angle[0] = a_r
        self.angle[1] = a_l
        if self._hits == 0:
            return
        p, T = self._prev, self._T
        self.speed[0] = (a_r - p[0]) / T
        self.speed[1] = (a_l - p[1]) / T
        if self._span > 1:
            n = self._span
            if self._hits >= 2 * n:
                h, i = self._hist, self._head
                pn, p2n = h[(i + n - 1) % (2 * n)], h[(i + 2 * n - 1) % (2 * n)]
                T2 = (n * T) ** 2
                self.accel[0] = (a_r - 2.0 * pn[0] + p2n[0]) / T2
                self.accel[1] = (a_l - 2.0 * pn[1] + p2n[1]) / T2
        elif self._hits > 1:
            p2, T2 = self._prev2, T * T
            self.accel[0] = (a_r - 2.0 * p[0] + p2[0]) / T2
            self.accel[1] = (a_l - 2.0 * p[1] + p2[1]) / T2

    def update(self, t: float) -> None:
        a_r, a_l = self._measure()
        self._prev, self._prev2 = self._prev2, self._prev
        self._prev[0] = a_r
        self._prev[1] = a_l
        if self._span > 1:
            self._head = i = (self._head - 1) % (2 * self._span)
            self._hist[i][0] = a_r
            self._hist[i][1] = a_l
        self._hits += 1
        self._noise.draw()
