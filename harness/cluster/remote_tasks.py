"""Tasks on a remote Dask cluster, whose workers share no files with the client.

Two things a task may take for granted on one machine do not hold there: that the FMU file the
client built is readable, and that a file written by the task reaches the client. So before any
task runs, every FMU model among its arguments is replaced by one whose FMU is shipped to the
workers (``harness.sweeps.point_stream.worker_models``), and a sweep direction that writes files
(``run_direction`` with ``out``) runs as a chain of point tasks whose rows the client writes
(``harness.sweeps.point_stream``). The results are the same as on one machine, in task order.
"""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Callable
from typing import Any


def is_remote(client) -> bool:
    """A client without a cluster object of its own: connected to a scheduler by address."""
    return client is not None and getattr(client, "cluster", None) is None


def _shipped_arguments(client, values: list[Any], cache: dict[str, Any]) -> list[Any]:
    from harness.sweeps.point_stream import worker_models
    from harness.sweeps.sweep import FmuModel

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
    from dask.distributed import as_completed

    from harness.sweeps.point_stream import DirectionJob, run_directions
    from harness.sweeps.sweep import run_direction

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
    for future in as_completed(futures):
        i = index[future.key]
        results[i] = future.result()
        if on_done:
            on_done(i, results[i])
    return results


__all__ = ["is_remote", "run_remote_tasks"]
