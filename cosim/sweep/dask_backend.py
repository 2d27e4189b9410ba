"""The Dask executor: runs on an existing ``dask.distributed`` cluster, or a LocalCluster.

dask is imported only here, and only when ``--scheduler`` is given. Each diagram's files
travel as one :class:`~.worker.Bundle`, a task of the graph that each worker fetches once;
each worker writes it once and keeps it (and the FMUs it unpacks) for its later runs.
Traces come back as bytes and are written by the client.
"""
from __future__ import annotations

import logging
from typing import Iterator, Mapping, Sequence

from cosim.errors import InputError

from .local import DIED
from .worker import Bundle, Outcome, Task, run_task

CONNECT_TIMEOUT_S = 3
SATURATION = "distributed.scheduler.worker-saturation"
"""1.0 for a LocalCluster: a worker holds only the run it runs, so a worker killed by a run
costs no other run a retry (Dask's default 1.1 sends two runs to a one-thread worker)."""


class DaskSession:
    """A client (and its LocalCluster for ``local``); use as a context manager."""

    def __init__(self, address: str, workers: int):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise InputError("--scheduler needs dask: pip install 'wmr-cosim[dask]'") from None
        self.cluster = None
        if address == "local":
            import dask
            with dask.config.set({SATURATION: 1.0}):
                self.cluster = LocalCluster(n_workers=workers, threads_per_worker=1,
                                            processes=True, dashboard_address=None,
                                            silence_logs=logging.ERROR)
            self.client = Client(self.cluster)
            return
        if "://" not in address and ":" not in address:
            raise InputError(f"--scheduler {address!r}: expected tcp://HOST:PORT or local")
        logging.getLogger("distributed").setLevel(logging.CRITICAL)
        try:
            self.client = Client(address, timeout=f"{CONNECT_TIMEOUT_S}s")
        except Exception as exc:  # noqa: BLE001 - OSError, TimeoutError, ValueError
            why = " ".join(str(exc).split()) or type(exc).__name__
            raise InputError(f"cannot reach the Dask scheduler at {address} within "
                             f"{CONNECT_TIMEOUT_S} s ({why[:200]}); start one with "
                             "`dask scheduler` and workers with `dask worker ADDRESS`") from None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    def run(self, tasks: Sequence[Task], bundles: Mapping[str, Bundle]) -> Iterator[Outcome]:
        """Outcomes as runs finish; ``bundles``: each task's diagram path -> its Bundle.

        A bundle is a task of the graph (not scattered data): when the workers holding it
        die, the scheduler makes it again on a live one instead of forgetting the runs."""
        from distributed import as_completed
        shared = {d: self.client.submit(_bundle, b, key=f"cosim-bundle-{b.digest}",
                                        pure=False) for d, b in bundles.items()}
        futures = {self.client.submit(run_task, t, shared[t.diagram], pure=False, retries=0,
                                      key=f"cosim-sweep-{bundles[t.diagram].digest}-"
                                          f"{t.index}"): t for t in tasks}
        try:
            for fut in as_completed(list(futures)):
                task = futures[fut]
                if fut.cancelled():
                    yield Outcome(task.index, status="error",
                                  error="cancelled by the Dask scheduler")
                    continue
                exc = fut.exception()
                if exc is None:
                    yield fut.result()
                else:
                    died = type(exc).__name__ == "KilledWorker"   # after Dask's retries
                    yield Outcome(task.index, status="died" if died else "error",
                                  error=DIED if died else f"{type(exc).__name__}: {exc}")
        finally:
            self.client.cancel(list(futures) + list(shared.values()))


def _bundle(bundle: Bundle) -> Bundle:
    return bundle
