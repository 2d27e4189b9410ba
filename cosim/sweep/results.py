"""The sweep's tables: ``results.csv`` (+ ``results.parquet`` with pyarrow), ``summary.md``
and ``summary.png``.

One row per run, in run order: ``run``, the swept values, ``seed``, the metrics, ``status``
(ok, failed, incomplete, error, died), ``error`` and ``wall_s``. Numbers are written with
``repr`` so a table read back holds the same floats; everything but ``wall_s`` depends only
on the sweep file, never on the workers or the scheduler.
"""
from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from .plan import Run
from .spec import DIAGRAM_KEY, SweepSpec
from .worker import Outcome

RESULTS = "results.csv"


def columns(spec: SweepSpec) -> list[str]:
    return (["run"] + spec.swept + ["seed"] + [m.name for m in spec.metrics]
            + ["status", "error", "wall_s"])


def fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        return "nan" if math.isnan(v) else repr(v)
    if isinstance(v, (int, str)):
        return str(v)
    return json.dumps(v)


def row(spec: SweepSpec, run: Run, out: Outcome, seed: int | None = None) -> dict[str, str]:
    """The run's row; ``seed``: the planned seed (:meth:`Run.planned_seed`), so a run whose
    worker died still has it."""
    r = {"run": str(run.index)}
    r.update({k: fmt(run.values[k]) for k in spec.swept})
    r["seed"] = fmt(seed if seed is not None else out.seed)
    r.update({m.name: fmt(out.metrics.get(m.name, math.nan)) for m in spec.metrics})
    r.update(status=out.status, error=out.error, wall_s=f"{out.wall:.4f}")
    return r


def run_key(spec: SweepSpec, run: Run) -> tuple:
    return (str(run.index),) + tuple(fmt(run.values[k]) for k in spec.swept) + (
        fmt(run.seed) if run.seed is not None else "",)


def row_key(spec: SweepSpec, r: dict) -> tuple:
    return (r.get("run", ""),) + tuple(r.get(k, "") for k in spec.swept) + (
        r.get("seed", "") if spec.repeat is not None else "",)


def read_rows(path: str | os.PathLike) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def write_rows(path: Path, cols: Sequence[str], rows: Iterable[dict]) -> None:
    tmp = path.with_suffix(".csv.tmp")
    with open(tmp, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, cols, extrasaction="ignore")
        w.writeheader()
        for r in sorted(rows, key=lambda r: int(r["run"])):
            w.writerow(r)
    os.replace(tmp, path)


def write_parquet(path: Path, cols: Sequence[str], rows: list[dict]) -> bool:
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return False
    rows = sorted(rows, key=lambda r: int(r["run"]))
    table = {c: [_num(r.get(c, "")) for r in rows] for c in cols}
    for c, v in table.items():   # a column that is not all numbers stays text
        if any(isinstance(x, str) for x in v):
            table[c] = [r.get(c, "") for r in rows]
    pq.write_table(pa.table(table), path)
    return True


def _num(s: str):
    try:
        return float(s)
    except (TypeError, ValueError):
        return s


# -- summary -------------------------------------------------------------------------------
def summarize(spec: SweepSpec, rows: list[dict]) -> list[dict]:
    """Per group of swept values (in run order): n, ok, and mean/std/min/max of each metric
    over the group's ok runs (the repeats)."""
    groups: dict[tuple, list[dict]] = {}
    for r in sorted(rows, key=lambda r: int(r["run"])):
        groups.setdefault(tuple(r.get(k, "") for k in spec.swept), []).append(r)
    out = []
    for key, rs in groups.items():
        ok = [r for r in rs if r["status"] == "ok"]
        g = {"values": dict(zip(spec.swept, key)), "n": len(rs), "ok": len(ok), "stats": {}}
        for m in spec.metrics:
            v = np.array([_f(r[m.name]) for r in ok], dtype=float)
            v = v[np.isfinite(v)]
            g["stats"][m.name] = ({"mean": float(v.mean()), "std": float(v.std(ddof=1))
                                   if v.size > 1 else 0.0, "min": float(v.min()),
                                   "max": float(v.max())} if v.size else
                                  {k: math.nan for k in ("mean", "std", "min", "max")})
        out.append(g)
    return out


def _f(s: str) -> float:
    try:
        return float(s)
    except (TypeError, ValueError):
        return math.nan


def summary_markdown(spec: SweepSpec, groups: list[dict], n_planned: int) -> str:
    done = sum(g["n"] for g in groups)
    ok = sum(g["ok"] for g in groups)
    diagrams = ", ".join(f"`{d}`" for d in spec.diagrams.values() or [spec.diagram])
    lines = [f"# Sweep {spec.name}", "",
             f"Diagram {diagrams}; {done} of {n_planned} runs in the table, {ok} ok. "
             "Statistics over the ok runs of each group (the repeats); std is the sample "
             "standard deviation.", ""]
    for m in spec.metrics:
        lines += [f"## {m.name}", "", f"`{m.text}`" + (
            f", window [{m.window[0]:g}, {'end' if m.window[1] is None else f'{m.window[1]:g}'}] s"
            if m.window != (0.0, None) else ""), ""]
        head = spec.swept + ["runs", "ok", "mean", "std", "min", "max"]
        lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for g in groups:
            s = g["stats"][m.name]
            lines.append("| " + " | ".join([g["values"][k] for k in spec.swept] +
                                           [str(g["n"]), str(g["ok"])] +
                                           [f"{s[k]:.6g}" for k in ("mean", "std", "min", "max")])
                         + " |")
        lines.append("")
    return "\n".join(lines)


def summary_plot(spec: SweepSpec, groups: list[dict], path: Path) -> bool:
    """Each metric against each numeric swept parameter, mean with a +-std bar."""
    numeric = [k for k in spec.swept
               if all(not math.isnan(_f(g["values"][k])) for g in groups)]
    if not numeric or not groups:
        return False
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ms = spec.metrics
    fig, axes = plt.subplots(len(ms), len(numeric), squeeze=False,
                             figsize=(4 * len(numeric), 2.8 * len(ms)))
    series = [(label, [g for g in groups if g["values"].get(DIAGRAM_KEY, label) == label])
              for label in (spec.diagrams if DIAGRAM_KEY in spec.swept else [None])]
    for i, m in enumerate(ms):
        for j, k in enumerate(numeric):
            ax = axes[i][j]
            for label, gs in series:     # one series per diagram of a list
                x = np.array([_f(g["values"][k]) for g in gs])
                y = np.array([g["stats"][m.name]["mean"] for g in gs])
                e = np.array([g["stats"][m.name]["std"] for g in gs])
                ax.errorbar(x, y, yerr=e, fmt="o", capsize=3, ms=4,
                            label=None if label is None else Path(label).stem)
            ax.set_xlabel(k)
            ax.set_ylabel(m.name)
            ax.grid(alpha=0.3)
            if len(series) > 1 and i == j == 0:
                ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return True
