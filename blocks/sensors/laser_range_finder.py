"""Laser range finder: a noisy measurement of the x coordinate of the pose."""
from __future__ import annotations

from cosim.block import BASE, Block, Port

from .noise import Noise, noise_params
from blocks.robot.params import POSE, POSE_UNITS


class LaserRangeFinder(Block):
    """Laser range finder giving the x coordinate of the robot (the KF's x source, eq 34).

    x_meas = x + bias + noise, with white Gaussian noise of std noise_std drawn from
    ctx.rng one sample ahead; sampled every period (the diagram can set a slower rate,
    then the measurement is held between samples).
    """

    type_name = "laser_range_finder"
    inputs = (Port("pose", size=3, unit=POSE_UNITS, doc="true pose x [m], y [m], phi [rad]",
                   elements=POSE),)
    outputs = (Port("x_measured", size=1, unit="m", doc="measured x coordinate"),)
    params = noise_params(1, "m", std=0.01, what="x")
    sample_time = BASE

    def initialize(self, ctx) -> None:
        self._noise = Noise(ctx.rng, self.noise_std, self.bias)

    def output(self, t: float) -> None:
        self.x_measured[0] = self.pose[0] + self._noise.values[0]

    def update(self, t: float) -> None:
        self._noise.draw()
