"""The map's region at points off the raster's cell centres (an FMU grid's points), exact
against the curves.

A point a hundredth of a grid step from a curve lies in a raster cell the curve passes through
(a wall), and a wall cell takes the label of the nearest other cell, on either side of the
curve. So the impact regime of a point in a wall cell is that of the nearest cell no curve
passes through that the straight segment from the point reaches without crossing a grazing or
fold curve (within SEARCH cells: a sliver between two curves may reach its open cells only
around a cusp, some cells away). Period-2 and double-valued are counted from the curves'
crossings of the point's line itself (``period_2_row``, ``double_valued_row``), so a wedge
narrower than a raster cell is kept; the raster's guard against one-row streaks (a row through
a fold curve's vertex) is a raster's concern and is not applied.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from harness.maps.boundaries import Boundary
from harness.maps.regions import (
    DOUBLE_VALUED,
    PERIOD_2,
    REGION_CODES,
    REGION_NAMES,
    RegionRaster,
    double_valued_row,
    is_wall,
    line_labels,
    period_2_row,
    region_curves,
)
from harness.maps.seeds import SeedLine

#: cells either way searched for an open cell the point sees
SEARCH = 8

Segments = tuple[np.ndarray, np.ndarray]


def region_row(
    raster: RegionRaster,
    boundaries: list[Boundary],
    omegas: np.ndarray,
    p: float,
    seed: np.ndarray | None = None,
) -> list[str]:
    """Region labels at the (increasing) Omegas of the line p (scaled); ``seed``: the nearest
    seed line's multiplicity codes at those Omegas (``seed_multiplicity``), which confirm a run
    of double-valued points that no wedge closes."""
    walls_of, doubling, folds = region_curves(boundaries)
    segments = wall_segments(walls_of)
    codes = np.array([regime_at(raster, segments, float(om), p) for om in omegas], int)
    codes[period_2_row(doubling, p, omegas)] = REGION_CODES[PERIOD_2]
    codes[double_valued_row(folds, p, omegas, seed)] = REGION_CODES[DOUBLE_VALUED]
    return [REGION_NAMES[int(c)] for c in codes]


def wall_segments(walls_of: list[Boundary]) -> Segments:
    """(starts, ends), each (n, 2) in (Omega, p), of the curves' segments that bound regions."""
    pairs = [
        ((b.omega[k], b.p[k]), (b.omega[k + 1], b.p[k + 1]))
        for b in walls_of
        for k in range(len(b.omega) - 1)
        if is_wall(b, k)
    ]
    if not pairs:
        return np.zeros((0, 2)), np.zeros((0, 2))
    return np.array([a for a, _ in pairs], float), np.array([b for _, b in pairs], float)


def _turn(o: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Sign of the turn o -> x -> y, row by row."""
    cross = (x[:, 0] - o[:, 0]) * (y[:, 1] - o[:, 1]) - (x[:, 1] - o[:, 1]) * (y[:, 0] - o[:, 0])
    return np.sign(cross)


def crosses(segments: Segments, a: np.ndarray, b: np.ndarray) -> bool:
    """Whether the segment a-b meets any of the segments (touching counts)."""
    c, d = segments
    if not c.size:
        return False
    a, b = np.broadcast_to(a, c.shape), np.broadcast_to(b, c.shape)
    apart = (_turn(a, b, c) * _turn(a, b, d) > 0) | (_turn(c, d, a) * _turn(c, d, b) > 0)
    return bool((~apart).any())


def regime_at(raster: RegionRaster, segments: Segments, omega: float, p: float) -> int:
    """The impact-regime code at (omega, p): its cell's when no curve passes through it, else
    the nearest open cell's that the point sees (its own cell's when none is in reach)."""
    i, j = raster.cell(omega, p)
    if not raster.walls[i, j]:
        return int(raster.regime[i, j])
    n_p, n_om = raster.walls.shape
    rows = np.arange(max(0, i - SEARCH), min(n_p, i + SEARCH + 1))
    cols = np.arange(max(0, j - SEARCH), min(n_om, j + SEARCH + 1))
    ii, jj = (g.ravel() for g in np.meshgrid(rows, cols, indexing="ij"))
    reachable = ~raster.walls[ii, jj]
    ii, jj = ii[reachable], jj[reachable]
    d_om, d_p = raster.omega[1] - raster.omega[0], raster.p[1] - raster.p[0]
    distance = np.hypot((raster.omega[jj] - omega) / d_om, (raster.p[ii] - p) / d_p)
    here = np.array([omega, p])
    for k in np.argsort(distance, kind="stable"):
        if not crosses(segments, here, np.array([raster.omega[jj[k]], raster.p[ii[k]]])):
            return int(raster.regime[ii[k], jj[k]])
    return int(raster.regime[i, j])


def seed_multiplicity(
    seeds: tuple[SeedLine, ...], p: float, omegas: np.ndarray, half_backlash: Callable[[float], np.ndarray]
) -> np.ndarray | None:
    """The multiplicity codes (``line_labels``) of the seed line nearest p at the Omegas."""
    if not seeds:
        return None
    line = min(seeds, key=lambda s: abs(s.p - p))
    return line_labels(line, omegas, half_backlash(line.p))[1]
