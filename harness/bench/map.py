"""Benchmark of a rattle map against the brute-force FMU grid that resolves the same boundaries to
the same precision, both run here, on the same case.

Case: the reference set over Omega 0.5..0.6 and TE amplitude 0.05..3 um (the contact-loss tongue
of s2b[2] at Omega 0.555 and the fold pair beside it), H = 5 (``reference_check_plan``).

Precision target: every boundary's Omega on each of ROWS TE-amplitude rows to within half of
OMEGA_STEP. The grid that reaches it is a stepped sweep at OMEGA_STEP, up and down, on each row
(a class change is then located to +-OMEGA_STEP / 2); the map locates the same crossings by
continuation, and its check against that grid (``boundary_distance_steps``, at most one step)
says it is at least as precise there. Timed in the same run:

- map_seconds: the map (seed lines, grazing and fold boundaries, regions), one process;
- grid_seconds: the resolving FMU grid, run in full through the study machinery on a local Dask
  cluster of ``workers`` processes (as ``--verify`` runs it), start-up included.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

#: Omega step of the resolving grid (the precision target is half of it) and its rows
OMEGA_STEP = 0.002
ROWS = 10


def run_map_benchmark(
    rows: int = ROWS, omega_step: float = OMEGA_STEP, workers: int = 2, keep: Path | None = None
) -> dict[str, Any]:
    """The map and its resolving grid timed; ``keep``: a folder for the grid's study files
    (else a temporary one)."""
    from harness.cluster.local import dask_client
    from harness.maps.run import compute_map
    from harness.maps.verify import (
        compare,
        grid_meshes,
        grid_values,
        read_grid,
        reference_check_plan,
        run_fmu_grid,
    )

    plan = reference_check_plan()
    t0 = time.perf_counter()
    family, result, raster = compute_map(plan)
    map_seconds = time.perf_counter() - t0
    n_omega = int(round((plan.omega_high - plan.omega_low) / omega_step)) + 1
    values = grid_values(plan.low, plan.high, rows)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        with dask_client(None, workers) as client:
            table = run_fmu_grid(
                plan.design,
                plan.key,
                values,
                (plan.omega_low, plan.omega_high),
                n_omega,
                Path(keep or tmp),
                client,
                grid_meshes(list(result.boundaries)),
            )
        grid_seconds = time.perf_counter() - t0
        points = read_grid(table, plan.key)

    def hb(value: float) -> float:
        return float(family.half_backlash(plan.axis.scaled(value)).max()) / family.length()

    found = compare(list(result.boundaries), raster, points, plan.axis.scaled, hb)
    return {
        "case": f"ravigneaux_reference, Omega 0.5..0.6 x te_amplitude 0.05..3 um, H = {plan.harmonics}",
        "precision_target": f"each boundary's Omega to +-{omega_step / 2:g} on {rows} te_amplitude rows",
        "map_seconds": map_seconds,
        "boundaries": len(result.boundaries),
        "grid": {
            "rows": rows,
            "omega_points": n_omega,
            "omega_step": omega_step,
            "sweep_points": 2 * rows * n_omega,
            "dask_workers": workers,
        },
        "grid_seconds": grid_seconds,
        "grid_seconds_note": "measured: the resolving grid run in full in this run",
        "speedup": grid_seconds / map_seconds,
        "speedup_goal": 20.0,
        "boundary_distance_steps": found["max_boundary_distance_steps"],
        "boundary_distances": found["boundaries"],
        "disagreeing_cells": found["disagreeing_cells"],
        "disagreements": found["disagreements"],
        "verify_passes": found["passes"],
    }
