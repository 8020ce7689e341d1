"""Regions of the map: the plane cut by the boundaries, each piece labelled from the seed lines.

Two layers over a raster of the (Omega, p) box, each split into connected pieces by its walls
(the curves drawn into it), each piece taking the label most of the seed-line cells inside it
carry; pieces no seed line crosses take the label of the nearest labelled cell:

- impact regime, walls the grazing curves where their mesh grazes first (``leading``); a seed
  cell's regime is the mildest among the period-1 solutions there (the grazing curve of a branch
  separates where that branch impacts);
- period-2: between each pair (in Omega order) of period-doubling crossings of a row, the two
  edges of a tongue where the period-1 solution is unstable through -1.

Double-valued cells are laid over both, row by row, from the fold curves: the number of period-1
solutions changes by two across each fold, on the side each fold point carries
(``harness.hbm.augmented.fold_side``), counted along a row from one solution at the box's
low-Omega edge; a run of cells with three is kept when one curve bounds it on both sides (a
cusp's wedge) or the nearest seed line confirms it (see ``double_valued_row``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from gearset.regimes import DOUBLE_SIDED, NO_IMPACT, REGIME_CODES, SINGLE_SIDED
from harness.maps.boundaries import FOLD, GRAZING, PERIOD_DOUBLING, Boundary
from harness.maps.seeds import SeedLine, branch_pairs, regime_code

DOUBLE_VALUED = "double_valued"
PERIOD_2 = "period_2"
UNKNOWN = "unknown"
#: region labels and their codes in the raster file
REGION_CODES = {UNKNOWN: -1, NO_IMPACT: 0, SINGLE_SIDED: 1, DOUBLE_SIDED: 2, DOUBLE_VALUED: 3, PERIOD_2: 4}
REGION_NAMES = {v: k for k, v in REGION_CODES.items()}
_REGIME_NAMES = {v: k for k, v in REGIME_CODES.items()}
#: share of a run of cells counted double-valued that the nearest seed line must confirm
SEED_CONFIRMS = 0.8


@dataclass(frozen=True, eq=False)
class RegionRaster:
    """omega (n_omega), p (n_p, scaled) cell centres; codes (n_p x n_omega) REGION_CODES.
    regime: the impact-regime layer under the overlays (REGION_CODES); walls: the cells a
    grazing or fold curve passes through (their labels come from the nearest other cell, so
    either side of the curve)."""

    omega: np.ndarray
    p: np.ndarray
    codes: np.ndarray
    regime: np.ndarray
    walls: np.ndarray

    def cell(self, omega: float, p: float) -> tuple[int, int]:
        return int(np.argmin(np.abs(self.p - p))), int(np.argmin(np.abs(self.omega - omega)))

    def label_at(self, omega: float, p: float) -> str:
        return REGION_NAMES[int(self.codes[self.cell(omega, p)])]


def line_labels(
    line: SeedLine, omegas: np.ndarray, half_backlash: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(regime, multiplicity) REGION_CODES along a seed line at the Omegas: the mildest regime
    there, and DOUBLE_VALUED, PERIOD_2 or NO_IMPACT (single-valued) (UNKNOWN: no solution)."""
    solutions: list[list[tuple[int, bool | None]]] = [[] for _ in omegas]
    for a, b in branch_pairs(line):
        lo, hi = sorted((a.omega, b.omega))
        inside = np.nonzero((omegas >= lo) & (omegas < hi))[0]
        if not inside.size:
            continue
        code = min(regime_code(a, half_backlash), regime_code(b, half_backlash))
        stable = None if a.stability is None else bool(a.stability.stable and b.stability.stable)
        for k in inside:
            solutions[k].append((code, stable))
    doubling = bool(line.doublings())
    regime = np.full(omegas.size, REGION_CODES[UNKNOWN])
    multiplicity = regime.copy()
    for k, sols in enumerate(solutions):
        if not sols:
            continue
        known = all(s is not None for _, s in sols)
        stable = [c for c, s in sols if s]
        regime[k] = REGION_CODES[_REGIME_NAMES[min(stable) if stable else min(c for c, _ in sols)]]
        if (known and len(stable) >= 2) or (not known and len(sols) >= 3):
            multiplicity[k] = REGION_CODES[DOUBLE_VALUED]
        elif known and not stable and doubling:
            multiplicity[k] = REGION_CODES[PERIOD_2]
        else:
            multiplicity[k] = REGION_CODES[NO_IMPACT]
    return regime, multiplicity


def is_wall(boundary: Boundary, k: int) -> bool:
    """Whether the curve's segment k bounds a region: not a grazing stretch where another mesh
    grazed first (no regime changes across it)."""
    leading = boundary.leading
    return leading is None or bool(leading[k] or leading[k + 1])


def _walls(boundaries: list[Boundary], omega: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Cells the boundaries pass through (each segment sampled at a quarter cell)."""
    walls = np.zeros((p.size, omega.size), bool)
    d_om, d_p = omega[1] - omega[0], p[1] - p[0]
    for b in boundaries:
        for k in range(len(b.omega) - 1):
            if not is_wall(b, k):
                continue
            n = int(max(abs(b.omega[k + 1] - b.omega[k]) / d_om, abs(b.p[k + 1] - b.p[k]) / d_p) * 4) + 2
            f = np.linspace(0.0, 1.0, n)
            om = b.omega[k] + f * (b.omega[k + 1] - b.omega[k])
            pp = b.p[k] + f * (b.p[k + 1] - b.p[k])
            j = np.clip(np.round((om - omega[0]) / d_om).astype(int), 0, omega.size - 1)
            i = np.clip(np.round((pp - p[0]) / d_p).astype(int), 0, p.size - 1)
            walls[i, j] = True
    return walls


def _layer(walls: np.ndarray, seed_rows: list[tuple[int, np.ndarray]]) -> np.ndarray:
    """Each cell labelled by the seed cell nearest to it along paths that cross no wall (a
    wavefront from every labelled seed cell at once, one cell per step, rows before columns on a
    tie); cells no path reaches (walls, closed pieces no seed line crosses) take the label of the
    nearest labelled cell. A piece whose walls leak (a curve's stretch where another mesh grazes
    first, or an untraced boundary) thus keeps the labels of its own seed cells near them
    instead of one label for all of it."""
    unknown = REGION_CODES[UNKNOWN]
    codes = np.full(walls.shape, unknown)
    for i, labels in seed_rows:
        known = (labels != unknown) & ~walls[i]
        codes[i, known] = labels[known]
    open_cells = ~walls
    while True:
        todo = open_cells & (codes == unknown)
        if not todo.any():
            break
        grown = codes.copy()
        for axis, shift in ((0, 1), (0, -1), (1, 1), (1, -1)):
            near = np.roll(codes, shift, axis=axis)
            edge = [slice(None)] * 2
            edge[axis] = 0 if shift > 0 else -1
            near[tuple(edge)] = unknown  # no wrap-around
            take = (grown == unknown) & todo & (near != unknown)
            grown[take] = near[take]
        if np.array_equal(grown, codes):
            break
        codes = grown
    known = codes != unknown
    if known.any() and not known.all():
        _, (ii, jj) = ndimage.distance_transform_edt(~known, return_indices=True)
        codes = codes[ii, jj]
    return codes


def label_regions(
    boundaries: list[Boundary],
    seeds: list[SeedLine],
    omega_range: tuple[float, float],
    p_span: float,
    half_backlash: Callable[[float], np.ndarray],
    shape: tuple[int, int] = (120, 200),
) -> RegionRaster:
    """The region raster (shape = (n_p, n_omega)) of the traced boundaries and seed lines;
    half_backlash(p): b/2 per mesh (m) at the scaled p (a seed line's regimes are its own
    design's: the backlash may be the varied field)."""
    n_p, n_om = shape
    d_om = (omega_range[1] - omega_range[0]) / n_om
    omega = omega_range[0] + d_om * (np.arange(n_om) + 0.5)
    p = p_span * (np.arange(n_p) + 0.5) / n_p
    regime_rows, multiplicity_rows = [], []
    for line in seeds:
        i = int(np.clip(round(line.p / p_span * n_p - 0.5), 0, n_p - 1))
        regime, counted = line_labels(line, omega, half_backlash(line.p))
        regime_rows.append((i, regime))
        multiplicity_rows.append((i, counted))
    walls_of, doubling, folds = region_curves(boundaries)
    # the mildest regime changes where a branch impacts (grazing) or ends (fold)
    walls = _walls(walls_of, omega, p)
    regime = _layer(walls, regime_rows)
    codes = regime.copy()
    for i, row in enumerate(p):
        codes[i, period_2_row(doubling, row, omega)] = REGION_CODES[PERIOD_2]
    nearest = [min(multiplicity_rows, key=lambda r: abs(r[0] - i), default=(0, None))[1] for i in range(n_p)]
    double = np.array([double_valued_row(folds, row, omega, nearest[i]) for i, row in enumerate(p)])
    # a row through the vertex where a fold curve turns may miscount one crossing: a
    # double-valued cell needs a double-valued neighbour row (streaks one row thick are dropped)
    neighbour = np.zeros_like(double)
    neighbour[1:] |= double[:-1]
    neighbour[:-1] |= double[1:]
    codes[double & neighbour] = REGION_CODES[DOUBLE_VALUED]
    return RegionRaster(omega, p, codes, regime, walls)


def region_curves(boundaries: list[Boundary]) -> tuple[list[Boundary], list[Boundary], list[Boundary]]:
    """(walls of the regime layer: grazing and fold curves, period-doubling curves, fold curves
    that carry their sides)."""
    grazing = [b for b in boundaries if b.kind == GRAZING]
    doubling = [b for b in boundaries if b.kind == PERIOD_DOUBLING]
    folds = [b for b in boundaries if b.kind == FOLD and b.sides is not None]
    return grazing + folds, doubling, folds


def period_2_row(doubling: list[Boundary], p: float, omega: np.ndarray) -> np.ndarray:
    """Cells of the line p inside a period-2 tongue: between each pair (in Omega order) of its
    period-doubling crossings."""
    inside = np.zeros(omega.size, bool)
    xs = sorted(x for b in doubling for x in crossings_of(b, p))
    for lo, hi in zip(xs[0::2], xs[1::2]):
        inside |= (omega >= lo) & (omega <= hi)
    return inside


def fold_steps(folds: list[Boundary], p: float) -> list[tuple[float, int, int]]:
    """(Omega, change of the solution count, curve index) of each fold crossing of the line p."""
    steps = []
    for n, b in enumerate(folds):
        for k, x in segment_crossings(b, p):
            f = (p - b.p[k]) / (b.p[k + 1] - b.p[k])
            side = b.sides[k] if f < 0.5 else b.sides[k + 1]
            steps.append((x, 2 * int(side), n))
    return sorted(steps)


def multiplicity(steps: list[tuple[float, int, int]], omega: np.ndarray) -> np.ndarray:
    """Period-1 solutions at each Omega of a line, counted from one at the box's low-Omega edge
    across the fold crossings ``fold_steps``; the running count is kept at one or more."""
    count = np.ones(omega.size, int)
    running, start = 1, 0
    for at, change, _ in steps:
        j = int(np.searchsorted(omega, at))
        count[start:j] = running
        running = max(1, running + change)
        start = j
    count[start:] = running
    return count


def double_valued_row(
    folds: list[Boundary], p: float, omega: np.ndarray, seed: np.ndarray | None
) -> np.ndarray:
    """Cells of the line p with three or more solutions, each run of them kept when the fold
    curves crossing it (its bounds included) each cross it as often each way (wedges), or when
    the nearest seed line's own count (``seed``, multiplicity codes) is double-valued over
    SEED_CONFIRMS of it: a fold that was not traced (beyond a stalled end) would otherwise
    leave the count high up to the next fold."""
    steps = fold_steps(folds, p)
    high = multiplicity(steps, omega) >= 3
    out = np.zeros(omega.size, bool)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], high.astype(int), [0]])))
    for j0, j1 in zip(edges[0::2], edges[1::2]):
        opened = [at for at, change, _ in steps if change > 0 and at <= omega[j0]]
        closed = [at for at, change, _ in steps if change < 0 and at >= omega[j1 - 1]]
        wedge = False
        if opened and closed:  # every curve crossing in the run comes back: wedges only
            inside = [(change, n) for at, change, n in steps if opened[-1] <= at <= closed[0]]
            balance: dict[int, int] = {}
            for change, n in inside:
                balance[n] = balance.get(n, 0) + change
            wedge = not any(balance.values())
        confirmed = seed is not None and np.mean(seed[j0:j1] == REGION_CODES[DOUBLE_VALUED]) >= SEED_CONFIRMS
        out[j0:j1] = wedge or confirmed
    return out


def segment_crossings(boundary: Boundary, p: float) -> list[tuple[int, float]]:
    """(segment, Omega) where the boundary's polyline crosses the line p (linear between its
    points; half-open in p, so a vertex on the line counts once)."""
    out = []
    ps, om = boundary.p, boundary.omega
    for k in range(len(ps) - 1):
        if min(ps[k], ps[k + 1]) <= p < max(ps[k], ps[k + 1]):
            f = (p - ps[k]) / (ps[k + 1] - ps[k])
            out.append((k, float(om[k] + f * (om[k + 1] - om[k]))))
    return out


def crossings_of(boundary: Boundary, p: float) -> list[float]:
    """Omega where the boundary's polyline crosses the line p (linear between its points)."""
    return sorted(x for _, x in segment_crossings(boundary, p))
