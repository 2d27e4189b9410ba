"""Measurement noise shared by the sensor blocks: Gaussian, seeded from ctx.rng only.

A sensor's output(t) must not change state, so the noise of sample k is drawn ahead, in
initialize (k = 0) or in update at sample k - 1, and output(t) only reads it. The sequence
depends on the diagram seed and the block name alone (ctx.rng), so runs are reproducible.
"""
from __future__ import annotations

import math

import numpy as np

from cosim.block import Param, jitable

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


def noise_table(rng, std, bias, samples: int) -> list[float]:
    """The noise of a run of ``samples`` samples, drawn at once (numpy's Generator gives the
    same stream as drawing one sample per update): [n, rows, then row k = bias + std * v_k,
    the values at sample k (after k updates)]. Without noise one row, the bias."""
    std, bias = [float(v) for v in std], [float(v) for v in bias]
    n = len(bias)
    if not any(v > 0.0 for v in std):
        return [float(n), 1.0, *bias]
    draws = rng.standard_normal((max(1, int(samples)), n))
    values = np.array(bias) + np.array(std) * draws     # per element: b + s * v, as floats do
    return [float(n), float(len(draws)), *values.ravel().tolist()]


def table_samples(ctx) -> int:
    """Samples a sensor of period ``ctx.period`` takes in the run (with margin)."""
    return int(math.floor(ctx.stop_time / ctx.period + 1e-9)) + 3


@jitable
def noise_at(p, o, k, i):
    """Element i of the noise after k draws, from the table at ``p[o:]``."""
    n, rows = int(p[o]), int(p[o + 1])
    if k >= rows:
        k = rows - 1
    return p[o + 2 + int(k) * n + i]
