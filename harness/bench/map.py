"""Benchmark of a rattle map against the brute-force FMU grid that resolves the same boundaries to
the same precision, both run here, on the same case.

Case: the reference set over Omega 0.5..0.6 and TE amplitude 0.05..3 um (the contact-loss tongue
of s2b[2] at Omega 0.555, the fold wedge beside it and its cusp), H = 8
(``reference_check_plan``).

Precision target: every boundary to within half a grid step, as finely in TE amplitude as in
Omega in the box's own coordinates (the map's plane is square: ``box_span``), so a boundary
running across the rows (the tongue's tip, the cusp) is resolved as well as one running across
the Omega points. The grid that reaches it is a stepped sweep at OMEGA_STEP, up and down, on as
many TE rows as it has Omega points (51 x 51, 5202 sweep points); the map locates the same
boundaries by continuation, and its check against that grid (``boundary_distance_steps``, at
most one step, and no disagreeing cell farther than one step from a boundary) says it is at
least as precise there. Timed in the same run:

- map_seconds: the map (seed lines, grazing and fold boundaries, regions), one process;
- grid_seconds: the resolving FMU grid, run in full through the study machinery on a local Dask
  cluster of ``workers`` processes (as ``--verify`` runs it, its sweeps settled to
  ``GRID_STEADY_TOLERANCE``: looser settling shows hysteresis that is not there), start-up
  included.

A coarser grid in both directions (e.g. 26 x 26 at 0.004) would take a quarter of the time but
resolve the boundaries only to twice the step, a different precision target, while the map's
cost does not shrink with it; ``rows`` and ``omega_step`` choose one.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path
from typing import Any

#: Omega step of the resolving grid (the precision target is half of it)
OMEGA_STEP = 0.002


def run_map_benchmark(
    rows: int | None = None, omega_step: float = OMEGA_STEP, workers: int = 2, keep: Path | None = None
) -> dict[str, Any]:
    """The map and its resolving grid timed; ``rows``: TE rows (default: as many as the grid's
    Omega points, the equal-precision grid); ``keep``: a folder for the grid's study files
    (else a temporary one)."""
    from harness.cluster.local import dask_client
    from harness.maps.run import compute_map
    from harness.maps.verify import GRID_STEADY_TOLERANCE, fmu_check, reference_check_plan

    plan = reference_check_plan()
    t0 = time.perf_counter()
    family, result, raster = compute_map(plan)
    map_seconds = time.perf_counter() - t0
    n_omega = int(round((plan.omega_high - plan.omega_low) / omega_step)) + 1
    rows = rows or n_omega
    te_step = (plan.high - plan.low) / (rows - 1)
    # the step of the rows in the map's scaled plane, in Omega steps (1: equal precision)
    row_steps = plan.axis.scaled(plan.low + te_step) / omega_step
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        with dask_client(None, workers) as client:
            found, _ = fmu_check(plan, family, result, raster, rows, n_omega, Path(keep or tmp), client)
        grid_seconds = time.perf_counter() - t0
    return {
        "case": f"ravigneaux_reference, Omega 0.5..0.6 x te_amplitude 0.05..3 um, H = {plan.harmonics}",
        "precision_target": f"each boundary to +-{omega_step / 2:g} in Omega on {rows} te_amplitude "
        f"rows {te_step:.3g} m apart",
        "precision_note": f"the rows are {row_steps:.3g} Omega steps apart in the map's square plane "
        "(1: as fine in te_amplitude as in Omega, so a boundary running across the rows, the "
        "tongue's tip or the cusp, is resolved as well as one running across the Omega points)",
        "covers": "the map (seed lines, grazing and fold boundaries, regions) against the FMU grid "
        "of stepped sweeps up and down that resolves it, both in full in this run; the grid is "
        "classified point by point and each boundary's distance to its class changes measured",
        "grid_settling": f"sweeps settled to {GRID_STEADY_TOLERANCE:g} b_d per period",
        "map_seconds": map_seconds,
        "boundaries": len(result.boundaries),
        "grid": {
            "rows": rows,
            "te_step_m": te_step,
            "row_spacing_in_omega_steps": row_steps,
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
        "disagreeing_cells_beyond_one_step": found["disagreeing_cells_beyond_one_step"],
        "disagreements": found["disagreements"],
        "verify_passes": found["passes"],
    }
