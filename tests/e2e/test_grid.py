"""The grid command through the real FMU: a 2 x 1 grid on a narrow Omega range gives one tidy
table (one row per combination x Omega x direction) with parameters, statistics and labels."""

from __future__ import annotations

import csv
import json

import pytest

from harness.cli import main

from ..support import SMALL_GRID


def test_grid_writes_a_tidy_table(tmp_path, capsys):
    out = tmp_path / "grid"
    args = [*SMALL_GRID, "--serial", "--out", str(out)]
    assert main(args) == 0
    with (out / "grid.csv").open() as f:
        rows = list(csv.DictReader(f))
    # 2 combinations x 3 Omega values x 2 directions
    assert len(rows) == 12
    for column in (
        "combination",
        "b",
        "ck",
        "direction_name",
        "omega",
        "status",
        "order",
        "s2b[1].amplitude",
        "s2b[1].h1",
        "s2b[1].regime",
        "label",
        "regime_name",
    ):
        assert column in rows[0]
    assert {(r["b"], r["direction_name"]) for r in rows} == {
        (b, d) for b in ("1", "2") for d in ("up", "down")
    }
    assert sorted({float(r["omega"]) for r in rows}) == pytest.approx([0.9, 0.95, 1.0])
    for r in rows:  # the named regime against the row's own extremes and +-b/2 (b_d units)
        lo, hi, half = float(r["s2b[1].min"]), float(r["s2b[1].max"]), float(r["b"]) / 2
        named = (
            "no_impact"
            if lo > half
            else ("double_sided_impact" if hi > half and lo < -half else "single_sided_impact")
        )
        assert r["regime_name"] == named
        assert r["label"] == (
            f"period-{int(float(r['order']))}"
            if r["status"] == "1"
            else {"0": "not_settled", "-1": "aperiodic"}[r["status"]]
        )
    meta = json.loads((out / "grid.json").read_text())
    assert meta["rows"] == 12 and len(meta["combinations"]) == 2 and meta["regime_mesh"] == "s2b[1]"
