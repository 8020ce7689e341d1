"""The CLI never loses a result: Ctrl-C is one line that says how many points are saved and
how to continue, and --resume drops a torn last row and recomputes its point."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from harness.results import read_csv

SWEEP = (
    "-m harness sweep --omega-min 0.5 --omega-max 0.9 --omega-step 0.02 --min-periods 10 --max-periods 30"
).split()


def _rows(path: Path) -> int:
    return max(0, len(path.read_text().splitlines()) - 1) if path.exists() else 0


def _ctrl_c_as_in_a_terminal() -> None:
    # a shell that starts this test in the background hands SIGINT down ignored
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _interrupt_after_points(out: Path, extra: list[str], points: int = 2) -> subprocess.CompletedProcess:
    """Start a sweep in its own process group, press Ctrl-C (SIGINT to the group, as a terminal
    does) once ``points`` rows are written, and wait for it."""
    proc = subprocess.Popen(
        [sys.executable, *SWEEP, "--out", str(out), *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        preexec_fn=_ctrl_c_as_in_a_terminal,
    )
    deadline = time.monotonic() + 240
    while sum(_rows(p) for p in out.glob("sweep_*.csv")) < points:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "the sweep wrote no points"
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)


@pytest.mark.parametrize(
    "parallel",
    # on Dask the same handler runs; the cluster study's interruption test covers the workers
    [["--serial"], pytest.param(["--workers", "2"], marks=pytest.mark.slow)],
    ids=["serial", "dask"],
)
def test_ctrl_c_prints_one_line_with_the_saved_points(tmp_path, parallel):
    out = tmp_path / "run"
    run = _interrupt_after_points(out, parallel)
    saved = sum(_rows(p) for p in out.glob("sweep_*.csv"))
    lines = [line for line in run.stderr.splitlines() if not line.startswith("[")]  # progress lines
    assert run.returncode == 130, run.stderr
    assert lines == [
        f"interrupted: {saved} points saved in {out}; re-run the same command with --resume to continue"
    ], run.stderr
    for noise in ("Traceback", "KeyboardInterrupt", "distributed", "doStep status"):
        assert noise not in run.stderr
    if parallel == ["--serial"]:  # and the saved points are good: --resume completes the sweep
        done = subprocess.run(
            [sys.executable, *SWEEP, "--out", str(out), "--serial", "--resume"],
            capture_output=True,
            text=True,
            timeout=600,
        )
        assert done.returncode == 0, done.stderr
        assert _rows(out / "sweep_up.csv") == _rows(out / "sweep_down.csv") == 21


def test_resume_drops_a_torn_last_row_and_recomputes_its_point(tmp_path):
    out = tmp_path / "run"
    argv = [
        sys.executable,
        *SWEEP,
        "--omega-max",
        "0.56",
        "--mode",
        "independent",
        "--serial",
        "--out",
        str(out),
    ]
    subprocess.run(argv, capture_output=True, text=True, check=True, timeout=600)
    path = out / "sweep_independent.csv"
    complete = read_csv(path)
    text = path.read_text()
    last = text.rstrip("\n").rfind("\n") + 1
    path.write_text(text[: last + (len(text) - last) // 2])  # killed halfway through the last row
    again = subprocess.run([*argv, "--resume"], capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr
    resumed = read_csv(path)  # valid CSV again: every row has every column
    assert len(resumed["omega"]) == len(complete["omega"]) == 4
    for name, values in complete.items():
        if name != "elapsed_s":  # wall time of the recomputed point
            assert np.array_equal(resumed[name], values), name
