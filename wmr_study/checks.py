"""Three small sweeps behind claims of docs/study.md, run by ``cosim report`` (study ``checks``).

Each is a shipped sweep of ``diagrams/sweeps/``, run with :func:`cosim.sweep.run_sweep` into
``out/<name>``; its report section is a table of the sweep's rows, so the prose quotes no
number that a run does not regenerate:

- ``rac_amplitude``: RAC's error against the harmonic amplitude, the error per N m and the
  amplitude that gives the paper's 50 / 60 mm;
- ``afc_floor``: the ideal RAC-AFC's residual (and RAC's convergence in the step) against
  the solver, the step and the loop tolerance, one change at a time;
- ``afc_measured``: the measured AFC's error against its filter span W, the encoder
  quantization and the step.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

from cosim.sweep import load_sweep, run_sweep

from .cases import diagram_dir
from .results import CaseResult

NAMES = ("rac_amplitude", "afc_floor", "afc_measured")
PAPER_RAC_HARMONIC_MM = (50.0, 60.0)
"""The paper's RAC error under its harmonic disturbance, x / y [mm] (Figure 7's text)."""


def run(out: Path, name: str, workers: int = 2):
    spec = load_sweep(diagram_dir().parent / "sweeps" / f"{name}.yaml")
    return run_sweep(spec, Path(out) / name, workers=workers)


def _g(v: str, digits: int = 3) -> str:
    x = float(v)
    return "—" if not math.isfinite(x) else f"{x:.{digits}g}"


def _case(row: dict) -> str:
    return Path(row["diagram"]).stem


def amplitude_lines(rows: list[dict]) -> list[str]:
    lines = ["## RAC under the harmonic disturbance: error against the amplitude", "",
             "`diagrams/sweeps/rac_amplitude.yaml`: `rac_harmonic_paper_scale` with "
             "[A sin t, A cos t] N m, 64 s each.", "",
             r"| A [N m] | max \|e_x\| [mm] | max \|e_y\| [mm] |", "|---:|---:|---:|"]
    pts = []
    for r in rows:
        a = json.loads(r["dist.amplitude"])[0]
        lines.append(f"| {a:g} | {_g(r['max_ex_mm'])} | {_g(r['max_ey_mm'])} |")
        if r["status"] == "ok":
            pts.append((a, float(r["max_ex_mm"]), float(r["max_ey_mm"])))
    if pts:
        aa = sum(a * a for a, _, _ in pts)
        sx, sy = (sum(a * p[i] for a, *p in pts) / aa for i in (0, 1))   # mm per N m
        px, py = PAPER_RAC_HARMONIC_MM
        lines += ["", f"Least squares through the origin: {sx * 1e-3:.3g} / {sy * 1e-3:.3g} m "
                  f"of error per N m of amplitude (x / y). The paper's about {px:g} / {py:g} "
                  f"mm fit A = {px / sx:.2g} / {py / sy:.2g} N m; at A = 10^4 N m the run "
                  "diverges (the tracking table's `rac_harmonic`)."]
    return lines


def _label(row: dict, first: dict, keys: list[str]) -> str:
    diff = [k for k in keys if row[k] != first[k]]
    if not diff:
        return "as shipped: " + ", ".join(f"{k.split('.')[-1]} {first[k]}" for k in keys)
    return ", ".join(f"{k.split('.')[-1]} {row[k]}" for k in diff)


def floor_lines(rows: list[dict]) -> list[str]:
    keys = [k for k in rows[0] if k.startswith("simulation.")] if rows else []
    cases = list(dict.fromkeys(_case(r) for r in rows))
    first = rows[0] if rows else {}
    settings = list(dict.fromkeys(_label(r, first, keys) for r in rows))
    cell = {(_case(r), _label(r, first, keys)): r for r in rows}
    lines = ["## The ideal AFC's floor: solver, step and loop tolerance", "",
             "`diagrams/sweeps/afc_floor.yaml`: 10 s each, the paper's setting and one change "
             r"at a time. Max \|e_x\| / \|e_y\| [mm], four significant digits.", "",
             "| case | " + " | ".join(settings) + " |", "|---|" + "---:|" * len(settings)]
    for c in cases:
        cells = []
        for s in settings:
            r = cell.get((c, s))
            cells.append("—" if r is None else r["status"] if r["status"] != "ok" else
                         f"{_g(r['max_ex_mm'], 4)} / {_g(r['max_ey_mm'], 4)}")
        lines.append(f"| `{c}` | " + " | ".join(cells) + " |")
    return lines


def measured_lines(rows: list[dict], rac_none: CaseResult | None = None) -> list[str]:
    rac = max(rac_none.stats.max_x, rac_none.stats.max_y) * 1e3 \
        if rac_none is not None and rac_none.ok else math.nan
    lines = ["## The measured AFC: what sets its error", "",
             "`diagrams/sweeps/afc_measured.yaml`: `rac_afc_measured_none`, 64 s each. W: the "
             "span of eq 30 and of the matched torque filter (delay W + T); pulses/rev 0: "
             "exact wheel angles into the AFC's eq 30. RAC / this: `rac_none`'s max error "
             "(tracking table) over the row's.", "",
             r"| W [ms] | encoder pulses/rev | h [ms] | max(\|e_x\|, \|e_y\|) [mm] | "
             r"RMS \|e_x\| [mm] | RAC / this |", "|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        head = (f"| {float(r['parameters.afc_window']) * 1e3:g} | {r['afc_enc.pulses_per_rev']} "
                f"| {float(r['simulation.step']) * 1e3:g} |")
        if r["status"] != "ok":
            lines.append(head + f" {r['status']}: {r['error'].split(';')[0][:100]} | — | — |")
            continue
        e = float(r["max_err_mm"])
        lines.append(head + f" {_g(r['max_err_mm'])} | {_g(r['rms_ex_mm'])} | "
                     f"{'—' if not math.isfinite(rac) else f'{rac / e:.2g}'} |")
    return lines


def checks(out: Path, workers: int = 2,
           rac_none: CaseResult | None = None) -> dict[str, list[str]]:
    """Run the three sweeps into ``out``; their report sections by sweep name."""
    rows = {n: run(out, n, workers).rows for n in NAMES}
    return {"rac_amplitude": amplitude_lines(rows["rac_amplitude"]),
            "afc_floor": floor_lines(rows["afc_floor"]),
            "afc_measured": measured_lines(rows["afc_measured"], rac_none)}
