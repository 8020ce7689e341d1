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
  cluster of ``workers`` processes (as ``--verify`` runs it, its sweeps settled to
  ``GRID_STEADY_TOLERANCE``: looser settling shows hysteresis that is not there), start-up
  included.

The grid resolves the TE amplitude only to its row spacing (``precision_note``).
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
    from harness.maps.verify import GRID_STEADY_TOLERANCE, fmu_check, reference_check_plan

    plan = reference_check_plan()
    t0 = time.perf_counter()
    family, result, raster = compute_map(plan)
    map_seconds = time.perf_counter() - t0
    n_omega = int(round((plan.omega_high - plan.omega_low) / omega_step)) + 1
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        with dask_client(None, workers) as client:
            found, _ = fmu_check(plan, family, result, raster, rows, n_omega, Path(keep or tmp), client)
        grid_seconds = time.perf_counter() - t0
    return {
        "case": f"ravigneaux_reference, Omega 0.5..0.6 x te_amplitude 0.05..3 um, H = {plan.harmonics}",
        "precision_target": f"each boundary's Omega to +-{omega_step / 2:g} on {rows} te_amplitude rows",
        "precision_note": "the grid resolves te_amplitude only to its row spacing "
        f"({(plan.high - plan.low) / (rows - 1):.3g} m): a boundary running across the rows (the "
        "tongue's tip, the cusp) is located by it far less precisely than by the map; a grid as "
        "fine in te_amplitude as in Omega (box-normalised) needs about as many rows as Omega points",
        "grid_settling": f"sweeps settled to {GRID_STEADY_TOLERANCE:g} b_d per period",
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
