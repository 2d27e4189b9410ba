"""``cosim compare TRACE REFERENCE.csv``: recorded signals against a reference CSV, in a tube.

The rules (docs/compare.md):

- **CSV**: a header row, then one row per time; the column ``time`` [s] (any position, any
  case) and one column per signal, as ``fmpy simulate`` writes them (names may be quoted).
  Time must not decrease; equal times (an event: the values before and after it) are kept.
- **names**: a column matches the recorded signal of the same name, in either of the forms
  :func:`signal_names` gives (``/plant/pose.x`` as ``cosim trace export`` writes it, or
  ``plant.pose.x``; ``plant.y`` for a scalar port, ``motor.tau[0]`` for an unnamed vector
  element, from 0); ``--map SIGNAL=COLUMN`` pairs any other.
- **time alignment**: the trace is interpolated linearly at the reference's times; reference
  rows outside the trace's time range fail.
- **verdict** (the FMI cross-check's tube, with explicit sizes): at each reference time the
  tube spans the reference's values within ``time_tol`` of it (all values at that time when
  ``time_tol`` = 0, so an event's before and after both count), widened by
  ``w = atol + rtol * (max - min of the reference signal)`` (``max |ref|`` for a constant
  signal). A signal passes when no interpolated trace value leaves its tube.
"""
from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from ..errors import DiagramError, Location, Problem
from .reader import Signal, read_signals

TIME = "time"


@dataclass(frozen=True)
class Reference:
    """A reference CSV: its times and its columns by name."""

    path: str
    t: np.ndarray
    columns: dict[str, np.ndarray]


@dataclass(frozen=True)
class SignalVerdict:
    signal: str
    column: str
    points: int            # reference times compared
    outside: int           # of them outside the tube
    max_abs: float         # largest |trace - reference| (to the tube's centre span)
    tube: float            # the tube's half height w
    worst_time: float      # s, where the trace is farthest out (or closest to leaving)
    first_fail: float      # s, first time outside the tube (nan if none)
    note: str = ""

    @property
    def passed(self) -> bool:
        return self.outside == 0

    @property
    def margin(self) -> float:
        """max |trace - reference| / w: above 1 the signal fails."""
        return self.max_abs / self.tube if self.tube > 0 else math.inf


def read_reference(path: str | os.PathLike) -> Reference:
    """Read a reference CSV; DiagramError (file:line, hint) for a file it cannot use."""
    path = os.fspath(path)
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise _bad(path, 1, "the file is empty", "write a header row: time,<signal>,...")
    header = [h.strip().strip('"') for h in rows[0]]
    lower = [h.lower() for h in header]
    if TIME not in lower:
        raise _bad(path, 1, f"no {TIME!r} column (columns: {', '.join(header)})",
                   "the first column of an fmpy CSV is time [s]")
    it = lower.index(TIME)
    data = [[math.nan] * len(header) for _ in rows[1:]]
    widths: list[int | None] = [None] * len(header)   # > 1: fmpy's FMI 3 array cells
    for n, row in enumerate(rows[1:]):
        if len(row) != len(header):
            raise _bad(path, n + 2, f"{len(row)} values for {len(header)} columns",
                       "one value per column")
        for j, cell in enumerate(row):
            items = cell.split()
            if not items:
                continue
            try:
                data[n][j] = [float(v) for v in items] if len(items) > 1 else float(items[0])
            except ValueError:
                raise _bad(path, n + 2, f"column {header[j]!r}: {cell.strip()!r} is not a "
                           "number", "numbers only; an empty cell is a missing value") from None
            if widths[j] is None:
                widths[j] = len(items)
            if widths[j] != len(items) or (j == it and len(items) > 1):
                raise _bad(path, n + 2, f"column {header[j]!r}: {len(items)} values in a cell, "
                           f"{widths[j]} above", "the same array size in every row")
    columns: dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        if (widths[j] or 1) == 1:
            columns[name] = np.array([row[j] for row in data], dtype=float)
            continue
        cells = [row[j] if isinstance(row[j], list) else [math.nan] * widths[j] for row in data]
        for e in range(widths[j]):   # FMI 3 array ``y`` -> ``y[1]``, ``y[2]`` (as in FMI 2)
            columns[f"{name}[{e + 1}]"] = np.array([c[e] for c in cells], dtype=float)
    t = columns.pop(header[it])
    for n in range(len(t)):
        if not math.isfinite(t[n]):
            raise _bad(path, n + 2, "time is missing or not finite", "a number of seconds")
        if n and t[n] < t[n - 1]:
            raise _bad(path, n + 2, f"time goes back from {t[n - 1]:.9g} to {t[n]:.9g} s",
                       "rows in time order (equal times mark an event)")
    if len(t) < 1:
        raise _bad(path, 1, "no data rows", "one row per time after the header")
    return Reference(path, t, columns)


def _bad(path: str, line: int, message: str, hint: str) -> DiagramError:
    return DiagramError(Problem(message, where=Location(path, line, 1), hint=hint))


def signal_names(signals: dict[str, Signal]) -> dict[str, tuple[Signal, str]]:
    """Every name a recorded field answers to -> (signal, field): ``<topic>.<field>`` and
    ``<block>.<port>[.<field>]`` (``value`` left out: ``plant.y``, ``motor.tau[0]``)."""
    out: dict[str, tuple[Signal, str]] = {}
    for sig in signals.values():
        for field in sig.fields:
            out[f"{sig.topic}.{field}"] = (sig, field)
            if sig.block and sig.port:
                base = f"{sig.block}.{sig.port}"
                if field == "value":
                    out[base] = (sig, field)
                elif field.startswith("value["):
                    out[base + field[len("value"):]] = (sig, field)
                else:
                    out[f"{base}.{field}"] = (sig, field)
    return out


def pairs(trace: str | os.PathLike, ref: Reference, mapping: Sequence[str] = ()
          ) -> list[tuple[str, str, Signal, str]]:
    """(signal name, column, Signal, field) to compare: ``mapping`` (``SIGNAL=COLUMN``) and
    every column that names a recorded signal. DiagramError for a bad map or no pair."""
    signals = read_signals(trace)
    names = signal_names(signals)
    where = Location(os.fspath(trace))
    chosen: dict[str, str] = {}
    for item in mapping:
        sig, eq, col = item.partition("=")
        sig, col = sig.strip(), col.strip().strip('"')
        if not eq or not sig or not col:
            raise DiagramError(Problem(f"--map {item!r}: expected SIGNAL=COLUMN",
                                       hint="e.g. --map motor.tau[0]=tau[1]"))
        if sig not in names:
            raise DiagramError(Problem(f"--map {item}: no recorded signal {sig!r}", where=where,
                                       hint="signals: " + _some(names)))
        if col not in ref.columns:
            raise DiagramError(Problem(f"--map {item}: {ref.path} has no column {col!r}",
                                       where=Location(ref.path, 1, 1),
                                       hint="columns: " + _some(ref.columns)))
        chosen[col] = sig
    for col in ref.columns:
        if col not in chosen and col in names:
            chosen[col] = col
    if not chosen:
        raise DiagramError(Problem(f"no column of {ref.path} names a recorded signal",
                                   where=Location(ref.path, 1, 1),
                                   hint="pair them with --map SIGNAL=COLUMN; signals: "
                                        + _some(names)))
    return [(sig, col, *names[sig]) for col, sig in chosen.items()]


def _some(names, n: int = 12) -> str:
    items = sorted(names)
    return ", ".join(items[:n]) + (f", ... ({len(items)} in all)" if len(items) > n else "")


def tube(t: np.ndarray, y: np.ndarray, rtol: float, atol: float, time_tol: float
         ) -> tuple[np.ndarray, np.ndarray, float]:
    """(lower, upper, w): the reference's span within ``time_tol`` of each of its times
    (its values at that very time when 0) and the half height w added on either side."""
    lo_i = np.searchsorted(t, t - time_tol, side="left")
    hi_i = np.searchsorted(t, t + time_tol, side="right")
    lower = np.array([np.nanmin(y[a:b]) for a, b in zip(lo_i, hi_i)])
    upper = np.array([np.nanmax(y[a:b]) for a, b in zip(lo_i, hi_i)])
    span = float(np.nanmax(y) - np.nanmin(y))
    scale = span if span > 0 else float(np.nanmax(np.abs(y)))
    return lower, upper, atol + rtol * scale


def judge(name: str, column: str, sig: Signal, field: str, ref: Reference, rtol: float,
          atol: float, time_tol: float) -> tuple[SignalVerdict, dict]:
    """The verdict of one signal, and the arrays a plot of it needs."""
    y_ref = ref.columns[column]
    keep = ~np.isnan(y_ref)
    t, y_ref = ref.t[keep], y_ref[keep]
    ts, ys = sig.t, sig.fields[field]
    if not len(t):
        return SignalVerdict(name, column, 0, 0, 0.0, 0.0, math.nan, math.nan,
                             "the column has no values"), {}
    lower, upper, w = tube(t, y_ref, rtol, atol, time_tol)
    if len(ts):
        eps = max(1e-9, 1e-12 * max(abs(ts[0]), abs(ts[-1])))   # s: times printed rounded
        inside_time = (t >= ts[0] - eps) & (t <= ts[-1] + eps)
    else:
        inside_time = np.zeros(len(t), bool)
    y = np.interp(t, ts, ys) if len(ts) else np.full(len(t), math.nan)
    dev = np.maximum(lower - y, y - upper).clip(min=0.0)   # distance outside the span
    dev = np.where(np.isnan(y), math.inf, dev)
    out = (dev > w) | ~inside_time
    j = int(np.argmax(np.where(inside_time, dev, -1.0)))
    first = float(t[np.argmax(out)]) if out.any() else math.nan
    note = ""
    if not inside_time.all():
        note = (f"{int((~inside_time).sum())} reference times outside the trace's "
                f"{ts[0]:.9g} to {ts[-1]:.9g} s" if len(ts) else "the trace has no samples")
    verdict = SignalVerdict(name, column, int(len(t)), int(out.sum()), float(dev[j]), w,
                            float(t[j]), first, note)
    return verdict, {"t": t, "y": y, "ref": y_ref, "lower": lower - w, "upper": upper + w,
                     "out": out, "trace_t": ts, "trace_y": ys}


def compare_csv(trace: str | os.PathLike, reference: str | os.PathLike,
                mapping: Sequence[str] = (), rtol: float = 1e-3, atol: float = 1e-9,
                time_tol: float = 0.0) -> tuple[list[SignalVerdict], dict[str, dict]]:
    """Verdicts of every paired signal (see the module docstring) and their plot data."""
    ref = read_reference(reference)
    verdicts, curves = [], {}
    for name, column, sig, field in pairs(trace, ref, mapping):
        v, c = judge(name, column, sig, field, ref, rtol, atol, time_tol)
        verdicts.append(v)
        curves[name] = c
    return verdicts, curves


def worst(verdicts: list[SignalVerdict]) -> SignalVerdict:
    """The signal farthest out of (or closest to leaving) its tube."""
    return max(verdicts, key=lambda v: (not v.passed, v.margin))


def write_report(verdicts: list[SignalVerdict], path: str | os.PathLike) -> None:
    """One row per signal: verdict, points, outside, max |trace - ref|, w, times, note."""
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(["signal", "column", "verdict", "points", "outside", "max_abs", "tube",
                    "worst_time", "first_fail", "note"])
        for v in verdicts:
            w.writerow([v.signal, v.column, "pass" if v.passed else "FAIL", v.points,
                        v.outside, repr(v.max_abs), repr(v.tube), repr(v.worst_time),
                        "" if math.isnan(v.first_fail) else repr(v.first_fail), v.note])


def plot_worst(verdict: SignalVerdict, curve: dict, path: str | os.PathLike) -> None:
    """PNG of one signal: the reference's tube, the reference, the trace, points outside."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 4.5))
    if curve:
        ax.fill_between(curve["t"], curve["lower"], curve["upper"], color="0.85",
                        label=f"tube (w = {verdict.tube:.3g})", step=None)
        ax.plot(curve["t"], curve["ref"], color="0.3", lw=1.0, label=f"reference {verdict.column}")
        ax.plot(curve["trace_t"], curve["trace_y"], color="C0", lw=1.0, label="trace")
        out = curve["out"]
        if out.any():
            ax.plot(curve["t"][out], curve["y"][out], "x", color="C3", ms=4,
                    label=f"outside ({verdict.outside})")
    state = "pass" if verdict.passed else "FAIL"
    ax.set_title(f"{verdict.signal}: {state}, max |trace - ref| {verdict.max_abs:.3g} "
                 f"at t = {verdict.worst_time:.6g} s")
    ax.set_xlabel("time [s]")
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100, metadata={"Software": None})
    plt.close(fig)


def format_verdicts(verdicts: list[SignalVerdict]) -> str:
    """Text for ``cosim compare``: one line per signal, FAIL lines located in time."""
    width = max(len(f"{v.signal} ~ {v.column}") for v in verdicts)
    lines = [f"{'signal ~ column':<{width}}  verdict  {'max |d|':>10}  {'tube w':>10}  "
             f"{'at t [s]':>10}  outside/points"]
    for v in verdicts:
        pair = f"{v.signal} ~ {v.column}"
        lines.append(f"{pair:<{width}}  {'pass' if v.passed else 'FAIL':<7}  {v.max_abs:10.3e}  "
                     f"{v.tube:10.3e}  {v.worst_time:10.6g}  {v.outside}/{v.points}")
    failed = [v for v in verdicts if not v.passed]
    for v in failed:
        note = f"; {v.note}" if v.note else ""
        lines.append(f"FAIL {v.signal}: {v.outside} of {v.points} points outside the tube, "
                     f"the first at t = {v.first_fail:.9g} s; farthest at t = "
                     f"{v.worst_time:.9g} s (|trace - reference| {v.max_abs:.3g}, w "
                     f"{v.tube:.3g}){note}")
    lines.append(f"{len(verdicts) - len(failed)} of {len(verdicts)} signals pass")
    return "\n".join(lines)


def default_outputs(trace: str | os.PathLike) -> tuple[Path, Path]:
    """``<trace>.compare.csv`` and ``<trace>.compare.png`` beside the trace."""
    stem = Path(trace).with_suffix("")
    return Path(f"{stem}.compare.csv"), Path(f"{stem}.compare.png")
