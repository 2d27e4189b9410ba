"""Tracking-error statistics from arrays: e = ref.pose[0:2] - robot.plant.pose[0:2].

Samples that are not finite (a run that diverged: NaN fields are left out of the trace) are
ignored; ``n`` counts the finite samples used. Values are in metres; the report prints mm.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ErrorStats:
    max_x: float
    max_y: float
    rms_x: float
    rms_y: float
    n: int

    def as_mm(self) -> dict[str, float]:
        return {"max_x": self.max_x * 1e3, "max_y": self.max_y * 1e3,
                "rms_x": self.rms_x * 1e3, "rms_y": self.rms_y * 1e3}


def tracking_error(ref: np.ndarray, plant: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(e_x, e_y) of (n, >=2) pose arrays [x, y, ...]."""
    ref = np.asarray(ref, dtype=float)
    plant = np.asarray(plant, dtype=float)
    if ref.shape[0] != plant.shape[0] or ref.ndim != 2 or plant.ndim != 2 \
            or ref.shape[1] < 2 or plant.shape[1] < 2:
        raise ValueError(f"pose arrays must be (n, >=2) of equal length, got {ref.shape} "
                         f"and {plant.shape}")
    return ref[:, 0] - plant[:, 0], ref[:, 1] - plant[:, 1]


def _max_rms(e: np.ndarray) -> tuple[float, float]:
    e = e[np.isfinite(e)]
    if e.size == 0:
        return math.nan, math.nan
    a = np.abs(e)
    return float(a.max()), float(math.sqrt(float(np.mean(a * a))))


def error_stats(ref: np.ndarray, plant: np.ndarray) -> ErrorStats:
    """Max and RMS of |e_x|, |e_y| over the finite samples."""
    ex, ey = tracking_error(ref, plant)
    mx, rx = _max_rms(ex)
    my, ry = _max_rms(ey)
    n = int(np.count_nonzero(np.isfinite(ex) & np.isfinite(ey)))
    return ErrorStats(mx, my, rx, ry, n)


def loglog_slope(h: list[float] | np.ndarray, err: list[float] | np.ndarray) -> float:
    """Least-squares slope of log(err) against log(h): ~1 for an O(h) residual."""
    h = np.asarray(h, dtype=float)
    err = np.asarray(err, dtype=float)
    ok = np.isfinite(err) & (err > 0) & (h > 0)
    if np.count_nonzero(ok) < 2:
        return math.nan
    return float(np.polyfit(np.log(h[ok]), np.log(err[ok]), 1)[0])
