"""Random disturbance torques: Gaussian, one new sample per base step."""
from __future__ import annotations

from cosim.block import BASE, Block, Kernel, Param, Port, kernel_slot
from cosim.errors import ParameterError

from blocks.robot.params import WHEELS
from blocks.sensors.noise import noise_at, noise_table, table_samples



class TorqueNoise(Block):
    """Gaussian torque noise (a random e_tau, eq 17): torque_i = mean_i + std_i N(0, 1), held
    over each base step.

    Discrete (every base step); samples come from the block's seeded ctx.rng only, so a
    run is reproducible from the diagram seed.
    """

    type_name = "torque_noise"
    outputs = (Port("torque", size=2, unit="N m", doc="disturbance torques [right, left]",
                    elements=WHEELS),)
    params = (
        Param("std", kind="vector", default=[0.1, 0.1], unit="N m",
              doc="standard deviation per wheel", size=2),
        Param("mean", kind="vector", default=[0.0, 0.0], unit="N m", doc="mean per wheel", size=2),
    )
    sample_time = BASE

    def check(self) -> None:
        if min(self.std) < 0.0:
            raise ParameterError(f"must be >= 0, got {self.std}", "std")

    def initialize(self, ctx) -> None:
        # p: the run's samples, drawn now (the same stream as drawing per step); z: steps
        self.use_kernel(noise_table(ctx.rng, self.std, self.mean, table_samples(ctx)), [0.0])

    output = update = kernel_slot   # the kernel's, from initialize


def torque_noise_output(t, p, x, z, u, y):
    """Kernel: the sample of this step (after z[0] updates)."""
    y[0][0] = noise_at(p, 0, z[0], 0)
    y[0][1] = noise_at(p, 0, z[0], 1)


def torque_noise_update(t, p, x, z, u, y):
    """Kernel: the next step's sample."""
    z[0] += 1.0


TorqueNoise.kernel = Kernel(output=torque_noise_output, update=torque_noise_update)
