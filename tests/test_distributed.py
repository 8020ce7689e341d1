"""Serial and Dask (two local worker processes on loopback) give identical sweep results."""

from __future__ import annotations

import numpy as np

from harness.distributed import dask_client, run_tasks
from harness.steady import SteadyOptions
from harness.sweep import SweepOptions, fmu_model, run_direction

from .test_sweep import jump_design

OPTIONS = SweepOptions(omega_min=0.30, omega_max=0.36, step=0.02, meshes=("s2b[1]",),
                       steady=SteadyOptions(max_periods=60))  # fmt: skip


def test_serial_and_dask_are_identical():
    model = fmu_model(jump_design())
    tasks = [(run_direction, (model, OPTIONS, d), {}) for d in OPTIONS.directions]
    serial = run_tasks(tasks)
    with dask_client(workers=2) as client:
        dask = run_tasks(tasks, client)
    elapsed = 10  # per-point wall time column differs by nature; everything else must match
    for s, d in zip(serial, dask):
        a, b = np.array(s["rows"]), np.array(d["rows"])
        assert a.shape == b.shape == (4, b.shape[1])
        assert np.array_equal(np.delete(a, elapsed, axis=1), np.delete(b, elapsed, axis=1))
        assert s["model_hash"] == d["model_hash"]
