"""Random disturbance torques: Gaussian, one new sample per base step."""
from __future__ import annotations

from cosim.block import BASE, Block, Param, Port
from cosim.errors import ParameterError
from blocks.robot.params import WHEELS

_CHUNK = 4096
"""Samples drawn per call to the generator (amortises numpy's call cost)."""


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
    random_attrs = ("_buf", "_k", "_now")   # samples drawn ahead from ctx.rng

    def check(self) -> None:
        if min(self.std) < 0.0:
            raise ParameterError(f"must be >= 0, got {self.std}", "std")

    def initialize(self, ctx) -> None:
        self._rng = ctx.rng
        self._k = _CHUNK
        self._draw()

    def _draw(self) -> None:
        if self._k >= _CHUNK:
            self._buf = self._rng.standard_normal((_CHUNK, 2)).tolist()
            self._k = 0
        zr, zl = self._buf[self._k]
        self._k += 1
        self._now = (self.mean[0] + self.std[0] * zr, self.mean[1] + self.std[1] * zl)

    def output(self, t: float) -> None:
        self.torque[0], self.torque[1] = self._now

    def update(self, t: float) -> None:
        self._draw()
