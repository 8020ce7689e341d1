"""The main job on a Dask cluster whose workers share no folder with the client: the client's
build folder (where its FMU is) and the output folder are empty tmpfs mounts for the workers.
The FMU reaches them only through the worker plugin and every row comes back to the client,
which writes it: the results equal the serial run's."""

from __future__ import annotations

import csv
import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from gearset_fmu.interface import fmu_start_values
from harness.cli import main
from harness.cluster.fmu_cache import sha256_of, worker_cache_dir
from harness.cluster.processes import DaskProcesses, can_hide_folders
from harness.comparison.studies import study
from harness.fmi.fmu_runner import build_dir, ensure_fmu
from harness.fmi.native import native_fmu
from harness.sweeps.sweep import fmu_model, time_history
from harness.sweeps.tasks import run_tasks

COMPARE = "compare --study showcase --omega-step 0.7 --hbm-points 20".split()
#: wall time differs by nature; every other column must match exactly
VARYING = ("elapsed_s",)


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as f:
        return [{k: v for k, v in row.items() if k not in VARYING} for row in csv.DictReader(f)]


def _metrics(folder: Path) -> dict:
    m = json.loads((folder / "showcase" / "metrics.json").read_text())
    return {k: v for k, v in m.items() if "elapsed" not in k and "time" not in k}


@pytest.mark.skipif(not can_hide_folders(), reason="needs mount namespaces (unshare) to hide folders")
def test_compare_on_workers_without_the_clients_files_equals_the_serial_run(tmp_path):
    fmu = ensure_fmu()
    out = tmp_path / "remote"
    out.mkdir()
    marker = out / ".client-only"
    marker.write_text("the workers cannot see this file\n")
    hidden = (build_dir(), out)
    # the workers' cache starts with this machine's compiled kernels (no compile wait) but
    # without any FMU file: those only the plugin brings
    cache = tmp_path / "worker-cache"
    for folder in worker_cache_dir().glob("?" * 16):
        shutil.copytree(folder, cache / folder.name)
    env = {"RAVIGNEAUX_FMU_CACHE": str(cache)}
    with DaskProcesses(tmp_path / "cluster", workers=2, hidden=hidden, worker_env=env) as procs:
        procs.wait_for_workers(2)
        from dask.distributed import Client

        with Client(procs.address, timeout=30) as client:  # the workers really cannot see them
            seen = client.run(lambda paths: [os.path.exists(p) for p in paths], [str(fmu), str(marker)])
        assert all(flags == [False, False] for flags in seen.values()), seen
        assert main([*COMPARE, "--scheduler", procs.address, "--out", str(out)]) == 0
        # the native FMU (built per design under the hidden build folder) is shipped the same way
        native_out = tmp_path / "remote-native"
        remote_native = [*COMPARE, "--fmu", "native", "--scheduler", procs.address, "--out", str(native_out)]
        assert main(remote_native) == 0
        # any other task that takes an FMU model (figures' time histories) gets the shipped FMU
        model = fmu_model(study("showcase").design())
        task = (time_history, (model, 0.9), {"settle_periods": 10, "keep_periods": 2})
        with Client(procs.address, timeout=30) as client:
            remote_history = run_tasks([task], client)[0]
    assert all(np.array_equal(a, b) for a, b in zip(remote_history, time_history(*task[1], **task[2])))
    assert main([*COMPARE, "--serial", "--out", str(tmp_path / "serial")]) == 0
    native = native_fmu(fmu_start_values(study("showcase").design()))
    shipped = {p.parent.name for p in cache.glob("*/RavigneauxGearset.fmu")}
    assert shipped == {sha256_of(fmu.read_bytes()), sha256_of(native.read_bytes())}
    for name in ("sweep_up.csv", "sweep_down.csv", "hbm_branches.csv", "hbm_projections.csv"):
        serial = _rows(tmp_path / "serial" / "showcase" / name)
        assert serial and _rows(out / "showcase" / name) == serial, name
        assert _rows(native_out / "showcase" / name) == serial, name
    assert _metrics(out) == _metrics(tmp_path / "serial") == _metrics(native_out)
