"""The map checked against the FMU: an N x N grid of stepped-sine sweeps (up and down) through the
study machinery, every grid point classified, compared with the map's region, and each
boundary's distance to the grid's own class changes.

The FMU grid is the only call into the sweep machinery (``run_fmu_grid``). Classes of a grid
point: 'aperiodic' (no steady state in the sweep's budget), 'period_n' (n > 1 in both
directions), 'double_valued' (up and down settle on different motions), else the impact regime
(the most severe over the recorded meshes). Boundary distances are in grid steps of Omega,
measured on each grid row between the grid intervals a boundary changes the class in and the
intervals where the grid's class of that boundary's kind changes (and back); the check passes
when every distance is at most one step.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gearset.regimes import DOUBLE_SIDED, NO_IMPACT, REGIME_CODES, SINGLE_SIDED, impact_regime
from harness.hbm.augmented import DRIVE_FLANK_OPENS
from harness.maps.boundaries import FOLD, GRAZING, PERIOD_DOUBLING, Boundary
from harness.maps.regions import DOUBLE_VALUED, PERIOD_2, RegionRaster, crossings_of

#: up and down differ when a recorded mesh's amplitude differs by more than this (relative to
#: the larger) or its regime differs
HYSTERESIS_TOLERANCE = 0.05
APERIODIC = "aperiodic"
#: the largest boundary distance that passes, in grid steps
PASS_DISTANCE = 1.0


@dataclass(frozen=True)
class GridPoint:
    """One FMU grid point: omega, value (the field, SI), per direction the period order (0:
    not steady) and per mesh (mean, min, max, amplitude) in b_d."""

    omega: float
    value: float
    orders: dict[str, int]
    meshes: dict[str, dict[str, tuple[float, float, float, float]]]


def reference_check_plan():
    """The case the FMU check and the ``map`` benchmark share: the reference set's contact-loss
    tongue of s2-b1, Omega 0.5-0.6 x TE amplitude 0.05-3 um, H = 3."""
    from gearset.presets import preset
    from harness.maps.boundaries import TraceOptions
    from harness.maps.plan import MapPlan

    return MapPlan(
        preset("ravigneaux_reference"),
        "te_amplitude",
        0.05e-6,
        3e-6,
        0.5,
        0.6,
        harmonics=3,
        seeds=3,
        trace=TraceOptions(max_points=80),
    )


def grid_values(low: float, high: float, n: int) -> np.ndarray:
    return np.linspace(low, high, n)


def run_fmu_grid(
    design, key: str, values: np.ndarray, omega_range: tuple[float, float], n: int, out: Path, client=None
) -> Path:
    """The FMU grid through ``harness.sweeps.grid.run_grid``: a stepped sweep of n Omega points
    up and down at each of ``values``; the table's path."""
    from harness.sweeps.grid import combinations, run_grid
    from harness.sweeps.sweep import PLANET_1_MESHES, SweepOptions

    step = (omega_range[1] - omega_range[0]) / (n - 1)
    options = SweepOptions(
        omega_range[0], omega_range[0] + step * (n - 1) + 1e-12, step, meshes=PLANET_1_MESHES
    )
    combos = combinations({}, {key: [repr(float(v)) for v in values]})
    return Path(run_grid(design, combos, options, out, client)["table"])


def read_grid(table: Path, key: str) -> list[GridPoint]:
    """Grid points of a study table (one row per combination, Omega and direction)."""
    points: dict[tuple[float, float], GridPoint] = {}
    with table.open() as f:
        rows = list(csv.DictReader(f))
    meshes = sorted({c.rsplit(".", 1)[0] for c in rows[0] if c.endswith(".regime")})
    for row in rows:
        at = (round(float(row["omega"]), 9), float(row[key]))
        pt = points.setdefault(at, GridPoint(at[0], at[1], {}, {}))
        direction = row["direction_name"]
        steady = int(float(row["status"])) == 1
        pt.orders[direction] = int(float(row["order"])) if steady else 0
        pt.meshes[direction] = {
            m: tuple(float(row[f"{m}.{s}"]) for s in ("mean", "min", "max", "amplitude")) for m in meshes
        }
    return sorted(points.values(), key=lambda p: (p.value, p.omega))


def mesh_regime(stats: tuple[float, float, float, float], half_backlash: float) -> int:
    mean, lo, hi, _ = stats
    name = impact_regime(lo, hi, half_backlash) if mean >= 0 else impact_regime(-hi, -lo, half_backlash)
    return REGIME_CODES[name]


def differs(pt: GridPoint, half_backlash: Callable[[float], float]) -> bool:
    hb = half_backlash(pt.value)
    if len(pt.meshes) < 2:
        return False
    up, down = (pt.meshes[d] for d in sorted(pt.meshes))
    for m in up:
        a, b = up[m][3], down[m][3]
        if abs(a - b) > HYSTERESIS_TOLERANCE * max(abs(a), abs(b), 1e-12):
            return True
        if mesh_regime(up[m], hb) != mesh_regime(down[m], hb):
            return True
    return False


def classify(pt: GridPoint, half_backlash: Callable[[float], float]) -> str:
    orders = list(pt.orders.values())
    if any(o == 0 for o in orders):
        return APERIODIC
    if differs(pt, half_backlash):
        return DOUBLE_VALUED
    if all(o > 1 for o in orders):
        return f"period_{max(orders)}"
    names = {v: k for k, v in REGIME_CODES.items()}
    stats = next(iter(pt.meshes.values()))
    return names[max(mesh_regime(s, half_backlash(pt.value)) for s in stats.values())]


def _indicator(boundary: Boundary, pt: GridPoint, half_backlash: Callable[[float], float]) -> float:
    """The grid's class of the boundary's kind at a point (a change of it is the FMU's
    boundary): the mesh's regime level for grazing, hysteresis for folds, period-2 for doublings."""
    if boundary.kind == GRAZING:
        level = REGIME_CODES[SINGLE_SIDED if boundary.grazing_kind == DRIVE_FLANK_OPENS else DOUBLE_SIDED]
        mesh = boundary.mesh if boundary.mesh in next(iter(pt.meshes.values())) else None
        if mesh is None:
            return math.nan
        hb = half_backlash(pt.value)
        return float(np.mean([mesh_regime(s[mesh], hb) >= level for s in pt.meshes.values()]))
    if boundary.kind == FOLD:
        return float(differs(pt, half_backlash))
    return float(all(o == 2 for o in pt.orders.values()))


def _on_row(boundary: Boundary, p: float) -> float:
    """p nudged inside a curve that ends exactly on it (a curve leaving the box is closed on the
    box's edge, where the grid's first or last row lies; crossings count half-open)."""
    if boundary.p.size and abs(p - float(boundary.p.max())) < 1e-9:
        return p - 1e-9
    return p


def boundary_distance(
    boundary: Boundary,
    rows: dict[float, list[GridPoint]],
    to_scaled: Callable[[float], float],
    hb: Callable[[float], float],
) -> dict[str, Any]:
    """Largest distance (grid steps) between the grid intervals where the boundary changes the
    class (an odd number of its crossings of the row inside the interval: two crossings in one
    interval leave both grid points alike) and the intervals where the FMU's class changes,
    each way; 0 when they are the same interval, inf when one side has no counterpart."""
    worst, expected_seen, changes_seen = 0.0, 0, 0
    for value, row in rows.items():
        om = np.array([p.omega for p in row])
        ind = np.array([_indicator(boundary, p, hb) for p in row])
        if np.isnan(ind).all():
            return {
                "distance_steps": math.nan,
                "expected": 0,
                "changes": 0,
                "note": "mesh not recorded by the FMU",
            }
        changes = [k for k in range(len(om) - 1) if ind[k] != ind[k + 1]]
        xs = [x for x in crossings_of(boundary, _on_row(boundary, to_scaled(value))) if om[0] <= x < om[-1]]
        counts = np.bincount(np.searchsorted(om, xs, side="right") - 1, minlength=len(om) - 1)
        expected = [k for k in range(len(om) - 1) if counts[k] % 2]
        expected_seen += len(expected)
        changes_seen += len(changes)
        for ours, theirs in ((expected, changes), (changes, expected)):
            for k in ours:
                worst = max(worst, min((abs(k - j) for j in theirs), default=math.inf))
    return {"distance_steps": float(worst), "expected": expected_seen, "changes": changes_seen}


def compare(
    boundaries: list[Boundary],
    raster: RegionRaster,
    points: list[GridPoint],
    to_scaled: Callable[[float], float],
    half_backlash: Callable[[float], float],
) -> dict[str, Any]:
    """Cells whose FMU class differs from the map's region, and each boundary's distance."""
    cells, disagree = [], []
    for pt in points:
        fmu = classify(pt, half_backlash)
        region = raster.label_at(pt.omega, to_scaled(pt.value))
        same = fmu == region or (fmu.startswith("period_") and region == PERIOD_2)
        cells.append((pt.omega, pt.value, region, same))
        if not same:
            disagree.append({"omega": pt.omega, "value": pt.value, "fmu": fmu, "map": region})
    rows: dict[float, list[GridPoint]] = {}
    for pt in points:
        rows.setdefault(pt.value, []).append(pt)
    # the grazing curves of meshes in the recorded set, folds and period doublings
    per_boundary = [
        {"boundary": i, "label": b.label, **boundary_distance(b, rows, to_scaled, half_backlash)}
        for i, b in enumerate(boundaries)
        if b.kind in (GRAZING, FOLD, PERIOD_DOUBLING)
    ]
    measured = [d["distance_steps"] for d in per_boundary if not math.isnan(d["distance_steps"])]
    worst = max(measured, default=math.nan)
    return {
        "cells": len(points),
        "disagreeing_cells": len(disagree),
        "disagreements": disagree,
        "boundaries": per_boundary,
        "max_boundary_distance_steps": worst,
        "passes": bool(measured) and worst <= PASS_DISTANCE,
        "points": cells,
    }


def verify_map(
    plan, family, result, raster: RegionRaster, out: Path, client=None, report=print
) -> dict[str, Any]:
    """Run the plan's FMU grid and compare it with the map (what ``run_map --verify`` reports)."""
    n = plan.verify
    values = grid_values(plan.low, plan.high, n)
    report(f"verify: {n} x {n} FMU grid of stepped sweeps up and down ({2 * n * n} points)")
    table = run_fmu_grid(plan.design, plan.key, values, (plan.omega_low, plan.omega_high), n, out, client)

    def hb(value: float) -> float:  # b/2 in b_d (the FMU table's unit) on a grid row
        return float(family.half_backlash(plan.axis.scaled(value)).max()) / family.length()

    found = compare(list(result.boundaries), raster, read_grid(table, plan.key), plan.axis.scaled, hb)
    report(
        f"verify: {found['disagreeing_cells']} of {found['cells']} cells differ from the map; largest "
        f"boundary distance {found['max_boundary_distance_steps']:.3g} grid steps "
        f"({'passes' if found['passes'] else 'fails'})"
    )
    return found


__all__ = ["NO_IMPACT", "compare", "read_grid", "run_fmu_grid", "verify_map"]
