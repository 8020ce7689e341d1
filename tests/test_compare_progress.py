"""The main job says what it is doing: each phase labelled, with its progress."""

from __future__ import annotations

import subprocess
import sys


def test_compare_labels_its_phases_and_shows_progress(tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", "harness", "compare", "--serial", "--omega-min", "0.5", "--omega-max", "0.56",
         "--max-periods", "30", "--hbm-budget", "3", "--out", str(tmp_path / "job")],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr
    lines = run.stderr.splitlines()
    labels = ("[1/3] FMU build and kernel compile:", "[2/3] FMU sweeps: 8 points", "[3/3] HBM reference:")
    starts = [next(i for i, line in enumerate(lines) if line.startswith(label)) for label in labels]
    assert starts == sorted(starts)
    sweep_progress = [line for line in lines[starts[1] : starts[2]] if "sweep points" in line]
    hbm_progress = [line for line in lines[starts[2] :] if "HBM continuations" in line]
    assert sweep_progress[-1].startswith("[########################] 8/8 sweep points")
    assert hbm_progress[-1].startswith("[########################] 2/2 HBM continuations")
    for label in ("[1/3]", "[2/3]", "[3/3]"):
        assert any(line.startswith(label) and "done in" in line for line in lines), label
