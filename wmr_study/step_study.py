"""The AFC residual against the step size, from the shipped sweep ``afc_step.yaml``.

``step_study(out)`` runs ``diagrams/sweeps/afc_step.yaml`` with :func:`cosim.sweep.run_sweep`
into ``out/afc_step`` (its ``results.csv`` and ``summary.md`` stay there); ``from_table``
reads such a table back (``cosim report --from-traces``). Each row's diagram names its case
(``<controller>_<disturbance>.yaml``); its ``max_err_mm`` metric, max(|e_x|, |e_y|), is the
number of the report's step table.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from cosim.sweep import load_sweep, read_rows, run_sweep

from .cases import BY_NAME, diagram_dir

NAME = "afc_step"
METRIC = "max_err_mm"
STEP = "simulation.step"
STOP = "simulation.stop_time"


@dataclass
class StepStudy:
    """``series[(controller, disturbance)]`` = [(h [s], max error [m] or NaN), ...], in the
    sweep file's order; ``stop_time`` of the runs [s]; ``table``: the results.csv read."""

    series: dict[tuple[str, str], list[tuple[float, float]]] = field(default_factory=dict)
    stop_time: float = math.nan
    table: str = ""


def sweep_file() -> Path:
    return diagram_dir().parent / "sweeps" / f"{NAME}.yaml"


def spec(stop_time: float | None = None, diagrams=None, steps=None):
    """The sweep, optionally with another stop time, a subset of its diagrams (case names)
    or other steps (a test's short version)."""
    s = load_sweep(sweep_file())
    if stop_time is not None:
        s.fixed[STOP] = stop_time
    if diagrams is not None:
        s.diagrams = {k: v for k, v in s.diagrams.items() if Path(k).stem in diagrams}
        s.diagram = next(iter(s.diagrams.values()))
    if steps is not None:
        s.grid[STEP] = list(steps)
    return s


def step_study(out: Path, workers: int = 2, sweep=None) -> StepStudy:
    """Run the sweep (``sweep``: a SweepSpec from :func:`spec`, default the shipped file)."""
    s = sweep if sweep is not None else spec()
    result = run_sweep(s, Path(out) / s.name, workers=workers)
    return study_from_rows(result.rows, float(s.fixed[STOP]), str(result.out / "results.csv"),
                           Path(s.diagram).stem)


def from_table(folder: Path) -> StepStudy | None:
    """The study from ``folder/afc_step/results.csv``, None when there is none."""
    table = Path(folder) / NAME / "results.csv"
    if not table.is_file():
        return None
    return study_from_rows(read_rows(table), float(spec().fixed[STOP]), str(table))


def study_from_rows(rows: list[dict], stop_time: float, table: str = "",
                    only: str = "") -> StepStudy:
    """``only``: the case of a sweep over one diagram (its table has no diagram column)."""
    study = StepStudy(stop_time=stop_time, table=table)
    for r in rows:
        case = BY_NAME[Path(r["diagram"]).stem if "diagram" in r else only]
        e = float(r[METRIC]) * 1e-3 if r["status"] == "ok" else math.nan
        study.series.setdefault((case.controller, case.disturbance), []).append(
            (float(r[STEP]), e))
    return study
