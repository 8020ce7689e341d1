"""Regions of the map: the plane cut by the boundaries, labelled from the seed lines and the curves.

Impact regime: a raster over the (Omega, p) box is split along the grazing curves (drawn into
it as walls) into connected pieces; each piece takes the regime most of the seed-line cells
inside it carry, a cell's regime being the mildest among the period-1 solutions there (the
grazing curve of a branch separates where that branch impacts). Pieces no seed line crosses
take the label of the nearest labelled cell.

Double-valued and period-2 are then laid over it, row by row, between pairs of crossings of the
fold (period-doubling) curves with the row: the two crossings of one curve that turns at a
cusp bound its wedge; the crossings left over pair in Omega order.
"""

from __future__ import annotations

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
_REGIME_NAMES = {v: k for k, v in REGIME_CODES.items()}


@dataclass(frozen=True, eq=False)
class RegionRaster:
    """omega (n_omega), p (n_p, scaled) cell centres; codes (n_p x n_omega) REGION_CODES."""

    omega: np.ndarray
    p: np.ndarray
    codes: np.ndarray

    def label_at(self, omega: float, p: float) -> str:
        i = int(np.argmin(np.abs(self.p - p)))
        j = int(np.argmin(np.abs(self.omega - omega)))
        return {v: k for k, v in REGION_CODES.items()}[int(self.codes[i, j])]


def line_labels(line: SeedLine, omegas: np.ndarray, half_backlash: np.ndarray) -> np.ndarray:
    """REGION_CODES along a seed line at the given Omegas (UNKNOWN where no solution is)."""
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
    out = np.full(omegas.size, REGION_CODES[UNKNOWN])
    for k, sols in enumerate(solutions):
        if not sols:
            continue
        known = all(s is not None for _, s in sols)
        stable = [c for c, s in sols if s]
        if known and not stable and doubling:
            out[k] = REGION_CODES[PERIOD_2]
        else:
            code = min(stable) if (known and stable) else min(c for c, _ in sols)
            out[k] = REGION_CODES[_REGIME_NAMES[code]]
    return out


def _walls(boundaries: list[Boundary], omega: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Cells the boundaries pass through (each segment sampled at a quarter cell)."""
    walls = np.zeros((p.size, omega.size), bool)
    d_om, d_p = omega[1] - omega[0], p[1] - p[0]
    for b in boundaries:
        for k in range(len(b.omega) - 1):
            n = int(max(abs(b.omega[k + 1] - b.omega[k]) / d_om, abs(b.p[k + 1] - b.p[k]) / d_p) * 4) + 2
            f = np.linspace(0.0, 1.0, n)
            om = b.omega[k] + f * (b.omega[k + 1] - b.omega[k])
            pp = b.p[k] + f * (b.p[k + 1] - b.p[k])
            j = np.clip(np.round((om - omega[0]) / d_om).astype(int), 0, omega.size - 1)
            i = np.clip(np.round((pp - p[0]) / d_p).astype(int), 0, p.size - 1)
            walls[i, j] = True
    return walls


def label_regions(
    boundaries: list[Boundary],
    seeds: list[SeedLine],
    omega_range: tuple[float, float],
    p_span: float,
    half_backlash: np.ndarray,
    shape: tuple[int, int] = (120, 200),
) -> RegionRaster:
    """The region raster (shape = (n_p, n_omega)) of the traced boundaries and seed lines."""
    n_p, n_om = shape
    d_om = (omega_range[1] - omega_range[0]) / n_om
    omega = omega_range[0] + d_om * (np.arange(n_om) + 0.5)
    p = p_span * (np.arange(n_p) + 0.5) / n_p
    walls = _walls([b for b in boundaries if b.kind == GRAZING], omega, p)
    pieces, count = ndimage.label(~walls)
    votes: dict[int, dict[int, int]] = {}
    seed_cells = np.full((n_p, n_om), REGION_CODES[UNKNOWN])
    for line in seeds:
        i = int(np.clip(round(line.p / p_span * n_p - 0.5), 0, n_p - 1))
        labels = line_labels(line, omega, half_backlash)
        seed_cells[i] = labels
        for j, code in enumerate(labels):
            if code != REGION_CODES[UNKNOWN] and pieces[i, j]:
                piece = votes.setdefault(int(pieces[i, j]), {})
                piece[int(code)] = piece.get(int(code), 0) + 1
    codes = np.full((n_p, n_om), REGION_CODES[UNKNOWN])
    for piece, tally in votes.items():
        codes[pieces == piece] = max(tally, key=tally.get)
    known = codes != REGION_CODES[UNKNOWN]
    if known.any() and not known.all():
        _, (ii, jj) = ndimage.distance_transform_edt(~known, return_indices=True)
        codes = codes[ii, jj]
    for kind, label in ((FOLD, DOUBLE_VALUED), (PERIOD_DOUBLING, PERIOD_2)):
        curves = [b for b in boundaries if b.kind == kind]
        for i, row in enumerate(p):
            for lo, hi in _pairs(curves, row):
                codes[i, (omega >= lo) & (omega <= hi)] = REGION_CODES[label]
    return RegionRaster(omega, p, codes)


def crossings(boundary: Boundary, p: float) -> list[float]:
    """Omega where the boundary's polyline crosses the line p (linear between its points)."""
    out = []
    ps, om = boundary.p, boundary.omega
    for k in range(len(ps) - 1):
        if (ps[k] - p) * (ps[k + 1] - p) <= 0 and ps[k] != ps[k + 1]:
            f = (p - ps[k]) / (ps[k + 1] - ps[k])
            out.append(float(om[k] + f * (om[k + 1] - om[k])))
    return sorted(out)


def _pairs(curves: list[Boundary], p: float) -> list[tuple[float, float]]:
    """Omega intervals bounded by the curves on the line p: a curve crossing it an even number of
    times pairs its own crossings; single crossings of the rest pair in Omega order."""
    pairs, loose = [], []
    for c in curves:
        xs = crossings(c, p)
        if len(xs) % 2 == 0:
            pairs += list(zip(xs[0::2], xs[1::2]))
        else:
            loose += xs
    loose.sort()
    return pairs + list(zip(loose[0::2], loose[1::2]))
