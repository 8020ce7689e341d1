"""Sweeps and grids on a Dask cluster started as a user starts one (``dask scheduler`` and two
``dask worker`` processes, each with its own folder and HOME): the FMU is shipped to the
workers, the client writes every file, and the results equal the serial run's row for row.
A cluster that cannot serve gives one ``error:`` line and exit code 2."""

from __future__ import annotations

import csv
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from harness.cli import main
from harness.cluster.processes import DaskProcesses

from ..support import SMALL_GRID

ROOT = Path(__file__).resolve().parents[2]
GRID = SMALL_GRID
SWEEP = (
    "sweep --ea 0.8 --ck 0 --set input_torque=1500 --omega-min 0.30 --omega-max 0.36 --mesh "
    "s2b[1] --max-periods 60"
).split()
#: wall time per point differs by nature; every other column must match exactly
VARYING = ("elapsed_s",)


def read_rows(path: Path) -> list[dict[str, str]]:
    with path.open() as f:
        return [{k: v for k, v in row.items() if k not in VARYING} for row in csv.DictReader(f)]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    with DaskProcesses(tmp_path_factory.mktemp("cluster"), workers=2) as procs:
        procs.wait_for_workers(2)
        yield procs


@pytest.fixture(scope="module")
def serial_grid(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial") / "grid"
    assert main([*GRID, "--serial", "--out", str(out)]) == 0
    return out


@pytest.mark.slow  # 25 s; the compare on workers without the client's files covers the cluster path
def test_grid_on_the_cluster_equals_the_serial_run(cluster, serial_grid, tmp_path):
    out = tmp_path / "grid"
    assert main([*GRID, "--scheduler", cluster.address, "--out", str(out)]) == 0
    serial, remote = read_rows(serial_grid / "grid.csv"), read_rows(out / "grid.csv")
    assert len(serial) == 12  # 2 combinations x 3 Omega x 2 directions
    assert remote == serial
    # the client wrote the raw files; each worker ran the FMU from its own cache in its HOME
    for combo in ("b1_ck0.25", "b2_ck0.25"):
        for d in ("up", "down"):
            assert read_rows(out / "data" / combo / f"sweep_{d}.csv") == read_rows(
                serial_grid / "data" / combo / f"sweep_{d}.csv"
            )
    for home in cluster.homes():
        shipped = list((home / ".cache" / "ravigneaux-fmu").glob("*/RavigneauxGearset.fmu"))
        assert len(shipped) == 1, home


@pytest.mark.slow  # the compare on workers without the client's files covers the same plugin path
def test_sweep_on_the_cluster_equals_the_serial_run(cluster, tmp_path):
    assert main([*SWEEP, "--serial", "--out", str(tmp_path / "serial")]) == 0
    assert main([*SWEEP, "--scheduler", cluster.address, "--out", str(tmp_path / "remote")]) == 0
    for d in ("up", "down"):
        serial = read_rows(tmp_path / "serial" / f"sweep_{d}.csv")
        assert len(serial) == 4
        assert read_rows(tmp_path / "remote" / f"sweep_{d}.csv") == serial


def _cli(*args: str) -> subprocess.CompletedProcess:
    # a generous timeout only guards against a hang; the cluster checks give up within seconds
    return subprocess.run(
        [sys.executable, "-m", "harness", *args], cwd=ROOT, capture_output=True, text=True, timeout=120
    )


def _one_error_line(proc: subprocess.CompletedProcess, message: str) -> None:
    assert proc.returncode == 2, proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:"), proc.stderr
    assert message in lines[0], lines[0]


@pytest.mark.parametrize("command", [GRID, SWEEP])
def test_unreachable_scheduler_is_one_error_line(command, tmp_path):
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = _cli(*command, "--scheduler", f"tcp://127.0.0.1:{port}", "--out", str(tmp_path))
    _one_error_line(proc, f"cannot reach the Dask scheduler at tcp://127.0.0.1:{port}")


def bare_python(folder: Path, extra_path: Path | None = None) -> str:
    """An interpreter that sees this environment's libraries (Dask, numpy, ...) but not the
    project's editable install (``pip install -e``, as ``.ci/run`` does), whose path hook is only
    read from a real site directory. ``extra_path`` is put in front (another copy of the package)."""
    import site

    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(folder)], check=True)
    lib = next((folder / "lib").glob("python3*")) / "site-packages"
    paths = [str(extra_path)] if extra_path else []
    (lib / "project_libraries.pth").write_text("\n".join([*paths, *site.getsitepackages()]) + "\n")
    return str(folder / "bin" / "python")


def test_worker_without_the_package_is_one_error_line(tmp_path):
    python = bare_python(tmp_path / "venv")
    check = subprocess.run([python, "-c", "import harness"], capture_output=True, text=True, cwd=tmp_path)
    assert "No module named 'harness'" in check.stderr  # the worker really lacks the package
    with DaskProcesses(tmp_path / "cluster", workers=1, python=python) as procs:
        procs.wait_for_workers(1)
        proc = _cli(*GRID, "--scheduler", procs.address, "--out", str(tmp_path / "out"))
    _one_error_line(proc, "cannot run the harness")
    assert "No module named 'harness'" in proc.stderr


def other_sources_python(tmp_path: Path) -> str:
    """An interpreter that runs a copy of the package with one local edit in the harness."""
    import shutil

    copy = tmp_path / "other"
    for package in ("harness", "fmu_src/gearset", "fmu_src/gearset_fmu"):
        shutil.copytree(
            ROOT / package, copy / Path(package).name, ignore=shutil.ignore_patterns("__pycache__")
        )
    steady = copy / "harness" / "sweeps" / "steady.py"
    steady.write_text(steady.read_text() + "\n# a local edit on the worker\n")
    return bare_python(tmp_path / "venv", extra_path=copy)


def test_worker_with_other_package_sources_is_one_error_line(tmp_path):
    with DaskProcesses(tmp_path / "cluster", workers=1, python=other_sources_python(tmp_path)) as procs:
        procs.wait_for_workers(1)
        proc = _cli(*GRID, "--scheduler", procs.address, "--out", str(tmp_path / "out"))
    _one_error_line(proc, "differs from the client: harness sources")


@pytest.mark.parametrize("kind", ["other sources", "no package"])
def test_a_worker_that_joins_after_the_check_is_refused(kind, tmp_path):
    from dask.distributed import Client

    from harness.cluster.check import ClusterError
    from harness.sweeps.point_stream import DirectionJob, run_directions
    from harness.sweeps.sweep import SweepOptions, fmu_model

    from ..support import jump_design

    if kind == "other sources":
        python, message = other_sources_python(tmp_path), "differs from the client: harness sources"
    else:
        python, message = bare_python(tmp_path / "venv"), "cannot run the harness"
    job = DirectionJob(fmu_model(jump_design()), SweepOptions(omega_min=0.3, omega_max=0.32), "up")
    with DaskProcesses(tmp_path / "cluster", workers=1, python=python) as procs:
        procs.wait_for_workers(1)
        with Client(procs.address, timeout=30) as client:  # no check at connection: as if it joined later
            with pytest.raises(ClusterError, match=message):
                run_directions([job], client)


# A longer grid for the interruption tests: 2 combinations x 7 Omega x 2 directions = 28 points.
LONG_GRID = [
    *GRID[: GRID.index("--omega-min")],
    *"--omega-min 0.8 --omega-max 1.1 --omega-step 0.05".split(),
    *GRID[GRID.index("--mesh") :],
]


@pytest.fixture(scope="module")
def serial_long_grid(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial_long") / "grid"
    assert main([*LONG_GRID, "--serial", "--out", str(out)]) == 0
    return out


def _points_on_disk(out: Path) -> int:
    return sum(max(0, p.read_text().count("\n") - 1) for p in out.glob("data/*/sweep_*.csv"))


def _start_grid(address: str, out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "harness", *LONG_GRID, "--scheduler", address, "--out", str(out), *extra],
        cwd=ROOT,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for_points(out: Path, proc: subprocess.Popen, n: int) -> int:
    # only a guard against a hang: each fresh worker compiles the kernel first, which on a
    # loaded 2-core machine has taken over two minutes
    deadline = time.monotonic() + 600
    while _points_on_disk(out) < n:
        assert proc.poll() is None, proc.stderr.read()
        assert time.monotonic() < deadline, "no progress"
        time.sleep(0.02)
    return _points_on_disk(out)


def _assert_same_grid(out: Path, serial: Path) -> None:
    rows = read_rows(out / "grid.csv")
    assert rows == read_rows(serial / "grid.csv")
    keys = [(r["combination"], r["direction_name"], r["index"]) for r in rows]
    assert len(keys) == len(set(keys)) == 28  # every point once
    for raw in out.glob("data/*/sweep_*.csv"):
        indices = [r["index"] for r in read_rows(raw)]
        assert sorted(indices, key=float) == indices and len(set(indices)) == 7, raw


def test_a_worker_killed_mid_grid_loses_nothing(cluster, serial_long_grid, tmp_path):
    from dask.distributed import Client

    with Client(cluster.address, timeout=30) as client:
        pids = client.run(os.getpid)  # worker address -> process id (the nanny restarts a killed one)
    out = tmp_path / "grid"
    proc = _start_grid(cluster.address, out)
    at_kill = _wait_for_points(out, proc, 6)
    os.kill(next(iter(pids.values())), signal.SIGKILL)
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 0, err
    assert at_kill < 28, "the worker was killed before the grid finished"
    _assert_same_grid(out, serial_long_grid)
    with Client(cluster.address, timeout=30) as client:
        client.wait_for_workers(2, timeout=60)
        assert set(client.run(os.getpid).values()) != set(pids.values())  # one worker process was replaced


def test_an_interrupted_cluster_grid_resumes(cluster, serial_long_grid, tmp_path):
    out = tmp_path / "grid"
    proc = _start_grid(cluster.address, out)
    _wait_for_points(out, proc, 8)
    proc.send_signal(signal.SIGKILL)  # the client dies: only what is on disk survives
    proc.wait()
    before = {p.name + p.parent.name: p.read_text().splitlines() for p in out.glob("data/*/sweep_*.csv")}
    assert 8 <= sum(len(v) - 1 for v in before.values()) < 28
    resumed = _start_grid(cluster.address, out, "--resume")
    _, err = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, err
    _assert_same_grid(out, serial_long_grid)
    for p in out.glob("data/*/sweep_*.csv"):  # finished points were not redone
        lines = p.read_text().splitlines()
        assert lines[: len(before[p.name + p.parent.name]) - 1] == before[p.name + p.parent.name][:-1]


@pytest.mark.slow
def test_losing_every_worker_is_one_error_line_and_the_run_resumes(serial_long_grid, tmp_path):
    with DaskProcesses(tmp_path / "cluster", workers=1, nanny=False) as procs:  # nothing restarts it
        procs.wait_for_workers(1)
        out = tmp_path / "grid"
        proc = _start_grid(procs.address, out)
        _wait_for_points(out, proc, 4)
        procs.workers[0].send_signal(signal.SIGKILL)
        _, err = proc.communicate(timeout=120)
    errors = [line for line in err.splitlines() if line.startswith("error:")]
    assert proc.returncode == 2 and len(errors) == 1 and "every worker" in errors[0], err
    assert "Traceback" not in err
    assert main([*LONG_GRID, "--serial", "--resume", "--out", str(out)]) == 0
    _assert_same_grid(out, serial_long_grid)
