"""The grid command: dimensionless and SI values crossed into named combinations."""

from __future__ import annotations

from harness.sweeps.grid import combinations, parse_grid


def test_combinations_cross_dimensionless_and_si_values():
    combos = combinations({"b": [1.0, 2.0], "ck": [0.25], "ea": None}, parse_grid(["damping_ratio=0.05,0.1"]))
    assert len(combos) == 4
    assert {c.key for c in combos} == {
        f"b{b}_ck0.25_damping_ratio={z}" for b in (1, 2) for z in ("0.05", "0.1")
    }
