"""Applied wheel torque estimated from the measured wheel speed (eq 28)."""
from __future__ import annotations

import math

from cosim.block import BASE, Block, Param, Port
from cosim.errors import ParameterError

from blocks.robot.presets import MOTOR

from .noise import Noise, noise_params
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
    random_attrs = ("_noise._rows", "_noise._next", "_noise.values")   # drawn from ctx.rng

    def check(self) -> None:
        if not self.mu > 0.0:
            raise ParameterError(f"must be > 0, got {self.mu:g}", "mu")

    def initialize(self, ctx) -> None:
        self._gain = self.kn * self.mu * _RPM_PER_RAD_S
        self._noise = Noise(ctx.rng, self.noise_std, self.bias)

    def output(self, t: float) -> None:
        g, n = self._gain, self._noise.values
        self.torque[0] = g * self.speed[0] + n[0]
        self.torque[1] = g * self.speed[1] + n[1]

    def update(self, t: float) -> None:
        self._noise.draw()
