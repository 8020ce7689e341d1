"""Dask clusters for independent work: a local cluster of worker processes, or an existing one.

The default is a local cluster of worker *processes* (one thread each): the FMU's Python model
runs in its host interpreter, so threads would only queue on the GIL. ``scheduler`` connects to
an existing cluster instead (``tcp://HOST:PORT``), checked first (``harness.cluster.check``);
the FMU is shipped to its workers and the client writes every file (``harness.sweeps.tasks``),
so those workers need only the package.
Each task is a pure function of its arguments, so serial and Dask runs give identical results.
"""

from __future__ import annotations

import logging
import signal
import threading
from contextlib import contextmanager


@contextmanager
def dask_client(scheduler: str | None = None, workers: int = 2):
    """A Dask client: a fresh local process cluster, or one connected to ``scheduler`` (raises
    ClusterError within seconds when that cluster cannot serve)."""
    from dask.distributed import Client, LocalCluster

    if scheduler:
        from harness.cluster.check import connect

        client = connect(scheduler)
        try:
            yield client
        finally:
            client.close()
        return
    with _workers_ignore_ctrl_c():
        # the workers' own logs (tasks cancelled when a run is stopped, a heartbeat that finds
        # the scheduler gone at Ctrl-C) are not the user's business: a task's error reaches the
        # client through its future, with its traceback
        cluster = LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=":0",  # any free port: no clash
            silence_logs=logging.CRITICAL,
        )
    client = Client(cluster)
    try:
        yield client
    except KeyboardInterrupt:
        # the user stopped the run: the teardown of the cluster has nothing to tell them
        logging.getLogger("distributed").setLevel(logging.CRITICAL + 1)
        raise
    finally:
        client.close()
        cluster.close()


@contextmanager
def _workers_ignore_ctrl_c():
    """Start worker processes with SIGINT ignored (they inherit it): Ctrl-C reaches the whole
    process group, and only this process should answer it, with one line."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def is_remote(client) -> bool:
    """A client without a cluster object of its own: connected to a scheduler by address."""
    return client is not None and getattr(client, "cluster", None) is None


__all__ = ["dask_client", "is_remote"]
