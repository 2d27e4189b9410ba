"""Incremental wheel encoders: quantised angles, speeds (eq 29) and accelerations (eq 30)."""
from __future__ import annotations

import math

from cosim.block import BASE, Block, Kernel, Param, Port, jitable, kernel_slot

from .noise import noise_at, noise_params, noise_table, table_samples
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
        T = ctx.period
        ppr = self.pulses_per_rev
        n = max(1, round(self.accel_window / T))
        self.angle[:] = self.speed[:] = self.accel[:] = [0.0, 0.0]
        # p: T, rad per pulse (0: none), pulses per rad, span N, then the noise table;
        # z: samples taken, ring head, angle at k-1 (2), at k-2 (2), ring of 2N angles (2 each)
        self.use_kernel([T, 2.0 * math.pi / ppr if ppr else 0.0, ppr / (2.0 * math.pi),
                         float(n)] + noise_table(ctx.rng, self.noise_std, self.bias,
                                                 table_samples(ctx)),
                        [0.0] * (6 + 4 * n))

    output = update = kernel_slot   # the kernel's, from initialize


@jitable
def measure(p, z, angle, i):
    """Wheel angle i + bias + noise of this sample, quantised to whole pulses."""
    a = angle[i] + noise_at(p, 4, z[0], i)
    if p[1] != 0.0 and math.isfinite(a):   # NaN/Inf (the plant diverged) is passed on
        a = math.floor(a * p[2] + _EDGE_TOL) * p[1]   # for the engine's NaN check
    return a


def encoder_output(t, p, x, z, u, y):
    """Kernel: angle; speed (eq 29, last sample); accel (eq 30, span N)."""
    a_r, a_l = measure(p, z, u[0], 0), measure(p, z, u[0], 1)
    angle, speed, accel = y[0], y[1], y[2]
    angle[0] = a_r
    angle[1] = a_l
    hits = z[0]
    if hits == 0.0:
        return
    T = p[0]
    speed[0] = (a_r - z[2]) / T
    speed[1] = (a_l - z[3]) / T
    n = int(p[3])
    if n > 1:
        if hits >= 2 * n:
            head = int(z[1])
            i_n, i_2n = (head + n - 1) % (2 * n), (head + 2 * n - 1) % (2 * n)
            T2 = (n * T) ** 2
            accel[0] = (a_r - 2.0 * z[6 + 2 * i_n] + z[6 + 2 * i_2n]) / T2
            accel[1] = (a_l - 2.0 * z[7 + 2 * i_n] + z[7 + 2 * i_2n]) / T2
    elif hits > 1.0:
        T2 = T * T
        accel[0] = (a_r - 2.0 * z[2] + z[4]) / T2
        accel[1] = (a_l - 2.0 * z[3] + z[5]) / T2


def encoder_update(t, p, x, z, u, y):
    """Kernel: latch this sample's angles (and into the ring), count the sample."""
    a_r, a_l = measure(p, z, u[0], 0), measure(p, z, u[0], 1)
    z[4], z[5] = z[2], z[3]
    z[2], z[3] = a_r, a_l
    n = int(p[3])
    if n > 1:
        head = (int(z[1]) - 1) % (2 * n)
        z[1] = head
        z[6 + 2 * head] = a_r
        z[7 + 2 * head] = a_l
    z[0] += 1.0


Encoder.kernel = Kernel(output=encoder_output, update=encoder_update)
