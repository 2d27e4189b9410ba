"""One case's result, read back from its trace: poses, run metadata, the first error logged.

A report from fresh runs and one from ``--from-traces`` are computed by this same code from
the same bytes: ``ref.pose`` and ``plant.pose`` at the diagram's record rate, read through
the engine's public trace reader (:mod:`cosim.recording`).

A run that fails (NaN/Inf: the robot diverged; an algebraic loop that did not converge) is
not an error of the study: its trace is finished by the engine, its error is in the trace's
/log channel, and its result has ``status`` "diverged" with the time it happened.
"""
from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cosim import TraceError
from cosim.recording import read_log, read_metadata, read_signals

from .cases import Case
from .metrics import ErrorStats, error_stats

POSE_TOPICS = ("/ref/pose", "/plant/pose")
POSE_FIELDS = ("x", "y", "phi")
DIVERGED = re.compile(r"became (NaN|Inf)|did not converge|diverged")
ERROR_LEVEL = 4          # foxglove.Log ERROR (5 = FATAL)


@dataclass
class CaseResult:
    name: str
    case: Case
    step: float
    stop_time: float
    t: np.ndarray
    ref: np.ndarray            # (n, 3) reference pose [x, y, phi]
    plant: np.ndarray          # (n, 3) robot pose
    status: str = "completed"  # completed | diverged | failed | incomplete
    message: str = ""
    t_fail: float | None = None
    wall_time: float = math.nan
    trace: str | None = None
    stats: ErrorStats = field(init=False)

    def __post_init__(self) -> None:
        self.stats = error_stats(self.ref, self.plant) if len(self.t) else \
            ErrorStats(math.nan, math.nan, math.nan, math.nan, 0)

    @property
    def ok(self) -> bool:
        return self.status == "completed"

    def status_text(self) -> str:
        if self.status == "diverged":
            return f"diverged at t={self.t_fail:g} s"
        if self.status == "failed":
            return f"failed: {self.message}"
        if self.status == "incomplete":
            end = self.t[-1] if len(self.t) else 0.0
            return f"trace ends at t={end:g} s of {self.stop_time:g} s"
        return "completed"


@dataclass
class TraceData:
    t: np.ndarray
    ref: np.ndarray
    plant: np.ndarray
    run: dict
    error: tuple[str, float] | None


def _on_times(signal, times: np.ndarray) -> np.ndarray:
    """The signal's pose fields at ``times`` (NaN where it has no sample or no field)."""
    out = np.full((len(times), len(POSE_FIELDS)), math.nan)
    if signal is None:
        return out
    rows = np.searchsorted(times, signal.t_ns)
    for i, key in enumerate(POSE_FIELDS):
        if key in signal.fields:
            out[rows, i] = signal.fields[key]
    return out


def read_trace(path: str | os.PathLike) -> TraceData:
    """ref.pose, plant.pose, the run metadata and the first error logged, from a trace.

    Both poses on the union of their log times (NaN where one has no sample)."""
    signals = read_signals(path, POSE_TOPICS)
    if not signals:
        raise TraceError(f"{os.fspath(path)}: no {POSE_TOPICS[0]} / {POSE_TOPICS[1]} messages")
    ref, plant = (signals.get(topic) for topic in POSE_TOPICS)
    times = np.unique(np.concatenate([s.t_ns for s in signals.values()]))
    error = next(((e.message, e.t) for e in read_log(path) if e.level >= ERROR_LEVEL), None)
    return TraceData(times.astype(float) / 1e9, _on_times(ref, times), _on_times(plant, times),
                     read_metadata(path).get("run", {}), error)


def result_from_trace(path: str | os.PathLike, case: Case, name: str | None = None,
                      wall_time: float = math.nan) -> CaseResult:
    d = read_trace(path)
    step = float(d.run.get("step", "nan"))
    stop = float(d.run.get("stop_time", "nan"))
    status, message, t_fail = "completed", "", None
    if d.error is not None:
        message, t_fail = d.error
        m = re.match(r"t=([-+0-9.eE]+) s", message)
        if m:
            t_fail = float(m.group(1))
        status = "diverged" if DIVERGED.search(message) else "failed"
    elif math.isfinite(stop) and math.isfinite(step) and d.t[-1] < stop - 0.5 * step:
        status = "incomplete"
    return CaseResult(name or case.name, case, step, stop, d.t, d.ref, d.plant, status,
                      message, t_fail, wall_time, os.fspath(path))


def find_trace(folder: Path, name: str) -> Path | None:
    """``folder/[traces/]name.mcap``, whichever exists."""
    for base in (folder / "traces", folder):
        p = base / f"{name}.mcap"
        if p.is_file():
            return p
    return None
