"""What the main job leaves in its folder: --overwrite replaces an earlier run's studies, and
SIGTERM (what a batch scheduler or a CI timeout sends) stops it as Ctrl-C does, with the one
line that says how to continue and nothing left behind."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from harness.cli import main

SMALL = "compare --study showcase --omega-step 0.7 --hbm-points 20".split()


def test_overwrite_replaces_the_other_studys_folder(tmp_path):
    out = tmp_path / "compare"
    earlier = out / "paper"  # an earlier run of the other study (and its summary)
    earlier.mkdir(parents=True)
    (earlier / "metrics.json").write_text("{}\n")
    (out / "summary.json").write_text(json.dumps({"studies": {"paper": {}}}))
    (out / "notes.txt").write_text("the user's own file\n")
    assert main([*SMALL, "--serial", "--overwrite", "--out", str(out)]) == 0
    assert not earlier.exists()
    assert set(json.loads((out / "summary.json").read_text())["studies"]) == {"showcase"}
    assert (out / "notes.txt").exists()  # not something compare writes: kept


def _sweep_rows(out: Path) -> int:
    return sum(max(0, p.read_text().count("\n") - 1) for p in out.glob("*/sweep_*.csv"))


def test_sigterm_stops_compare_like_ctrl_c(tmp_path):
    out = tmp_path / "compare"
    argv = [*SMALL[:-4], "--omega-step", "0.1", "--workers", "2", "--out", str(out)]
    proc = subprocess.Popen(
        [sys.executable, "-m", "harness", *argv],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    deadline = time.monotonic() + 240
    while _sweep_rows(out) < 2:
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, "compare wrote no sweep points"
        time.sleep(0.2)
    os.kill(proc.pid, signal.SIGTERM)  # the main process only, as a scheduler's kill does
    _, stderr = proc.communicate(timeout=120)
    saved = _sweep_rows(out)
    lines = [line for line in stderr.splitlines() if not line.startswith("[")]  # progress and phases
    assert proc.returncode == 128 + signal.SIGTERM, stderr
    assert lines == [
        f"interrupted: {saved} points saved in {out}; re-run the same command with --resume to continue"
    ], stderr
    for noise in ("Traceback", "resource_tracker", "leaked", "distributed"):
        assert noise not in stderr
