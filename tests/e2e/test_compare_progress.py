"""The main job says what it is doing: each phase labelled, with its progress."""

from __future__ import annotations

import subprocess
import sys


def test_compare_labels_its_phases_and_shows_progress(tmp_path):
    run = subprocess.run(
        [
            sys.executable,
            "-m",
            "harness",
            "compare",
            "--serial",
            "--study",
            "showcase",
            "--omega-step",
            "0.35",
            "--hbm-points",
            "40",
            "--out",
            str(tmp_path / "job"),
        ],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stderr
    lines = run.stderr.splitlines()
    labels = (
        "[1/4] FMU build and kernel compile:",
        "[2/4] FMU sweeps: 10 points",
        "[3/4] harmonic-balance reference:",
        "[4/4] metrics and figures:",
    )
    starts = [next(i for i, line in enumerate(lines) if line.startswith(label)) for label in labels]
    assert starts == sorted(starts)
    sweep_progress = [line for line in lines[starts[1] : starts[2]] if "FMU sweep points" in line]
    hbm_progress = [line for line in lines[starts[2] : starts[3]] if "HBM references" in line]
    # every point twice: the perturbed twin sweep that finds the fragile labels
    assert sweep_progress[-1].startswith("[########################] 20/20 FMU sweep points")
    assert hbm_progress[-1].startswith("[########################] 1/1 HBM references")
    for label in ("[1/4]", "[2/4]", "[3/4]", "[4/4]"):
        assert any(line.startswith(label) and "done in" in line for line in lines), label
