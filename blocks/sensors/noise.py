"""Measurement noise shared by the sensor blocks: Gaussian, seeded from ctx.rng only.

A sensor's output(t) must not change state, so the noise of sample k is drawn ahead, in
initialize (k = 0) or in update at sample k - 1, and output(t) only reads it. The sequence
depends on the diagram seed and the block name alone (ctx.rng), so runs are reproducible.
"""
from __future__ import annotations

from cosim.block import Param

_CHUNK = 256
"""Noise rows drawn from the generator at a time."""


def noise_params(n: int, unit: str, std: float | list[float] = 0.0,
                 what: str = "the measurement") -> tuple[Param, Param]:
    """The ``noise_std`` and ``bias`` parameters of an n-element measurement."""
    std = list(std) if isinstance(std, (list, tuple)) else [float(std)] * n
    return (
        Param("noise_std", kind="vector", default=std, unit=unit,
              doc=f"standard deviation of the white Gaussian noise added to {what}",
              low=0.0, size=n),
        Param("bias", kind="vector", default=[0.0] * n, unit=unit,
              doc=f"constant offset added to {what}", size=n),
    )


class Noise:
    """Pre-drawn noise: ``values`` holds bias + the current sample; ``draw()`` the next.

    Samples are drawn from the generator in blocks of ``_CHUNK`` rows (the same sequence
    as one draw per sample, at a fraction of the per-step cost).
    """

    __slots__ = ("_rng", "_std", "_bias", "_on", "_rows", "_next", "values")

    def __init__(self, rng, std, bias):
        self._rng = rng
        self._std = [float(s) for s in std]
        self._bias = [float(b) for b in bias]
        self._on = any(s > 0.0 for s in self._std)
        self._rows: list[list[float]] = []
        self._next = 0
        self.values = list(self._bias)
        self.draw()

    def draw(self) -> None:
        """Replace the current sample by the next one (call once per sample, in update)."""
        if not self._on:
            return
        if self._next == len(self._rows):
            self._rows = self._rng.standard_normal((_CHUNK, len(self._std))).tolist()
            self._next = 0
        z = self._rows[self._next]
        self._next += 1
        self.values[:] = [b + s * v for b, s, v in zip(self._bias, self._std, z)]

