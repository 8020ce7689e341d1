"""The map's region at points off the raster's cell centres (an FMU grid's points), exact
against the curves.

A point a hundredth of a grid step from a curve lies in a raster cell the curve passes through
(a wall), and a wall cell takes the label of the nearest other cell, on either side of the
curve. So on a line p, the impact regime of a point is that of a raster cell of the row nearest
p that no curve passes through and whose centre lies between the same two wall crossings of
the line as the point (the path along the line and then inside that cell crosses no curve).
Period-2 and double-valued are counted from the curves' crossings of the line itself
(``period_2_row``, ``double_valued_row``), so a wedge narrower than a raster cell is kept; the
raster's guard against one-row streaks (a row through a fold curve's vertex) is a raster's
concern and is not applied.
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
    segment_crossings,
)
from harness.maps.seeds import SeedLine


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
    xs = np.sort([x for b in walls_of for k, x in segment_crossings(b, p) if is_wall(b, k)])
    i = raster.cell(float(omegas[0]), p)[0]
    free = ~raster.walls[i]
    cell_piece = np.searchsorted(xs, raster.omega)  # which stretch between crossings
    codes = np.empty(omegas.size, int)
    for n, (om, piece) in enumerate(zip(omegas, np.searchsorted(xs, omegas))):
        same = np.flatnonzero(free & (cell_piece == piece))
        # a stretch narrower than a cell has no free cell: the nearest cell's label then
        j = int(same[np.argmin(np.abs(raster.omega[same] - om))]) if same.size else raster.cell(om, p)[1]
        codes[n] = raster.regime[i, j]
    codes[period_2_row(doubling, p, omegas)] = REGION_CODES[PERIOD_2]
    codes[double_valued_row(folds, p, omegas, seed)] = REGION_CODES[DOUBLE_VALUED]
    return [REGION_NAMES[int(c)] for c in codes]


def seed_multiplicity(
    seeds: tuple[SeedLine, ...], p: float, omegas: np.ndarray, half_backlash: Callable[[float], np.ndarray]
) -> np.ndarray | None:
    """The multiplicity codes (``line_labels``) of the seed line nearest p at the Omegas."""
    if not seeds:
        return None
    line = min(seeds, key=lambda s: abs(s.p - p))
    return line_labels(line, omegas, half_backlash(line.p))[1]
