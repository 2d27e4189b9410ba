"""Applied wheel torque estimated from the measured wheel speed (eq 28)."""
from __future__ import annotations

import math

from cosim.block import BASE, Block, Kernel, Param, Port, kernel_slot
from cosim.errors import ParameterError

from blocks.robot.presets import MOTOR

from .noise import noise_at, noise_params, noise_table, table_samples
from blocks.robot.params import WHEELS

_RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)


class TorqueFromSpeed(Block):
    """Applied torque from the encoder speed via the motor's speed-torque line, eq 28.

    tau = K_n mu n + bias + noise, n = wheel speed in r/min (n = 60 omega / (2 pi)),
    K_n = 0.00108 N m/(r/min) and mu = 30: the paper's gearbox 1:30 read as motor
    speed : wheel speed, a factor that multiplies. At 30 r/min (0.47 m/s) this gives
    0.97 N m, the size of the IN theta_ddot (0.3 kg m^2 x 3 rad/s^2) it is compared with
    in eq 14; mu = 1/30 would give 1 mN m. Noise is drawn from ctx.rng one sample ahead.
    """

    type_name = "torque_from_speed"
    inputs = (Port("speed", size=2, unit="rad/s",
                   doc="measured wheel speeds [right, left] (encoder.speed)", elements=WHEELS),)
    outputs = (Port("torque", size=2, unit="N m",
                    doc="estimated applied wheel torques [right, left]", elements=WHEELS),)
    params = (
        Param("kn", kind="float", default=MOTOR["kn"], unit="N m/(r/min)",
              doc="speed-torque constant K_n"),
        Param("mu", kind="float", default=MOTOR["gear_ratio"],
              doc="gearbox ratio mu (motor speed / wheel speed, the paper's 1:30)"),
    ) + noise_params(2, "N m", what="the torque")
    sample_time = BASE

    def check(self) -> None:
        if not self.mu > 0.0:
            raise ParameterError(f"must be > 0, got {self.mu:g}", "mu")

    def initialize(self, ctx) -> None:
        # p: K_n mu 60/(2 pi), then the noise table; z: samples taken
        self.use_kernel([self.kn * self.mu * _RPM_PER_RAD_S] + noise_table(
            ctx.rng, self.noise_std, self.bias, table_samples(ctx)), [0.0])

    output = update = kernel_slot   # the kernel's, from initialize


def torque_from_speed_output(t, p, x, z, u, y):
    """Kernel: tau = K_n mu n + bias + noise (eq 28), n in r/min."""
    speed, torque = u[0], y[0]
    torque[0] = p[0] * speed[0] + noise_at(p, 1, z[0], 0)
    torque[1] = p[0] * speed[1] + noise_at(p, 1, z[0], 1)


def torque_from_speed_update(t, p, x, z, u, y):
    """Kernel: the next sample's noise."""
    z[0] += 1.0


TorqueFromSpeed.kernel = Kernel(output=torque_from_speed_output,
                                update=torque_from_speed_update)
