"""Seed lines: one-parameter frequency responses at fixed p, where the boundaries start.

Each seed line is the harmonic-balance continuation over the Omega box at one value of p
(``harness.hbm.solve.frequency_response``). Its folds, grazing crossings and period doublings
are the starts of the two-parameter boundaries, and its points label the map's regions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gearset.regimes import REGIME_CODES, impact_regime
from harness.hbm.family import DesignFamily
from harness.hbm.output import PointRecord
from harness.hbm.solve import FrequencyResponse, ResponseOptions, frequency_response
from harness.hbm.stability import FOLD, PERIOD_DOUBLING
from harness.hbm.threads import single_threaded_blas


@dataclass(frozen=True, eq=False)
class SeedLine:
    """The frequency response at p (scaled). response: every point and bifurcation."""

    p: float
    response: FrequencyResponse

    def period_one(self) -> list[PointRecord]:
        return [r for r in self.response.converged() if r.period == 1]

    def folds(self) -> list[tuple[float, PointRecord]]:
        """(Omega, the point before it) of each fold on a period-1 branch."""
        recs = self.response.points
        return [
            (b.lam, recs[b.index]) for b in self.response.bifurcations if b.kind == FOLD and b.period == 1
        ]

    def doublings(self) -> list[float]:
        return sorted(
            b.lam for b in self.response.bifurcations if b.kind == PERIOD_DOUBLING and b.period == 1
        )


def seed_line(
    family: DesignFamily, p: float, omega_range: tuple[float, float], stability: bool, max_points: int
) -> SeedLine:
    from harness.hbm.options import ContinuationOptions

    opts = ResponseOptions(
        *omega_range,
        stability=stability,
        continuation=ContinuationOptions(max_points=max_points),
        max_branches=2,
    )
    with single_threaded_blas():
        return SeedLine(p, frequency_response(family.problem(p), opts))


def margins(rec: PointRecord, half_backlash: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Per mesh, min_t s delta - b/2 and min_t s delta + b/2 (in b_d), s the driving flank's sign:
    the distances to contact loss and to the back flank (negative once reached)."""
    m = rec.meshes
    sign = np.where(m.mean >= 0, 1.0, -1.0)
    low = np.where(sign > 0, m.minimum, -m.maximum)
    return (low - half_backlash) / length, (low + half_backlash) / length


def regime_code(rec: PointRecord, half_backlash: np.ndarray) -> int:
    """The most severe impact regime over the meshes (REGIME_CODES)."""
    m = rec.meshes
    return max(
        REGIME_CODES[impact_regime(a, b, h) if s >= 0 else impact_regime(-b, -a, h)]
        for a, b, h, s in zip(m.minimum, m.maximum, half_backlash, m.mean)
    )


def branch_pairs(line: SeedLine) -> list[tuple[PointRecord, PointRecord]]:
    """Consecutive converged period-1 points along each branch."""
    out = []
    for br in line.response.branches:
        if br.period != 1:
            continue
        recs = [line.response.points[i] for i in br.records]
        recs = [r for r in recs if r.converged]
        out += list(zip(recs[:-1], recs[1:]))
    return out
