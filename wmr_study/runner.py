"""Running the study's cases in parallel.

Each case runs in a worker process (``multiprocessing``, 2 workers by default): the diagram
is loaded with ``cosim.load`` (stop time and step as ``--set`` overrides) and run by
``cosim.run``, which writes the case's MCAP trace (open it in Foxglove). The case's result
is then read back from that trace (:mod:`.results`), so a run and ``--from-traces`` give the
same numbers.
"""
from __future__ import annotations

import math
import multiprocessing
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

import cosim

from .cases import Case
from .results import CaseResult, result_from_trace


@dataclass(frozen=True)
class Job:
    name: str
    case: Case
    diagram: str
    trace: str
    stop_time: float | None = None
    step: float | None = None


def run_job(job: Job) -> CaseResult:
    """Run one case (in a worker): write its trace, read the poses back."""
    sets = []
    if job.stop_time is not None:
        sets.append(f"simulation.stop_time={job.stop_time!r}")
    if job.step is not None:
        sets.append(f"simulation.step={job.step!r}")
    t0 = time.perf_counter()
    try:
        model = cosim.check(cosim.load(job.diagram, sets))
    except cosim.CosimError as exc:
        return _failed(job, " ".join(str(exc).split()), time.perf_counter() - t0)
    try:
        cosim.run(model, job.trace)
    except cosim.RunError:
        pass                 # the trace is finished and holds the error in /log
    except cosim.CosimError as exc:
        return _failed(job, " ".join(str(exc).split()), time.perf_counter() - t0)
    return result_from_trace(job.trace, job.case, job.name, time.perf_counter() - t0)


def _failed(job: Job, message: str, wall: float) -> CaseResult:
    empty = np.zeros((0, 3))
    return CaseResult(job.name, job.case, job.step or math.nan, job.stop_time or math.nan,
                      np.zeros(0), empty, empty, "failed", message, None, wall, None)


def case_jobs(cases: Sequence[Case], trace_dir: Path, stop_time: float | None) -> list[Job]:
    return [Job(c.name, c, str(c.diagram()), str(trace_dir / f"{c.name}.mcap"), stop_time)
            for c in cases]


def _cost(job: Job) -> float:
    """A rough relative cost, to start the long runs first."""
    k = 4.0 if "kf" in job.case.controller else 2.0 if "afc" in job.case.controller else 1.0
    return k * (job.stop_time or 64.0) / (job.step or 1e-3)


def run_jobs(jobs: Sequence[Job], workers: int = 2,
             progress: Callable[[CaseResult], None] | None = None) -> dict[str, CaseResult]:
    """Run the jobs on ``workers`` processes (1: in this process); results by job name."""
    out: dict[str, CaseResult] = {}
    ordered = sorted(jobs, key=_cost, reverse=True)
    if workers <= 1 or len(ordered) <= 1:
        for job in ordered:
            out[job.name] = r = run_job(job)
            if progress:
                progress(r)
        return out
    method = "fork" if sys.platform.startswith("linux") else "spawn"
    ctx = multiprocessing.get_context(method)
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        futures = {pool.submit(run_job, job): job for job in ordered}
        try:
            for fut in as_completed(futures):
                r = fut.result()
                out[r.name] = r
                if progress:
                    progress(r)
        except BaseException:
            for f in futures:
                f.cancel()
            raise
    return {job.name: out[job.name] for job in jobs}
