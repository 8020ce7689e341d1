"""Benchmark of the main job's curve: the stepped-sine FMU sweep (up and down) of the reference set
(b = 2, C_k = 0.25, e_m = 0.4, e_a = 2) over Omega 0.1 .. 2.0, serially and with 2 Dask worker
processes, against the HBM (describing functions) for the same curve.

The Omega step is 0.05 (39 points per direction; the main job uses 0.02) to keep the benchmark
at about a minute; points per second do not depend on the step beyond the warm start (a finer
step settles a little faster per point). The Dask time excludes the cluster start-up, which is
reported on its own.
"""

from __future__ import annotations

import time
from typing import Any

from .bench_hbm import CASE

#: The Omega step of the benchmark sweep (coarser than the main job's 0.02).
STEP = 0.05


def _setup():
    from gearset.presets import preset, with_dimensionless

    from .sweep import SweepOptions, fmu_model

    design = with_dimensionless(preset(CASE["preset"]), backlash=CASE["backlash"],
                                stiffness_ratio=CASE["stiffness_ratio"], te_mean=CASE["te_mean"],
                                te_amplitude=CASE["te_amplitude"])  # fmt: skip
    options = SweepOptions(omega_min=CASE["omega_min"], omega_max=CASE["omega_max"], step=STEP)
    return fmu_model(design), options


def _rate(points: int, seconds: float) -> dict[str, Any]:
    return {"points": points, "seconds": round(seconds, 3), "points_per_second": round(points / seconds, 3)}


def time_serial(model, options) -> dict[str, Any]:
    """Up then down in this process (what ``--serial`` does)."""
    from .sweep import run_sweep

    t0 = time.perf_counter()
    result = run_sweep(model, options)
    seconds = time.perf_counter() - t0
    return _rate(sum(len(r) for r in result["directions"].values()), seconds)


def time_dask(model, options, workers: int = 2) -> dict[str, Any]:
    """Up and down as two tasks on a local cluster of ``workers`` processes."""
    from .distributed import dask_client, run_tasks
    from .sweep import run_direction

    t0 = time.perf_counter()
    with dask_client(None, workers) as client:
        startup = time.perf_counter() - t0
        t1 = time.perf_counter()
        results = run_tasks([(run_direction, (model, options, d), {}) for d in options.directions], client)
        seconds = time.perf_counter() - t1
    return _rate(sum(len(r["rows"]) for r in results), seconds) | {
        "workers": workers,
        "cluster_startup_s": round(startup, 3),
    }


def run_sweep_benchmark() -> dict:
    """Points per second of the main job's sweep, serial and on 2 Dask workers, and the HBM
    (describing functions, whole range, no stability) for the same curve."""
    from .bench_hbm import time_describing_function

    model, options = _setup()
    serial = time_serial(model, options)
    dask = time_dask(model, options)
    hbm = time_describing_function()
    return {
        "case": CASE | {"omega_step": STEP, "directions": list(options.directions)},
        "serial": serial,
        "dask_2_workers": dask,
        "dask_speedup": round(serial["seconds"] / dask["seconds"], 3),
        "hbm_df": {k: hbm[k] for k in ("method", "seconds", "points", "folds", "omega_reached", "status")},
        "sweep_serial_over_hbm_time": round(serial["seconds"] / max(hbm["seconds"], 1e-9), 2),
    }


__all__ = ["STEP", "run_sweep_benchmark", "time_dask", "time_serial"]
