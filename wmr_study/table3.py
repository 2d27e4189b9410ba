"""Table 3 of the paper (the KF forgetting factor xi, eq 35) by Monte Carlo over seeds.

``table3(out)`` runs two sweeps with :func:`cosim.sweep.run_sweep`:

- ``diagrams/sweeps/kf_xi.yaml``: xi = 1..5 on ``rac_afc_kf_none`` (eq 31-39 with the
  adaptive covariance of eq 35), repeats over the sensor-noise seed. Table 3's column is
  "mean difference between the trajectory before and after using KF": we give the sensor
  path (``meas.z``, eq 33-34) and the KF path (``kf.pose``), each against the reference,
  their distance from each other, and the KF's distance from the true pose, each as
  mean +- std over the seeds (the std is the sample std of the per-seed means).
- ``diagrams/sweeps/kf_xi_noise.yaml``: xi = 1, 3, 5 with the measurement noise and the
  odometry drift each raised in turn: the measurement that says why a minimum in xi does
  or does not appear. The noise is never tuned towards the paper's numbers.

The sizes (seeds x seconds) are those of the sweep files; docs/study.md states them.
"""
from __future__ import annotations

import math
from pathlib import Path

from cosim.sweep import load_sweep, run_sweep

from .cases import diagram_dir
from .signals import KF, LRF, ODOMETRY

PAPER_TABLE3 = {1: 31.3, 2: 28.8, 3: 26.7, 4: 29.6, 5: 30.5}
"""Table 3: mean difference between the trajectory before and after the KF [mm]."""
XI = f"{KF}.xi"


def sweep_dir() -> Path:
    return diagram_dir().parent / "sweeps"


def run(out: Path, name: str, workers: int = 2):
    """Run ``diagrams/sweeps/<name>.yaml`` into ``out/<name>``; the SweepResult."""
    spec = load_sweep(sweep_dir() / f"{name}.yaml")
    return run_sweep(spec, Path(out) / name, workers=workers)


def _pm(stats: dict) -> str:
    m, s = stats["mean"], stats["std"]
    return "—" if not math.isfinite(m) else f"{m:.2f} ± {s:.2f}"


def _size(result) -> str:
    spec = result.spec
    stop = spec.fixed.get("simulation.stop_time", "the diagram's")
    n = result.groups[0]["n"] if result.groups else 0
    return f"{n} seeds x {stop} s per value"


def table3_lines(main, why=None) -> list[str]:
    """The Markdown of Table 3 (and of the noise/drift measurement) from the sweep results."""
    lines = ["## Table 3: the forgetting factor ξ (Monte Carlo)", "",
             f"`diagrams/sweeps/kf_xi.yaml` on `rac_afc_kf_none` ({_size(main)}; "
             "mean ± sample std over the seeds of each run's mean distance, mm). Sensor path: "
             "`controller.meas.z` (x from the LRF, y from odometry, phi fused; eq 33-34), i.e. the "
             "trajectory before the KF; KF path: `controller.kf.pose`, after it.", "",
             "| ξ | paper [mm] | sensor path - ref | KF path - ref | sensor path - KF path | "
             "KF - true pose | sensor - true pose | tracking RMS |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|"]
    by_xi = {}
    for g in main.groups:
        xi = int(float(g["values"][XI]))
        by_xi[xi] = g["stats"]
        st = g["stats"]
        cells = [_pm(st[k]) if k in st else "—" for k in
                 ("sensor_ref_mm", "kf_ref_mm", "sensor_kf_mm", "kf_plant_mm",
                  "sensor_plant_mm", "tracking_rms_mm")]
        lines.append(f"| {xi} | {PAPER_TABLE3.get(xi, math.nan):g} | " + " | ".join(cells) + " |")
    if by_xi:
        kf = {xi: st["kf_ref_mm"]["mean"] for xi, st in by_xi.items()}
        best = min(kf, key=kf.get)
        spread = max(st["kf_ref_mm"]["std"] for st in by_xi.values())
        rng = max(kf.values()) - min(kf.values())
        lines += ["", f"The KF path's mean distance from the reference is smallest at ξ = "
                  f"{best} (the paper: ξ = 3); across ξ = 1..5 it changes by {rng:.2f} mm, "
                  f"against a seed-to-seed spread (std) of up to {spread:.2f} mm. "
                  + ("A minimum at ξ = 3 appears." if best == 3 else
                     "No minimum at ξ = 3 appears.")]
    if why is not None:
        lines += why_lines(why)
    return lines


def _scenario(values: dict) -> str:
    if float(values.get(f"{ODOMETRY}.r", "0.15")) != 0.15:
        return "odometry drift (odo.r +1 %)"
    if "0.05" in str(values.get(f"{LRF}.noise_std", "")):
        return "LRF and camera noise x5"
    return "paper noise"


def why_lines(why) -> list[str]:
    lines = ["", f"Why, measured (`diagrams/sweeps/kf_xi_noise.yaml`, {_size(why)}): each "
             "sensor setting with ξ = 1, 3, 5. The KF gains over the sensors when its distance "
             "from the true pose is below the sensor path's.", "",
             "| setting | ξ | sensor - true pose | KF - true pose | sensor path - ref | "
             "KF path - ref |", "|---|---:|---:|---:|---:|---:|"]
    order = ("paper noise", "LRF and camera noise x5", "odometry drift (odo.r +1 %)")
    for g in sorted(why.groups, key=lambda g: (order.index(_scenario(g["values"])),
                                               float(g["values"][XI]))):
        st = g["stats"]
        lines.append(f"| {_scenario(g['values'])} | {int(float(g['values'][XI]))} | "
                     + " | ".join(_pm(st[k]) for k in ("sensor_plant_mm", "kf_plant_mm",
                                                        "sensor_ref_mm", "kf_ref_mm")) + " |")
    return lines


def table3(out: Path, workers: int = 2) -> list[str]:
    """Run both sweeps into ``out`` and return the report section."""
    return table3_lines(run(out, "kf_xi", workers), run(out, "kf_xi_noise", workers))
