"""Independent work through Dask: sweep directions, parameter sets and HBM runs as tasks.

The default is a local cluster of worker *processes* (one thread each): the FMU's Python model
runs in its host interpreter, so threads would only queue on the GIL. ``scheduler`` connects to
an existing cluster instead (``tcp://HOST:PORT``), checked first (``harness.cluster.check``);
the FMU is shipped to its workers and the client writes every file (``harness.cluster.remote_tasks``),
so those workers need only the package.
Each task is a pure function of its arguments, so serial and Dask runs give identical results.
"""

from __future__ import annotations

import logging
import signal
import threading
from collections.abc import Callable, Iterable
from contextlib import contextmanager
from typing import Any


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


def run_tasks(
    tasks: Iterable[tuple[Callable[..., Any], tuple, dict]],
    client=None,
    on_done: Callable[[int, Any], None] | None = None,
) -> list[Any]:
    """Run (function, args, kwargs) tasks serially (client None) or on the Dask client; results
    in task order. ``on_done(index, result)`` is called as each finishes."""
    tasks = list(tasks)
    if client is None:
        out = []
        for i, (fn, args, kwargs) in enumerate(tasks):
            out.append(fn(*args, **kwargs))
            if on_done:
                on_done(i, out[-1])
        return out
    from dask.distributed import as_completed

    from harness.cluster.remote_tasks import is_remote, run_remote_tasks

    if is_remote(client):  # its workers see none of this machine's files
        return run_remote_tasks(tasks, client, on_done)
    futures = [client.submit(fn, *args, pure=False, **kwargs) for fn, args, kwargs in tasks]
    index = {f.key: i for i, f in enumerate(futures)}
    results: list[Any] = [None] * len(futures)
    for fut in as_completed(futures):
        i = index[fut.key]
        results[i] = fut.result()
        if on_done:
            on_done(i, results[i])
    return results


def run_tasks_with_progress(
    tasks: Iterable[tuple[Callable[..., Any], tuple, dict]], client, label: str
) -> list[Any]:
    """run_tasks with a progress bar counting finished tasks."""
    from harness.progress import Progress

    tasks = list(tasks)
    bar = Progress(len(tasks), label)
    done = [0]

    def on_done(i: int, result: Any) -> None:
        done[0] += 1
        bar.update(done[0])

    results = run_tasks(tasks, client, on_done)
    bar.close()
    return results


__all__ = ["dask_client", "run_tasks", "run_tasks_with_progress"]
