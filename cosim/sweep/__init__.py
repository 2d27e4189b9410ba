"""Parameter sweeps and Monte Carlo studies over one diagram (``cosim sweep``).

    from cosim.sweep import run_sweep
    result = run_sweep("diagrams/sweeps/kf_xi.yaml", "out/kf_xi", workers=2)
    for g in result.groups:                       # one per swept value, stats over repeats
        print(g["values"], g["stats"]["dist"]["mean"])

Generic engine machinery: it knows nothing of robots and runs diagrams through the public
API only. ``spec`` (the file format), ``metrics`` (the expression language), ``plan`` (the
runs, in one fixed order), ``worker`` (one run), ``local`` / ``dask_backend`` (executors),
``results`` (tables), ``cli`` (the command). See docs/sweeps.md.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path

from .plan import Run, plan_runs
from .results import (RESULTS, columns, read_rows, row, row_key, run_key, summarize,
                      summary_markdown, summary_plot, write_parquet, write_rows)
from .spec import SweepSpec, check_against_diagram, load_sweep, sweep_schema
from .worker import Task

__all__ = ["SweepSpec", "SweepResult", "Run", "load_sweep", "check_against_diagram",
           "plan_runs", "run_sweep", "summarize", "read_rows", "sweep_schema"]

WRITE_EVERY_S = 0.5   # results.csv is rewritten (atomically) at most this often while running


@dataclass
class SweepResult:
    spec: SweepSpec
    rows: list[dict] = field(default_factory=list)   # results.csv, in run order
    groups: list[dict] = field(default_factory=list)  # summarize(): per swept value
    skipped: int = 0                                   # runs kept from the table (--resume)
    ran: int = 0
    interrupted: bool = False
    out: Path | None = None


def prepare(sweep: str | os.PathLike | SweepSpec
            ) -> tuple[SweepSpec, list[Run], dict[str, int]]:
    """The checked sweep, its runs and each diagram's seed by path (DiagramError with
    file:line:column on bad input)."""
    spec = sweep if isinstance(sweep, SweepSpec) else load_sweep(sweep)
    seeds = {p: d.simulation.seed for p, d in check_against_diagram(spec).items()}
    return spec, plan_runs(spec), seeds


def _check_start(path: str, first: Run, spec: SweepSpec) -> None:
    """A checkpoint of another diagram is refused once (one line), not once per run."""
    from ..api import check
    from ..checkpoint import check_fits, read
    header, _ = read(path)
    check_fits(path, header, check(first.diagram(spec), first.overrides(spec)),
               same_parameters=False)


def run_sweep(sweep: str | os.PathLike | SweepSpec, out: str | os.PathLike, *,
              workers: int | None = None, scheduler: str | None = None, traces: bool = False,
              resume: bool = False, progress: bool = False,
              start_from: str | None = None) -> SweepResult:
    """Run every run of the sweep (or those missing from the table with ``resume``); write
    ``out/results.csv``, ``out/summary.md`` (and the plot, Parquet, traces). ``start_from``
    (or the sweep's ``from:``): every run starts from this checkpoint's state."""
    from .local import default_workers
    spec, runs, seeds = prepare(sweep)
    start_from = start_from or spec.start_from
    if start_from and runs:
        _check_start(start_from, runs[0], spec)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cols = columns(spec)
    table = out / RESULTS
    kept: dict[str, dict] = {}
    if resume and table.is_file():
        planned = {run_key(spec, r) for r in runs}
        for r in read_rows(table):
            if row_key(spec, r) in planned:
                kept[r["run"]] = r
    todo = [r for r in runs if str(r.index) not in kept]
    result = SweepResult(spec, skipped=len(kept), out=out)
    rows = dict(kept)
    n = workers or default_workers()
    trace_dir = out / "traces"
    metrics = tuple(spec.metrics)
    by_index = {r.index: r for r in runs}
    remote = scheduler is not None
    tasks = [Task(r.index, r.diagram(spec), tuple(r.overrides(spec)), metrics,
                  None if not traces or remote else str(trace_dir / f"{r.id}.mcap"),
                  traces and remote, start_from) for r in todo]
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=len(runs), initial=len(kept), unit="run", desc=spec.name,
                   dynamic_ncols=True)
    last_write = time.monotonic()
    session = None
    try:
        if remote:
            from .dask_backend import DaskSession
            from .worker import make_bundle
            session = DaskSession(scheduler, n)
            outcomes = session.run(tasks, {d: make_bundle(d) for d in
                                           dict.fromkeys(t.diagram for t in tasks)})
        else:
            from .local import run_local
            outcomes = run_local(tasks, n)
        for o in outcomes:
            run = by_index[o.index]
            if o.trace_bytes is not None:
                trace_dir.mkdir(parents=True, exist_ok=True)
                (trace_dir / f"{run.id}.mcap").write_bytes(o.trace_bytes)
            rows[str(o.index)] = row(spec, run, o, run.planned_seed(spec, seeds))
            result.ran += 1
            if bar is not None:
                bar.update(1)
            if time.monotonic() - last_write > WRITE_EVERY_S:
                write_rows(table, cols, rows.values())
                last_write = time.monotonic()
    except KeyboardInterrupt:
        result.interrupted = True
    finally:
        if session is not None:
            session.__exit__(None, None, None)
        if bar is not None:
            bar.close()
        write_rows(table, cols, rows.values())
    result.rows = sorted(rows.values(), key=lambda r: int(r["run"]))
    result.groups = summarize(spec, result.rows)
    (out / "summary.md").write_text(summary_markdown(spec, result.groups, len(runs)) + "\n",
                                    encoding="utf-8")
    write_parquet(out / "results.parquet", cols, result.rows)
    try:
        summary_plot(spec, result.groups, out / "summary.png")
    except Exception:  # noqa: BLE001 - a plot problem must not lose the tables
        pass
    return result
