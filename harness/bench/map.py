"""Benchmark of a rattle map against the brute-force FMU grid that resolves the same boundaries.

Case: the reference set over Omega 0.5..0.6 and TE amplitude 0.05..3 um (the contact-loss tongue
at Omega 0.555 and the fold pair beside it). Timed in the same run, on the same case:

- map_seconds: the map (seed lines, grazing and fold boundaries by two-parameter continuation,
  regions) at H = 3;
- a measured N x N FMU grid of stepped sweeps up and down (N = ``grid``), which also gives the
  boundary distance of ``--verify`` (grid steps);
- grid_seconds: the FMU grid that resolves the boundaries to the map's own precision, its raster
  cell (``RESOLVED``: Omega and p cells), priced at the measured grid's seconds per point. It is
  extrapolated, not run (at 24 000 points it would take hours): the ratio is what a study grid
  drawing the same map would cost.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

#: (n_omega, n_p) of the map's region raster: the precision a grid must match
RESOLVED = (200, 120)


def run_map_benchmark(grid: int = 6) -> dict[str, Any]:
    from harness.maps.run import compute_map
    from harness.maps.verify import compare, grid_values, read_grid, reference_check_plan, run_fmu_grid

    plan = reference_check_plan()
    t0 = time.perf_counter()
    family, result, raster = compute_map(plan)
    map_seconds = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        values = grid_values(plan.low, plan.high, grid)
        table = run_fmu_grid(
            plan.design, plan.key, values, (plan.omega_low, plan.omega_high), grid, Path(tmp)
        )
        measured = time.perf_counter() - t0
        points = read_grid(table, plan.key)

    def hb(value: float) -> float:
        return float(family.half_backlash(plan.axis.scaled(value)).max()) / family.length()

    found = compare(list(result.boundaries), raster, points, plan.axis.scaled, hb)
    per_point = measured / (2 * grid * grid)
    grid_seconds = per_point * 2 * RESOLVED[0] * RESOLVED[1]
    return {
        "case": "ravigneaux_reference, Omega 0.5..0.6 x te_amplitude 0.05..3 um, H = 3",
        "map_seconds": map_seconds,
        "boundaries": len(result.boundaries),
        "measured_grid": {
            "n": grid,
            "points": 2 * grid * grid,
            "seconds": measured,
            "seconds_per_point": per_point,
        },
        "grid_seconds": grid_seconds,
        "grid_points_resolved": 2 * RESOLVED[0] * RESOLVED[1],
        "grid_seconds_note": "extrapolated from the measured grid's seconds per point",
        "speedup": grid_seconds / map_seconds,
        "boundary_distance_steps": found["max_boundary_distance_steps"],
        "disagreeing_cells": found["disagreeing_cells"],
        "verify_passes": found["passes"],
    }
