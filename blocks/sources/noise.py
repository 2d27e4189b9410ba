"""Gaussian white noise source."""
from __future__ import annotations

from cosim.block import BASE, Block, Kernel, Param, Port, kernel_slot
from cosim.errors import ParameterError

from blocks.sensors.noise import noise_at, noise_table, table_samples


class WhiteNoise(Block):
    """Gaussian white noise, a new sample every sample period, held in between.

    y_i ~ N(mean_i, std_i^2), drawn from the block's own generator (seeded from the diagram's
    seed and the block name), so the same diagram and seed give the same samples.
    """

    type_name = "white_noise"
    outputs = (Port("y", size="std", doc="the noise samples"),)
    params = (
        Param("std", kind="vector", default=[1.0], doc="standard deviation per element", low=0.0),
        Param("mean", kind="vector", default=[0.0],
              doc="mean per element (one value: used for all)"),
    )
    sample_time = BASE

    def check(self) -> None:
        if len(self.mean) not in (1, len(self.std)):
            raise ParameterError(f"has {len(self.mean)} elements, std has {len(self.std)}", "mean")

    def initialize(self, ctx) -> None:
        mean = self.mean * len(self.std) if len(self.mean) == 1 else list(self.mean)
        # p: the run's samples, drawn now (the same stream as one draw per sample);
        # z: samples taken
        self.use_kernel(noise_table(ctx.rng, self.std, mean, table_samples(ctx)), [0.0])
        self.output(0.0)

    output = update = kernel_slot   # the kernel's, from initialize


def white_noise_output(t, p, x, z, u, y):
    """Kernel: y = the sample after z[0] updates."""
    out = y[0]
    for i in range(len(out)):
        out[i] = noise_at(p, 0, z[0], i)


def white_noise_update(t, p, x, z, u, y):
    """Kernel: the next sample."""
    z[0] += 1.0


WhiteNoise.kernel = Kernel(output=white_noise_output, update=white_noise_update)
