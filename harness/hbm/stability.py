"""Floquet multipliers of a periodic solution from its monodromy matrix, and detection of
folds, period doubling and Neimark-Sacker points along a branch. Mechanics-free.

The multipliers are the eigenvalues of the monodromy matrix, so each one is counted once and
a real multiplier stays real: a period doubling shows as a real multiplier leaving the unit
circle through -1, a fold through +1, a Neimark-Sacker point as a complex pair. (Hill's method
returns every exponent repeated at lambda + i k w and needs a selection, which fails exactly at
a period doubling, where two copies tie at Im lambda = +-w/2.)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from harness.hbm.problem import Monodromy

#: A multiplier counts as unstable above 1 + this (the monodromy's integration error is smaller).
MULTIPLIER_TOLERANCE = 1e-6

FOLD = "fold"
PERIOD_DOUBLING = "period_doubling"
NEIMARK_SACKER = "neimark_sacker"


@dataclass(frozen=True, eq=False)
class Floquet:
    """exponents: kept Floquet exponents (1/time unit of the problem). multipliers: exp(lambda T).
    max_modulus: largest |multiplier|. stable: max_modulus <= 1 + MULTIPLIER_TOLERANCE."""

    exponents: np.ndarray
    multipliers: np.ndarray
    max_modulus: float
    stable: bool

    @property
    def label(self) -> str:
        return "stable" if self.stable else "unstable"


def floquet(monodromy: Monodromy) -> Floquet:
    """Multipliers (eigenvalues of the monodromy matrix) and exponents log(mu) / T."""
    mult = np.linalg.eigvals(monodromy.matrix)
    with np.errstate(divide="ignore"):
        exps = np.log(mult.astype(complex)) / monodromy.period
    mod = float(np.abs(mult).max()) if mult.size else 0.0
    return Floquet(exps, mult, mod, mod <= 1.0 + MULTIPLIER_TOLERANCE)


@dataclass(frozen=True)
class Bifurcation:
    """kind: FOLD, PERIOD_DOUBLING or NEIMARK_SACKER. lam: localised parameter value.
    index: the point after which it lies (between index and the next point along the branch).
    branch / period: the branch it lies on and that branch's period; arclength: that of the
    point before it along the branch (set by the driver)."""

    kind: str
    lam: float
    index: int
    branch: int = 0
    period: int = 1
    arclength: float = float("nan")


def detect(
    lams: Sequence[float],
    tangents: Sequence[np.ndarray] | None,
    stability: Sequence[Floquet],
    arclengths: Sequence[float] | None = None,
) -> list[Bifurcation]:
    """Bifurcations between consecutive branch points.

    Folds: sign change of dlam/ds (the tangent's last component), localised at the vertex of the
    parabola lam(s) matching lam and dlam/ds at both ends. Period doubling / Neimark-Sacker: a
    real negative / complex multiplier crossing the unit circle, localised by linear
    interpolation of log|mu| of the crossing multiplier. (A real positive crossing is a fold,
    already found from the tangent.) Without tangents (a sweep) folds are not reported.
    """
    lam = np.asarray(lams, dtype=float)
    out: list[Bifurcation] = []
    n_fold = 0 if tangents is None or arclengths is None else len(lam) - 1
    dl = np.array([t[-1] for t in tangents]) if n_fold else np.zeros(0)
    s = np.asarray(arclengths, dtype=float) if n_fold else np.zeros(0)
    for i in range(n_fold):
        if dl[i] * dl[i + 1] < 0:
            h = s[i + 1] - s[i]
            out.append(Bifurcation(FOLD, float(lam[i] - dl[i] ** 2 * h / (2 * (dl[i + 1] - dl[i]))), i))
    for i in range(len(stability) - 1):
        a, b = stability[i], stability[i + 1]
        ua, ub = _unstable(a), _unstable(b)
        if ua == ub:
            continue
        crit = _critical(b if ub > ua else a)
        kind = _kind(crit)
        if kind == FOLD:
            continue
        other = b if ub < ua else a
        near = other.multipliers[np.argmin(np.abs(other.multipliers - crit))]
        la, lb = (np.log(np.abs(m)) for m in ((near, crit) if ub > ua else (crit, near)))
        frac = la / (la - lb) if la != lb else 0.5
        out.append(Bifurcation(kind, float(lam[i] + np.clip(frac, 0, 1) * (lam[i + 1] - lam[i])), i))
    return sorted(out, key=lambda b: b.index)


def _unstable(f: Floquet) -> int:
    return int(np.sum(np.abs(f.multipliers) > 1.0 + MULTIPLIER_TOLERANCE))


def _critical(f: Floquet) -> complex:
    """The unstable multiplier closest to the unit circle."""
    m = f.multipliers[np.abs(f.multipliers) > 1.0 + MULTIPLIER_TOLERANCE]
    return complex(m[np.argmin(np.abs(m))])


def _kind(mu: complex) -> str:
    if abs(mu.imag) > 1e-6 * abs(mu):
        return NEIMARK_SACKER
    return FOLD if mu.real > 0 else PERIOD_DOUBLING
