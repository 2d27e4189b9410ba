"""Gaussian white noise source."""
from __future__ import annotations

from cosim.block import BASE, Block, Param, Port
from cosim.errors import ParameterError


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
    random_attrs = ("_next",)   # the sample drawn ahead from ctx.rng

    def check(self) -> None:
        if len(self.mean) not in (1, len(self.std)):
            raise ParameterError(f"has {len(self.mean)} elements, std has {len(self.std)}", "mean")

    def initialize(self, ctx) -> None:
        self._rng = ctx.rng
        self._mean = self.mean * len(self.std) if len(self.mean) == 1 else list(self.mean)
        self._draw()

    def _draw(self) -> None:
        z = self._rng.standard_normal(len(self.std))
        self._next = [m + s * float(v) for m, s, v in zip(self._mean, self.std, z)]

    def output(self, t: float) -> None:
        self.y[:] = self._next

    def update(self, t: float) -> None:
        self._draw()
