"""Tasks (function, args, kwargs) run serially or on Dask, in task order.

On a remote Dask cluster, whose workers share no files with the client, two things a task may
take for granted on one machine do not hold: that the FMU file the client built is readable, and
that a file written by the task reaches the client. So before any task runs there, every FMU
model among its arguments is replaced by one whose FMU is shipped to the workers
(``point_stream.worker_models``), and a sweep direction that writes files (``run_direction``
with ``out``) runs as a chain of point tasks whose rows the client writes (``point_stream``).
The results are the same as on one machine. Each task is a pure function of its arguments, so
serial and Dask runs give identical results.
"""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Callable, Iterable
from typing import Any

from harness.cluster.local import is_remote
from harness.sweeps.direction import run_direction
from harness.sweeps.model import FmuModel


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
    if is_remote(client):  # its workers see none of this machine's files
        return run_remote_tasks(tasks, client, on_done)
    futures = [client.submit(fn, *args, pure=False, **kwargs) for fn, args, kwargs in tasks]
    results: list[Any] = [None] * len(futures)
    _gather(futures, {f.key: i for i, f in enumerate(futures)}, results, on_done)
    return results


def _gather(
    futures: list, index: dict, results: list[Any], on_done: Callable[[int, Any], None] | None
) -> None:
    """Each future's result into ``results[index[key]]`` as it finishes."""
    from dask.distributed import as_completed

    for future in as_completed(futures):
        i = index[future.key]
        results[i] = future.result()
        if on_done:
            on_done(i, results[i])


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


def _shipped_arguments(client, values: list[Any], cache: dict[str, Any]) -> list[Any]:
    from harness.sweeps.point_stream import worker_models

    out = []
    for value in values:
        if isinstance(value, FmuModel) and not value.fmu_sha256:
            if value.fmu not in cache:
                cache[value.fmu] = worker_models(client, [value])[0].fmu_sha256
            value = dataclasses.replace(value, fmu="", unzip_dir="", fmu_sha256=cache[value.fmu])
        out.append(value)
    return out


def run_remote_tasks(
    tasks: list[tuple[Callable[..., Any], tuple, dict]],
    client,
    on_done: Callable[[int, Any], None] | None = None,
) -> list[Any]:
    """run_tasks on a remote cluster (see the module's docstring)."""
    from harness.sweeps.point_stream import DirectionJob, run_directions

    signature = inspect.signature(run_direction)
    directions: dict[bool, list[tuple[int, DirectionJob]]] = {False: [], True: []}
    futures, index, cache = [], {}, {}
    for i, (fn, args, kwargs) in enumerate(tasks):
        if fn is run_direction:
            bound = signature.bind(*args, **kwargs)
            bound.apply_defaults()
            a = bound.arguments
            if a["out"] is not None and a["on_point"] is None:
                job = DirectionJob(a["model"], a["options"], a["direction"], str(a["out"]))
                directions[bool(a["resume"])].append((i, job))
                continue
        shipped_args = _shipped_arguments(client, list(args), cache)
        shipped_kwargs = dict(zip(kwargs, _shipped_arguments(client, list(kwargs.values()), cache)))
        future = client.submit(fn, *shipped_args, pure=False, **shipped_kwargs)
        futures.append(future)
        index[future.key] = i
    results: list[Any] = [None] * len(tasks)
    for resume, group in directions.items():  # the other tasks run meanwhile
        if group:
            for (i, _), result in zip(group, run_directions([j for _, j in group], client, resume)):
                results[i] = result
                if on_done:
                    on_done(i, result)
    _gather(futures, index, results, on_done)
    return results


__all__ = ["run_remote_tasks", "run_tasks", "run_tasks_with_progress"]
