"""Serial and Dask (two local worker processes on loopback) give identical sweep results, with one
task per direction and with one task per point (the client writing the files)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from harness.cluster.local import dask_client
from harness.sweeps.steady import SteadyOptions
from harness.sweeps.sweep import SweepOptions, fmu_model, run_direction
from harness.sweeps.tasks import run_tasks

from ..support import jump_design

OPTIONS = SweepOptions(
    omega_min=0.30, omega_max=0.36, step=0.02, meshes=("s2b[1]",), steady=SteadyOptions(max_periods=60)
)


@pytest.mark.slow  # the compare on a real cluster (test_cluster_no_shared_files) equals its serial run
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


@pytest.mark.parametrize("mode", ["stepped", pytest.param("independent", marks=pytest.mark.slow)])
def test_point_tasks_equal_the_serial_sweep(mode, tmp_path):
    """Two designs: with one worker, the stepped sweep's four chains run two at a time."""
    from harness.sweeps.point_stream import DirectionJob, run_directions
    from harness.sweeps.sweep import load_sweep

    options = dataclasses.replace(OPTIONS, mode=mode)
    designs = {"a": jump_design(), "b": dataclasses.replace(jump_design(), damping_ratio=0.08)}
    models = {k: fmu_model(d) for k, d in designs.items()}

    def jobs(folder: str) -> list[DirectionJob]:
        return [
            DirectionJob(m, options, d, str(tmp_path / folder / k))
            for k, m in models.items()
            for d in options.directions
        ]

    serial = run_directions(jobs("s"))
    with dask_client(workers=1) as client:
        dask = run_directions(jobs("d"), client)
    elapsed = 10
    assert len(dask) == 2 * len(options.directions)
    for s, d in zip(serial, dask):
        a, b = np.array(s["rows"]), np.array(d["rows"])
        assert a.shape == b.shape == (4, b.shape[1])
        assert np.array_equal(np.delete(a, elapsed, axis=1), np.delete(b, elapsed, axis=1))
        assert s["model_hash"] == d["model_hash"]
    n = len(options.directions)
    first, second = (np.delete(np.array(serial[i]["rows"]), elapsed, axis=1) for i in (0, n))
    assert not np.array_equal(first, second)  # two designs, two responses
    for k in models:  # the client wrote every point once
        on_disk = load_sweep(tmp_path / "d" / k, options)
        for d in options.directions:
            assert list(on_disk[d]["index"]) == [0, 1, 2, 3]
