"""Hill's method for the Floquet exponents of a harmonic-balance solution, and detection of
folds, period doubling and Neimark-Sacker points along a branch. Mechanics-free.

Selection of the exponents: the Hill eigenproblem (J + lambda D1 + lambda^2 D2) v = 0 of size
n (2H+1) returns every Floquet exponent repeated at lambda + i k w. We keep the 2 n_coordinates
eigenvalues with the smallest |Im lambda| (the standard choice closest to the real axis; e.g.
Moore 2005, Peletan et al. 2013). Multipliers are exp(lambda T), T = 2 pi / w.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .problem import HillMatrices

#: A multiplier counts as unstable above 1 + this (Hill truncation leaves small errors).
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


def floquet(h: HillMatrices) -> Floquet:
    """Floquet exponents and multipliers from the Hill matrices (first-order companion form)."""
    n = h.jacobian.shape[0]
    # eigenvalues only (no eigenvectors): this solve dominates the cost of a stable/unstable label
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -h.jacobian
    a[n:, n:] = -h.damping
    a[n:] = np.linalg.solve(h.mass, a[n:])
    lam = scipy.linalg.eigvals(a, overwrite_a=True, check_finite=False)
    keep = np.argsort(np.abs(lam.imag), kind="stable")[: 2 * h.n_coordinates]
    exps = lam[keep]
    mult = np.exp(exps * (2 * np.pi / h.frequency))
    mod = float(np.abs(mult).max())
    return Floquet(exps, mult, mod, mod <= 1.0 + MULTIPLIER_TOLERANCE)


@dataclass(frozen=True)
class Bifurcation:
    """kind: FOLD, PERIOD_DOUBLING or NEIMARK_SACKER. lam: localised parameter value.
    index: the branch point after which it lies (between index and index + 1)."""

    kind: str
    lam: float
    index: int


def detect(
    lams: Sequence[float], tangents: Sequence[np.ndarray] | None, stability: Sequence[Floquet],
    arclengths: Sequence[float] | None = None,
) -> list[Bifurcation]:  # fmt: skip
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
