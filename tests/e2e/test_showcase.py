"""The showcase study through the real CLI, FMU and HBM: the comparison's stated thresholds hold
(at least 90 % of the FMU points steady, a median amplitude error of at most 1 %, every jump
matched to a fold within one sweep step), and the branches seeded from the FMU's steady states
reproduce them."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_showcase_thresholds(tmp_path):
    out = tmp_path / "compare"
    run = subprocess.run(
        [sys.executable, "-m", "harness", "compare", "--study", "showcase", "--out", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=1800,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    m = json.loads((out / "showcase" / "metrics.json").read_text())
    points = m["points"]
    assert points["steady"] >= 0.9 * points["all"], points
    assert points["steady_with_hbm"] == points["steady"]
    assert m["amplitude_error"]["median_relative"] <= 0.01, m["amplitude_error"]["median_relative"]
    assert m["jumps"] and m["unmatched_jumps"] == 0, m["jumps"]
    assert m["unmatched_branch_ends"] == []
    for j in m["jumps"]:
        assert min(j["omega_from"], j["omega_to"]) <= j["matched_fold"] <= max(j["omega_from"], j["omega_to"])
    # every steady FMU point within 1 % of its projection, except near a fold where the FMU
    # settles slowly: at least 95 % of them
    errors = [e["relative"] for e in m["amplitude_error"]["points"]]
    assert sum(e <= 0.01 for e in errors) >= 0.95 * len(errors)
    summary = json.loads((out / "summary.json").read_text())
    assert (
        set(summary["studies"]) == {"showcase"} and (out / "showcase" / "compare.png").stat().st_size > 20000
    )
