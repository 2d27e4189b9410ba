"""``cosim compare TRACE_A TRACE_B``: the largest difference per signal between two traces.

Signals (read with :func:`.reader.read_signals`) are matched by topic and field; samples by log
time (only times present in both count). Used to show that swapping a block for an FMU leaves
the results unchanged.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import TraceError
from .reader import read_signals


@dataclass
class FieldDiff:
    topic: str
    field: str
    max_abs: float
    max_rel: float       # max |a - b| / max(1e-300, max |a|)
    samples: int
    worst_time: float    # s


def compare(path_a, path_b, topics=None) -> list[FieldDiff]:
    """The largest difference of every field of every signal topic the traces share."""
    a, b = read_signals(path_a, topics), read_signals(path_b, topics)
    common = [t for t in a if t in b]
    if not common:
        raise TraceError(f"{path_a} and {path_b} have no signal topic in common")
    diffs = []
    for topic in common:
        ta, fa = a[topic].t_ns, a[topic].fields
        tb, fb = b[topic].t_ns, b[topic].fields
        _, ia, ib = np.intersect1d(ta, tb, return_indices=True)
        for field in fa:
            if field not in fb:
                continue
            va, vb = fa[field][ia], fb[field][ib]
            d = np.abs(va - vb)
            if d.size == 0:
                continue
            both_nan = np.isnan(va) & np.isnan(vb)
            d = np.where(both_nan, 0.0, d)
            d = np.where(np.isnan(d), np.inf, d)
            j = int(np.argmax(d))
            scale = float(np.nanmax(np.abs(va))) if np.any(~np.isnan(va)) else 0.0
            diffs.append(FieldDiff(topic, field, float(d[j]), float(d[j]) / max(scale, 1e-300),
                                   int(d.size), float(ta[ia[j]]) / 1e9))
    return diffs


def format_diffs(diffs: list[FieldDiff], tolerance: float | None = None) -> str:
    """Text for ``cosim compare``: one line per field, EXCEEDS past ``tolerance``."""
    w = max(len(f"{d.topic}.{d.field}") for d in diffs)
    lines = [f"{'signal':<{w}}  {'max |a-b|':>11}  {'relative':>9}  {'at t [s]':>9}  samples"]
    for d in diffs:
        flag = "  EXCEEDS" if tolerance is not None and d.max_abs > tolerance else ""
        lines.append(f"{d.topic + '.' + d.field:<{w}}  {d.max_abs:11.3e}  {d.max_rel:9.2e}  "
                     f"{d.worst_time:9.4g}  {d.samples}{flag}")
    worst = max(diffs, key=lambda d: d.max_abs)
    lines.append(f"largest difference: {worst.max_abs:.3e} in {worst.topic}.{worst.field}")
    return "\n".join(lines)
