"""What sets the RAC-AFC-KF tracking error: one run per error source switched off.

The roundabout diagram (RAC eq 13, ideal AFC eq 14-15 with the fuzzy IN of Tables 1-2 and
eq 16, the KF of eq 31-39 over the encoders, LRF and camera, the constant 0.1 N m
disturbance) is run once with every source and once with each source removed by ``--set``
overrides; each row of the table is one run (its trace is read back with
:mod:`cosim.recording`). Sources:

- encoder quantization: ``robot.enc.pulses_per_rev=0`` (exact wheel speeds into odometry and RAC);
- LRF and camera noise: their ``noise_std`` set to 0;
- the KF: bypassed by a gain of 1 (``covariance: fading_memory``, ``xi: 1``, R = 1e-12):
  RAC then acts on the raw measurement z of eq 33-34;
- the fuzzy IN: the constant IN = diag(M_red) in RAC and AFC (``inertia_source: model``);
- the disturbance (for reference) and all of quantization, noise and fuzzy IN together.
"""
from __future__ import annotations

import math
import tempfile
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

import cosim
from cosim.recording import read_signals

from .cases import diagram_dir
from .signals import AFC, CAMERA, DIST, ENCODER, KF, KF_TOPIC, LRF, PLANT_TOPIC, RAC, REF_TOPIC

DIAGRAM = "roundabout_rac_afc_kf.yaml"
STOP_TIME = 30.0
"""s: the entry and the first part of the circle (docs/study.md gives the choice)."""

NO_QUANT = (f"{ENCODER}.pulses_per_rev=0",)
NO_NOISE = (f"{LRF}.noise_std=[0.0]", f"{CAMERA}.noise_std=[0.0, 0.0, 0.0]")
NO_KF = (f"{KF}.covariance=fading_memory", f"{KF}.xi=1.0", f"{KF}.R=[1e-12, 1e-12, 1e-12]")
NO_FUZZY = (f"{RAC}.inertia_source=model", f"{AFC}.inertia_source=model")
NO_DIST = (f"{DIST}.value=[0.0, 0.0]",)

ROWS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("every source (the roundabout run)", ()),
    ("encoder quantization off (pulses_per_rev = 0)", NO_QUANT),
    ("LRF and camera noise off", NO_NOISE),
    ("KF bypassed (gain 1: RAC on the raw z)", NO_KF),
    ("fuzzy IN off (constant IN = diag M_red)", NO_FUZZY),
    ("disturbance off", NO_DIST),
    ("quantization, noise and fuzzy IN off", NO_QUANT + NO_NOISE + NO_FUZZY),
)


def _xy(signals, topic):
    s = signals[topic]
    return s.t_ns, s.columns("x", "y")


def _rms_max_mm(a, b) -> tuple[float, float]:
    t, ia, ib = np.intersect1d(a[0], b[0], return_indices=True)
    e = np.hypot(*(a[1][ia] - b[1][ib]).T)
    e = e[np.isfinite(e)]
    if not e.size:
        return math.nan, math.nan
    return float(np.sqrt(np.mean(e * e)) * 1e3), float(e.max() * 1e3)


def run_row(args: tuple[str, tuple[str, ...], float, str]) -> dict:
    """One row: run the roundabout diagram with ``sets``; tracking and KF errors [mm]."""
    label, sets, stop_time, trace = args
    status = "ok"
    try:
        model = cosim.check(cosim.load(str(diagram_dir().parent / DIAGRAM),
                                       [f"simulation.stop_time={stop_time!r}", *sets]))
        cosim.run(model, trace)
    except cosim.RunError as exc:
        status = " ".join(str(exc).split())[:120]
    topics = [REF_TOPIC, PLANT_TOPIC, KF_TOPIC]
    s = read_signals(trace, topics)
    ref, plant, kf = (_xy(s, t) for t in topics)
    rms, mx = _rms_max_mm(ref, plant)
    kf_rms, _ = _rms_max_mm(kf, plant)
    return {"label": label, "sets": sets, "rms_mm": rms, "max_mm": mx, "kf_rms_mm": kf_rms,
            "status": status}


def decompose(stop_time: float = STOP_TIME, workers: int = 2, rows=ROWS) -> list[dict]:
    """Run every row (``workers`` processes); the rows' numbers, in ``rows`` order."""
    with tempfile.TemporaryDirectory() as tmp:
        jobs = [(label, sets, stop_time, str(Path(tmp) / f"row{i}.mcap"))
                for i, (label, sets) in enumerate(rows)]
        if workers <= 1:
            return [run_row(j) for j in jobs]
        with ProcessPoolExecutor(workers) as pool:
            return list(pool.map(run_row, jobs))


def decomposition_lines(rows: list[dict], stop_time: float = STOP_TIME) -> list[str]:
    """The report section: one table row per run."""
    base = rows[0]["rms_mm"] if rows else math.nan
    lines = ["## What sets the RAC-AFC-KF tracking error", "",
             f"`diagrams/{DIAGRAM}` for its first {stop_time:g} s, once with every source and "
             "once with each source switched off (the `--set` overrides of the last column). "
             "Tracking |e| = |ref - plant| at the point P; KF error = |kf - plant|.", "",
             r"| run | RMS \|e\| [mm] | share of the full run's RMS | max \|e\| [mm] | "
             "KF error RMS [mm] | overrides |", "|---|---:|---:|---:|---:|---|"]
    for r in rows:
        share = r["rms_mm"] / base if base and math.isfinite(base) else math.nan
        ok = r["status"] == "ok"
        cells = [f"{r['rms_mm']:.3g}", f"{100 * share:.0f} %", f"{r['max_mm']:.3g}",
                 f"{r['kf_rms_mm']:.3g}"] if ok else [r["status"], "—", "—", "—"]
        sets = ", ".join(f"`{s}`" for s in r["sets"]) or "—"
        lines.append(f"| {r['label']} | " + " | ".join(cells) + f" | {sets} |")
    return lines
