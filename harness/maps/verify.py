"""The map checked against the FMU: an N x N grid of stepped-sine sweeps (up and down) through the
study machinery, every grid point classified, compared with the map's region, and each
boundary's distance to the grid's own class changes.

The FMU grid is the only call into the sweep machinery (``run_fmu_grid``). Classes of a grid
point: 'aperiodic' (no steady state in the sweep's budget), 'period_n' (n > 1 in both
directions), 'double_valued' (up and down settle on different motions), else the impact regime
(the most severe over the recorded meshes). The map's region at a grid point is read against
the curves (``harness.maps.point_regions``), not from the raster cell it falls in. Boundary
distances are in grid steps of Omega, measured on each grid row between the grid intervals a
boundary changes the class in and the intervals where the grid's class of that boundary's kind
changes (and back); the check passes when every distance is at most one step and every cell
whose class differs from the map's lies within one step of a boundary.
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
from harness.maps.point_regions import region_row, seed_multiplicity
from harness.maps.regions import DOUBLE_VALUED, PERIOD_2, RegionRaster, crossings_of

#: up and down differ when a recorded mesh's amplitude, minimum or maximum differs by more than
#: this share of the larger amplitude
HYSTERESIS_TOLERANCE = 0.05
APERIODIC = "aperiodic"
#: the largest boundary distance that passes, in grid steps
PASS_DISTANCE = 1.0
#: harmonics of the checked map: its folds within 4e-6 in Omega of H = 16-24 at TE 2.29 and
#: 2.41 um, where H = 5 leaves them 3e-5 off (0.54397 against 0.54400 at 2.41 um), enough to
#: put a grid point 1e-5 from a fold on the wrong side of it
CHECK_HARMONICS = 8
#: settling of the grid's sweeps: near the resonance a period removes only about a tenth of the
#: transient, so the study default (1e-3 b_d per period) leaves up and down sweeps apart by up
#: to 5 % in amplitude where there is no hysteresis; 1e-5 b_d leaves them within 0.1 %
GRID_STEADY_TOLERANCE = 1e-5
GRID_MAX_PERIODS = 1000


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
    tongue and fold wedge, Omega 0.5-0.6 x TE amplitude 0.05-3 um. H = CHECK_HARMONICS: at
    H = 3 the wedge's low-Omega fold lies 0.0035 too low at 3 um (0.5331 against 0.5366 at
    H = 5 and 0.5367 at H = 8), wider than the grid step the check resolves."""
    from harness.maps.plan import reference_te_plan

    return reference_te_plan((0.5, 0.6), (0.05e-6, 3e-6), seeds=3, max_points=80, harmonics=CHECK_HARMONICS)


def grid_values(low: float, high: float, n: int) -> np.ndarray:
    return np.linspace(low, high, n)


def grid_meshes(boundaries: list[Boundary]) -> tuple[str, ...]:
    """The meshes the FMU grid records: one of each kind (planet 1) and every mesh a grazing
    boundary belongs to (so that each grazing curve is checked)."""
    from harness.sweeps.sweep import PLANET_1_MESHES

    own = [b.mesh for b in boundaries if b.kind == GRAZING]
    return tuple(dict.fromkeys([*PLANET_1_MESHES, *own]))


def run_fmu_grid(
    design,
    key: str,
    values: np.ndarray,
    omega_range: tuple[float, float],
    n: int,
    out: Path,
    client=None,
    meshes: tuple[str, ...] | None = None,
    fmu: str = "python",
) -> Path:
    """The FMU grid through ``harness.sweeps.grid.run_grid``: a stepped sweep of n Omega points
    up and down at each of ``values``, recording ``meshes`` (default: one of each kind); the
    table's path."""
    from harness.sweeps.grid import combinations, run_grid
    from harness.sweeps.steady import SteadyOptions
    from harness.sweeps.sweep import PLANET_1_MESHES, SweepOptions

    step = (omega_range[1] - omega_range[0]) / (n - 1)
    steady = SteadyOptions(tolerance=GRID_STEADY_TOLERANCE, rel_tolerance=0.0, max_periods=GRID_MAX_PERIODS)
    options = SweepOptions(
        omega_range[0],
        omega_range[0] + step * (n - 1) + 1e-12,
        step,
        meshes=meshes or PLANET_1_MESHES,
        steady=steady,
        fmu=fmu,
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


def differs(pt: GridPoint) -> bool:
    """Up and down settled on different motions: a recorded mesh's amplitude, minimum or maximum
    apart by more than HYSTERESIS_TOLERANCE of the larger amplitude. The regime alone is not
    compared: a point on a contact-loss edge may count as impacting one way and not the other
    with the same motion (its minimum within the sweep's tolerance of the gap edge)."""
    if len(pt.meshes) < 2:
        return False
    up, down = (pt.meshes[d] for d in sorted(pt.meshes))
    for m in up:
        (_, lo_u, hi_u, amp_u), (_, lo_d, hi_d, amp_d) = up[m], down[m]
        scale = HYSTERESIS_TOLERANCE * max(abs(amp_u), abs(amp_d), 1e-12)
        if max(abs(amp_u - amp_d), abs(lo_u - lo_d), abs(hi_u - hi_d)) > scale:
            return True
    return False


def classify(pt: GridPoint, half_backlash: Callable[[float], float]) -> str:
    orders = list(pt.orders.values())
    if any(o == 0 for o in orders):
        return APERIODIC
    if differs(pt):
        return DOUBLE_VALUED
    if all(o > 1 for o in orders):
        return f"period_{max(orders)}"
    names = {v: k for k, v in REGIME_CODES.items()}
    stats = next(iter(pt.meshes.values()))
    return names[max(mesh_regime(s, half_backlash(pt.value)) for s in stats.values())]


def _indicator(boundary: Boundary, pt: GridPoint, half_backlash: Callable[[float], float]) -> float:
    """The grid's class of the boundary's kind at a point (a change of it is the FMU's
    boundary): the mesh's regime level for grazing (in both directions), hysteresis for folds,
    period-2 for doublings."""
    if boundary.kind == GRAZING:
        level = REGIME_CODES[SINGLE_SIDED if boundary.grazing_kind == DRIVE_FLANK_OPENS else DOUBLE_SIDED]
        mesh = boundary.mesh if boundary.mesh in next(iter(pt.meshes.values())) else None
        if mesh is None:
            return math.nan
        hb = half_backlash(pt.value)
        # the mildest over the directions, as the map's regime is the mildest of coexisting
        # solutions: inside a fold wedge one sweep rides the impacting branch down to the fold
        return float(min(mesh_regime(s[mesh], hb) >= level for s in pt.meshes.values()))
    if boundary.kind == FOLD:
        return float(differs(pt))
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
    """Largest distance (grid steps) between the boundary and the grid's class changes, each
    way, on every row: from each interval where the boundary changes the class (an odd number
    of its crossings of the row inside it) to the nearest interval where the FMU's class
    changes, and from each FMU change to the nearest interval the boundary crosses at all. Two
    crossings in one interval leave its grid points alike on the map, yet the boundary is
    there: a curve a hundredth of a step off puts a grid point between them or not. 0 when
    they are the same interval, inf when one side has no counterpart on the row."""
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
        where = np.searchsorted(om, xs, side="right") - 1
        counts = np.bincount(where, minlength=len(om) - 1)
        expected = [k for k in range(len(om) - 1) if counts[k] % 2]
        crossed = sorted(set(where.tolist()))
        expected_seen += len(expected)
        changes_seen += len(changes)
        for ours, theirs in ((expected, changes), (changes, crossed)):
            for k in ours:
                worst = max(worst, min((abs(k - j) for j in theirs), default=math.inf))
    return {"distance_steps": float(worst), "expected": expected_seen, "changes": changes_seen}


def steps_to_boundary(boundaries: list[Boundary], row: list[GridPoint], omega: float, p: float) -> float:
    """Omega distance (grid steps of the row) from a point to the nearest crossing of its row by
    any boundary (inf: none crosses it)."""
    step = row[1].omega - row[0].omega
    xs = [x for b in boundaries for x in crossings_of(b, _on_row(b, p))]
    return min((abs(x - omega) / step for x in xs), default=math.inf)


def compare(
    boundaries: list[Boundary],
    raster: RegionRaster,
    points: list[GridPoint],
    to_scaled: Callable[[float], float],
    half_backlash: Callable[[float], float],
    seed_counts: Callable[[float, np.ndarray], np.ndarray | None] | None = None,
) -> dict[str, Any]:
    """Cells whose FMU class differs from the map's region (at the grid point, against the
    curves: ``region_row``), each with its distance to the nearest boundary, and each
    boundary's distance. ``seed_counts(p, omegas)``: the nearest seed line's multiplicity codes
    (``seed_multiplicity``). Passes when every boundary lies within PASS_DISTANCE of the
    grid's class changes and every disagreeing cell within PASS_DISTANCE of a boundary (a
    cell nearer a curve than the check resolves may fall either side: the curve's distance
    says how far off it is)."""
    rows: dict[float, list[GridPoint]] = {}
    for pt in points:
        rows.setdefault(pt.value, []).append(pt)
    cells, disagree = [], []
    for value, row in rows.items():
        p = min((_on_row(b, to_scaled(value)) for b in boundaries), default=to_scaled(value))
        omegas = np.array([pt.omega for pt in row])
        seed = seed_counts(p, omegas) if seed_counts else None
        for pt, region in zip(row, region_row(raster, boundaries, omegas, p, seed)):
            fmu = classify(pt, half_backlash)
            same = fmu == region or (fmu.startswith("period_") and region == PERIOD_2)
            cells.append((pt.omega, pt.value, region, same))
            if not same:
                steps = steps_to_boundary(boundaries, row, pt.omega, p)
                disagree.append(
                    {"omega": pt.omega, "value": pt.value, "fmu": fmu, "map": region}
                    | {"steps_to_boundary": steps}
                )
    # the grazing curves of meshes in the recorded set, folds and period doublings
    per_boundary = [
        {"boundary": i, "label": b.label, **boundary_distance(b, rows, to_scaled, half_backlash)}
        for i, b in enumerate(boundaries)
        if b.kind in (GRAZING, FOLD, PERIOD_DOUBLING)
    ]
    measured = [d["distance_steps"] for d in per_boundary if not math.isnan(d["distance_steps"])]
    worst = max(measured, default=math.nan)
    far = [d for d in disagree if d["steps_to_boundary"] > PASS_DISTANCE]
    return {
        "cells": len(points),
        "disagreeing_cells": len(disagree),
        "disagreements": disagree,
        "disagreeing_cells_beyond_one_step": len(far),
        "boundaries": per_boundary,
        "max_boundary_distance_steps": worst,
        "passes": bool(measured) and worst <= PASS_DISTANCE and not far,
        "points": cells,
    }


def grid_half_backlash(plan, family) -> Callable[[float], float]:
    """b/2 in b_d (the FMU table's unit) on the grid row of a field value."""
    return lambda value: float(family.half_backlash(plan.axis.scaled(value)).max()) / family.length()


def fmu_check(
    plan, family, result, raster: RegionRaster, rows: int, n_omega: int, out: Path, client=None
) -> tuple[dict[str, Any], list[GridPoint]]:
    """The FMU grid of ``rows`` values of the plan's field x ``n_omega`` Omega points over its box
    (up and down), compared with the map: ``compare``'s result and the grid's points."""
    values = grid_values(plan.low, plan.high, rows)
    box, meshes = (plan.omega_low, plan.omega_high), grid_meshes(list(result.boundaries))
    table = run_fmu_grid(plan.design, plan.key, values, box, n_omega, out, client, meshes, plan.fmu)
    points = read_grid(table, plan.key)
    hb = grid_half_backlash(plan, family)
    seeds = result.seeds

    def seed_counts(p: float, omegas: np.ndarray) -> np.ndarray | None:
        return seed_multiplicity(seeds, p, omegas, family.half_backlash)

    return compare(list(result.boundaries), raster, points, plan.axis.scaled, hb, seed_counts), points


def verify_map(
    plan, family, result, raster: RegionRaster, out: Path, client=None, report=print
) -> dict[str, Any]:
    """Run the plan's N x N FMU grid and compare it with the map (what ``run_map --verify``
    reports)."""
    n = plan.verify
    report(f"verify: {n} x {n} FMU grid of stepped sweeps up and down ({2 * n * n} points)")
    found, _ = fmu_check(plan, family, result, raster, n, n, out, client)
    report(
        f"verify: {found['disagreeing_cells']} of {found['cells']} cells differ from the map; largest "
        f"boundary distance {found['max_boundary_distance_steps']:.3g} grid steps "
        f"({'passes' if found['passes'] else 'fails'})"
    )
    return found


__all__ = [
    "NO_IMPACT",
    "compare",
    "fmu_check",
    "grid_half_backlash",
    "read_grid",
    "run_fmu_grid",
    "verify_map",
]
