"""The local executor: a process pool of N workers (``fork`` on Linux).

A worker that dies (killed, out of memory) breaks the pool. Each worker marks, in shared
memory, the run it starts, so the parent knows which runs were running when the pool broke:
those are suspects, the runs that had not started are simply submitted again. Each suspect
is then run alone in a pool of one worker; a suspect that breaks that pool too is the one
that kills its worker, and is recorded as ``died`` (the others' rows are unaffected). The
workers ignore SIGINT: Ctrl-C interrupts the parent only, which stops the pool and keeps the
rows finished so far (the runs still running are stopped, not waited for).
"""
from __future__ import annotations

import multiprocessing
import os
import signal
import sys
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Iterator, Sequence

from .worker import Outcome, Task, run_task

DIED = "the worker process died during the run (killed or out of memory)"

_started = None        # in a worker: shared byte array, 1 at the index of each started run


def default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def _init_worker(started) -> None:
    global _started
    _started = started
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_marked(task: Task) -> Outcome:
    _started[task.index] = 1
    return run_task(task)


def run_local(tasks: Sequence[Task], workers: int) -> Iterator[Outcome]:
    """Outcomes as runs finish (in completion order)."""
    method = "fork" if sys.platform.startswith("linux") else "spawn"
    ctx = multiprocessing.get_context(method)
    started = ctx.Array("b", max((t.index for t in tasks), default=0) + 1, lock=False)
    todo = sorted(tasks, key=lambda t: t.index)
    suspects: list[Task] = []
    while todo or suspects:
        alone = bool(suspects)
        batch = suspects[:1] if alone else todo
        if alone:
            suspects = suspects[1:]
        else:
            todo = []
        for t in batch:
            started[t.index] = 0
        pool = ProcessPoolExecutor(max_workers=1 if alone else max(1, min(workers, len(batch))),
                                   mp_context=ctx, initializer=_init_worker,
                                   initargs=(started,))
        futures = {pool.submit(_run_marked, t): t for t in batch}
        try:
            pending = set(futures)
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in sorted(done, key=lambda f: futures[f].index):
                    task = futures[fut]
                    try:
                        yield fut.result()
                    except BrokenProcessPool:
                        if alone:
                            yield Outcome(task.index, status="died", error=DIED)
                        elif started[task.index]:
                            suspects.append(task)
                        else:
                            todo.append(task)
                    except Exception as exc:  # noqa: BLE001 - e.g. an unpicklable result
                        yield Outcome(task.index, status="error",
                                      error=f"{type(exc).__name__}: {exc}")
        except BaseException:                  # Ctrl-C: do not wait for the running runs
            for proc in list((getattr(pool, "_processes", None) or {}).values()):
                proc.terminate()
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
        todo.sort(key=lambda t: t.index)
        suspects.sort(key=lambda t: t.index)
