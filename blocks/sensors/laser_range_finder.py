"""Laser range finder: a noisy measurement of the x coordinate of the pose."""
from __future__ import annotations

from cosim.block import BASE, Block, Kernel, Port, kernel_slot

from .noise import noise_at, noise_params, noise_table, table_samples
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
        self.use_kernel(noise_table(ctx.rng, self.noise_std, self.bias, table_samples(ctx)),
                        [0.0])   # z: samples taken

    output = update = kernel_slot   # the kernel's, from initialize


def lrf_output(t, p, x, z, u, y):
    """Kernel: x_measured = x + bias + noise of this sample; p = the noise table."""
    y[0][0] = u[0][0] + noise_at(p, 0, z[0], 0)


def count_sample(t, p, x, z, u, y):
    """Kernel update of a sensor whose only state is the sample count (its noise row)."""
    z[0] += 1.0


LaserRangeFinder.kernel = Kernel(output=lrf_output, update=count_sample)
