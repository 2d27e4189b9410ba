"""The Dask executor: runs on an existing ``dask.distributed`` cluster, or a LocalCluster.

dask is imported only here, and only when ``--scheduler`` is given. The diagram's files
travel as one :class:`~.worker.Bundle`, scattered once to every worker; each worker writes
it once and keeps it (and the FMUs it unpacks) for its later runs. Traces come back as bytes
and are written by the client.
"""
from __future__ import annotations

import logging
from typing import Iterator, Sequence

from cosim.errors import InputError

from .worker import Bundle, Outcome, Task, run_task

CONNECT_TIMEOUT_S = 3


class DaskSession:
    """A client (and its LocalCluster for ``local``); use as a context manager."""

    def __init__(self, address: str, workers: int):
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise InputError("--scheduler needs dask: pip install 'wmr-cosim[dask]'") from None
        self.cluster = None
        if address == "local":
            self.cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                        dashboard_address=None, silence_logs=logging.ERROR)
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

    def run(self, tasks: Sequence[Task], bundle: Bundle) -> Iterator[Outcome]:
        from distributed import as_completed
        shared = self.client.scatter(bundle, broadcast=True)
        futures = {self.client.submit(run_task, t, shared, pure=False, retries=0,
                                      key=f"cosim-sweep-{bundle.digest}-{t.index}"): t
                   for t in tasks}
        try:
            for fut in as_completed(list(futures)):
                task = futures[fut]
                exc = fut.exception()
                if exc is None:
                    yield fut.result()
                else:
                    died = type(exc).__name__ == "KilledWorker"
                    yield Outcome(task.index, status="died" if died else "error",
                                  error="the worker process died during the run"
                                  if died else f"{type(exc).__name__}: {exc}")
        finally:
            self.client.cancel(list(futures))
