"""The local executor: a process pool of N workers (``fork`` on Linux).

A worker that dies (killed, out of memory) breaks the pool: the runs that were unfinished
are started again in a new pool; a run unfinished in two broken pools is recorded as
``died``. Ctrl-C stops the pool; the rows finished so far are kept by the caller.
"""
from __future__ import annotations

import multiprocessing
import os
import sys
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Iterator, Sequence

from .worker import Outcome, Task, run_task

MAX_BREAKS_PER_RUN = 2


def default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def run_local(tasks: Sequence[Task], workers: int) -> Iterator[Outcome]:
    """Outcomes as runs finish (in completion order)."""
    method = "fork" if sys.platform.startswith("linux") else "spawn"
    ctx = multiprocessing.get_context(method)
    todo = list(tasks)
    breaks: dict[int, int] = {}
    while todo:
        pool = ProcessPoolExecutor(max_workers=max(1, min(workers, len(todo))), mp_context=ctx)
        futures = {pool.submit(run_task, t): t for t in todo}
        todo = []
        try:
            pending = set(futures)
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in sorted(done, key=lambda f: futures[f].index):
                    task = futures[fut]
                    try:
                        yield fut.result()
                    except BrokenProcessPool:
                        breaks[task.index] = breaks.get(task.index, 0) + 1
                        if breaks[task.index] >= MAX_BREAKS_PER_RUN:
                            yield Outcome(task.index, status="died",
                                          error="the worker process died during the run "
                                                "(killed or out of memory)")
                        else:
                            todo.append(task)
                    except Exception as exc:  # noqa: BLE001 - e.g. an unpicklable result
                        yield Outcome(task.index, status="error",
                                      error=f"{type(exc).__name__}: {exc}")
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
        todo.sort(key=lambda t: t.index)
