"""Benchmark of sweeps on a separately started Dask cluster (a ``dask scheduler`` process and
``dask worker`` processes with their own HOME, as in ``harness.cluster.processes``): points per
second of the main job's curve (``bench_sweep``'s case, up and down, files written by the
client) with 1 and then 2 worker processes in the same run, and the per-task overheads:

- FMU transfer and extraction: the plugin registration (bytes to the worker, written and
  extracted there) as the client waits for it, and the worker's own part of it;
- first task: one point on a worker with an empty cache (numba compiles the kernel and caches
  it next to the extracted FMU), then again after a worker restart (the cache is loaded);
- per point: client wall time times the workers minus the FMU stepping the rows report
  (instance set-up or state restore, checkpoint, scheduling, result transfer, the client's file
  writes, and any time a worker waits), the size of one point's result, and how many points
  continued in the chain's kept instance or needed a new one (restored from the shipped state).

The machine's load average is reported with each run: other processes on the 2 cores change
the 2-worker figure most; the workers' CPU time per point does not depend on them.
"""

from __future__ import annotations

import os
import pickle
import tempfile
import time
from pathlib import Path
from typing import Any


def _extract_seconds() -> dict[str, float]:
    from harness.cluster import fmu_cache

    return dict(fmu_cache.EXTRACT_SECONDS)


def _starts() -> dict[str, int]:
    from harness.sweeps.point_tasks import STARTS

    return dict(STARTS)


def _sum_starts(client) -> dict[str, int]:
    out: dict[str, int] = {}
    for counts in client.run(_starts).values():
        for k, v in counts.items():
            out[k] = out.get(k, 0) + v
    return out


def _first_point(client, model, options, chain: str, worker: str | None = None) -> dict[str, Any]:
    from harness.sweeps.point_tasks import run_point

    t0 = time.perf_counter()
    result = client.submit(
        run_point,
        model,
        options,
        "up",
        0,
        None,
        chain,
        pure=False,
        workers=None if worker is None else [worker],
    ).result()
    wall = time.perf_counter() - t0
    elapsed = result["row"][10]  # elapsed_s: the FMU stepping of the point
    return {
        "wall_s": round(wall, 3),
        "instance_setup_s": round(result["setup_s"], 3),
        "stepping_s": round(elapsed, 3),
        "result_bytes": len(pickle.dumps(result)),
    }


def _timed_sweep(client, model, options, out: Path) -> dict[str, Any]:
    from harness.sweeps.point_stream import DirectionJob, run_directions

    jobs = [DirectionJob(model, options, d, str(out)) for d in options.directions]
    before, cpu0 = _sum_starts(client), sum(client.run(time.process_time).values())
    t0 = time.perf_counter()
    results = run_directions(jobs, client)
    seconds = time.perf_counter() - t0
    cpu = sum(client.run(time.process_time).values()) - cpu0
    starts = {k: v - before.get(k, 0) for k, v in _sum_starts(client).items()}
    points = sum(len(r["rows"]) for r in results)
    stepping = sum(row[10] for r in results for row in r["rows"])
    workers = len(client.scheduler_info()["workers"])
    return {
        "workers": workers,
        "points": points,
        "seconds": round(seconds, 3),
        "points_per_second": round(points / seconds, 3),
        # wall time per point times the workers, minus the stepping: what a point costs besides
        "overhead_per_point_s": round((seconds * workers - stepping) / points, 4),
        # CPU time the workers spent per point: what 2 cores could do unloaded
        "worker_cpu_per_point_s": round(cpu / points, 4),
        "points_started": starts,
        "load_average_1min": round(os.getloadavg()[0], 2),
    }


def _best(client, model, options, out: Path, repeats: int) -> dict[str, Any]:
    """The fastest of ``repeats`` timed sweeps (other processes on the machine only slow a run
    down), with every run's points per second."""
    runs = [_timed_sweep(client, model, options, out / str(i)) for i in range(repeats)]
    best = max(runs, key=lambda r: r["points_per_second"])
    return best | {"points_per_second_of_each_run": [r["points_per_second"] for r in runs]}


def run_cluster_benchmark(repeats: int = 2) -> dict[str, Any]:
    """Points per second with 1 and 2 worker processes of a separately started cluster (best of
    ``repeats`` runs each), and the overheads (see the module docstring)."""
    from harness.bench.sweep import STEP, sweep_case
    from harness.cluster.check import connect
    from harness.cluster.fmu_shipping import ship_fmu
    from harness.cluster.processes import DaskProcesses
    from harness.sweeps.point_stream import worker_models

    model, options = sweep_case()
    with tempfile.TemporaryDirectory(prefix="ravigneaux-bench-cluster-") as tmp:
        t0 = time.perf_counter()
        with DaskProcesses(Path(tmp) / "cluster", workers=1) as procs:
            procs.wait_for_workers(1)
            startup = time.perf_counter() - t0
            client = connect(procs.address)
            try:
                t1 = time.perf_counter()
                ship_fmu(client, model.fmu)
                transfer = time.perf_counter() - t1
                extract = sum(next(iter(client.run(_extract_seconds).values())).values())
                shipped = worker_models(client, [model])[0]
                cold = _first_point(client, shipped, options, "cold")
                client.restart()  # new worker process, same HOME: the compiled kernel is cached
                warm = _first_point(client, shipped, options, "warm")
                one = _best(client, model, options, Path(tmp) / "one", repeats)
                procs.add_worker()
                client.wait_for_workers(2, timeout=60)
                # the new worker installs the FMU and compiles on its first point: not timed
                for address in client.scheduler_info()["workers"]:
                    _first_point(client, shipped, options, f"warmup-{address}", address)
                two = _best(client, model, options, Path(tmp) / "two", repeats)
            finally:
                client.close()
    return {
        "case": {
            "omega_step": STEP,
            "directions": list(options.directions),
            "note": "main job's curve (bench_sweep), one point per task, client writes the files",
        },
        "cluster_startup_s": round(startup, 3),
        "fmu_bytes": Path(model.fmu).stat().st_size,
        "fmu_transfer_and_extraction_s": round(transfer, 3),
        "fmu_extraction_on_worker_s": round(extract, 3),
        "first_task_empty_cache": cold,
        "first_task_cached_kernel": warm,
        "one_worker": one,
        "two_workers": two,
        "scaling_2_over_1": round(two["points_per_second"] / one["points_per_second"], 3),
    }


__all__ = ["run_cluster_benchmark"]
