"""Augmented systems whose solution curves in (Omega, p) are the boundaries of a rattle map.

Both are Problems (``problem.py``) in the unknowns y and the parameter lam = p (scaled, see
``family``), so the mechanics-free pseudo-arclength continuation traces them as it traces a
frequency response, turning points in p included.

Grazing (contact loss): y = [x, Omega], R(x, Omega, p) = 0 and
    g = min_t s delta_j(t) - level = 0   (in b_d),
with s the sign of mesh j's mean deflection (its driving flank) and level = +b/2 (the driving
flank opens: single-sided onset) or -b/2 (the back flank is reached: double-sided onset). The
minimum is found on the time samples of the harmonic balance and refined by parabolic
interpolation of the Fourier series around the smallest sample; since d delta / dt = 0 there,
dg/dx is d delta_j / dx at the fixed minimising phase (envelope theorem), analytic.

Fold: y = [x, v, Omega], R = 0, R_x v = 0, |v|^2 = 1 (the standard extended system). The
second-derivative block d(R_x v)/dx is a difference of R_x along v: the symmetry of
the second derivatives makes sum_j R_i,jk v_j = d/dh [R_x(x + h v)]_ik, one pair of Jacobians
instead of one per unknown. At a cusp the fold curve turns in p (dp/ds changes sign) and the
augmented system stays regular, so continuation passes through the cusp onto the other fold.

Period doubling is not an augmented system here (see ``harness.maps.doubling``): the multiplier
comes from integrating the variational equation (``GearHarmonicBalance.monodromy``), which has
no analytic derivative in x; an augmented system would need finite differences of an
eigenvalue of a time integration in every unknown. Localising the crossing of -1 on a family of
one-parameter branches reuses the validated monodromy and localisation unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from harness.hbm.family import DesignFamily
from harness.hbm.problem import Linearisation

DRIVE_FLANK_OPENS = "single_sided_onset"
BACK_FLANK_REACHED = "double_sided_onset"
GRAZING_KINDS = (DRIVE_FLANK_OPENS, BACK_FLANK_REACHED)
#: parabolic refinements of the minimising phase (each shrinks the bracket eightfold)
MINIMUM_REFINEMENTS = 6
#: central-difference step of R_x along v and in Omega (scaled units)
SECOND_DERIVATIVE_STEP = 1e-6


@dataclass(frozen=True)
class Minimum:
    """min over the period of s delta_j: value (m) and base phase (rad) where it is reached."""

    value: float
    phase: float


def flank_sign(family: DesignFamily, x: np.ndarray, omega: float, p: float, mesh: int) -> float:
    """+1 if mesh ``mesh`` is driven on its positive flank (mean deflection > 0), else -1."""
    delta = family.deflection(x, omega, p, family.reference.basis.phases)[:, mesh]
    return 1.0 if float(np.mean(delta)) >= 0.0 else -1.0


def deflection_minimum(
    family: DesignFamily, x: np.ndarray, omega: float, p: float, mesh: int, sign: float
) -> Minimum:
    """The smallest s delta_mesh over one period: smallest time sample, then parabolas through
    three phases around it, the spacing shrinking eightfold each time."""
    phases = family.reference.basis.phases
    values = sign * family.deflection(x, omega, p, phases)[:, mesh]
    k = int(np.argmin(values))
    theta, h = float(phases[k]), float(phases[1] - phases[0])
    best = float(values[k])
    for _ in range(MINIMUM_REFINEMENTS):
        trial = np.array([theta - h, theta, theta + h])
        f = sign * family.deflection(x, omega, p, trial)[:, mesh]
        curvature = f[0] - 2.0 * f[1] + f[2]
        shift = 0.5 * h * (f[0] - f[2]) / curvature if curvature > 0 else 0.0
        theta += float(np.clip(shift, -h, h))
        h /= 8.0
        best = float(sign * family.deflection(x, omega, p, np.array([theta]))[0, mesh])
    return Minimum(best, theta % (2.0 * math.pi))


class GrazingSystem:
    """R = 0 and min_t s delta_j(t) = level, unknowns [x, Omega], parameter p (scaled)."""

    def __init__(self, family: DesignFamily, mesh: int, kind: str, sign: float) -> None:
        if kind not in GRAZING_KINDS:
            raise ValueError(f"unknown grazing kind {kind!r}; choose from {', '.join(GRAZING_KINDS)}")
        self.family, self.mesh, self.kind, self.sign = family, mesh, kind, float(sign)

    @property
    def size(self) -> int:
        return self.family.size + 1

    def level(self, p: float) -> float:
        """The gap edge the minimum must reach, m."""
        hb = float(self.family.half_backlash(p)[self.mesh])
        return hb if self.kind == DRIVE_FLANK_OPENS else -hb

    def margin(self, x: np.ndarray, omega: float, p: float) -> tuple[float, float]:
        """(g in b_d, minimising phase): positive while the edge is not reached."""
        m = deflection_minimum(self.family, x, omega, p, self.mesh, self.sign)
        return (m.value - self.level(p)) / self.family.length(), m.phase

    def linearise(self, y: np.ndarray, lam: float) -> Linearisation:
        fam = self.family
        x, omega = y[:-1], float(y[-1])
        lin = fam.linearise(x, omega, lam)
        g, phase = self.margin(x, omega, lam)
        g_x = self.sign * fam.deflection_gradient(lam, self.mesh, phase) / fam.length()
        p_q, h = fam.derivative_base(lam)
        g_p = (self.margin(x, omega, p_q + h)[0] - self.margin(x, omega, p_q)[0]) / h
        # delta does not depend on Omega at fixed coefficients (only its rate does): g_Omega = 0
        jac = np.block([[lin.jacobian, lin.parameter_derivative[:, None]], [g_x[None, :], np.zeros((1, 1))]])
        dp = np.append(fam.parameter_derivative(x, omega, lam), g_p)
        return Linearisation(np.append(lin.residual, g), jac, dp)

    def residual(self, y: np.ndarray, lam: float) -> np.ndarray:
        x, omega = y[:-1], float(y[-1])
        return np.append(self.family.residual(x, omega, lam), self.margin(x, omega, lam)[0])


class FoldSystem:
    """R = 0, R_x v = 0, |v|^2 = 1, unknowns [x, v, Omega], parameter p (scaled)."""

    def __init__(self, family: DesignFamily) -> None:
        self.family = family

    @property
    def size(self) -> int:
        return 2 * self.family.size + 1

    def split(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        n = self.family.size
        return y[:n], y[n : 2 * n], float(y[-1])

    def linearise(self, y: np.ndarray, lam: float) -> Linearisation:
        # forward differences: the Jacobian only steers Newton (the residual is exact) and
        # sets the tangent, so O(h) = 1e-6 is ample and costs 5 linearisations instead of 7, at two
        # new problems fewer per iterate
        fam, h = self.family, SECOND_DERIVATIVE_STEP
        x, v, omega = self.split(y)
        n = x.size
        lin = fam.linearise(x, omega, lam)
        j = lin.jacobian
        jv = j @ v
        jv_x = (fam.linearise(x + h * v, omega, lam).jacobian - j) / h
        jv_omega = (fam.linearise(x, omega + h, lam).jacobian @ v - jv) / h
        p_q, hp = fam.derivative_base(lam)
        lin_q, lin_p = fam.linearise(x, omega, p_q), fam.linearise(x, omega, p_q + hp)
        r_p = (lin_p.residual - lin_q.residual) / hp
        jv_p = (lin_p.jacobian - lin_q.jacobian) @ v / hp
        zeros = np.zeros((n, n))
        jac = np.block(
            [
                [j, zeros, lin.parameter_derivative[:, None]],
                [jv_x, j, jv_omega[:, None]],
                [np.zeros((1, n)), 2.0 * v[None, :], np.zeros((1, 1))],
            ]
        )
        residual = np.concatenate([lin.residual, jv, [v @ v - 1.0]])
        return Linearisation(residual, jac, np.concatenate([r_p, jv_p, [0.0]]))

    def residual(self, y: np.ndarray, lam: float) -> np.ndarray:
        x, v, omega = self.split(y)
        lin = self.family.linearise(x, omega, lam)
        return np.concatenate([lin.residual, lin.jacobian @ v, [v @ v - 1.0]])


def null_vector(jacobian: np.ndarray) -> np.ndarray:
    """Unit right singular vector of the smallest singular value (the fold's v)."""
    return np.linalg.svd(jacobian)[2][-1]


def fold_side(family: DesignFamily, y: np.ndarray, p: float) -> float:
    """On which side in Omega of the fold y = [x, v, Omega] the two solutions lie: +1 larger,
    -1 smaller. Near the fold w^T R_xx[v, v] s^2 / 2 + w^T R_Omega dOmega = 0 (w the left null
    vector), so the solutions exist where dOmega has the sign of -(w^T R_xx[v, v])(w^T R_Omega);
    R_xx[v, v] by a difference of R_x along v. It flips at a cusp."""
    n = family.size
    x, v, omega = y[:n], y[n : 2 * n], float(y[-1])
    h = SECOND_DERIVATIVE_STEP
    lin = family.linearise(x, omega, p)
    w = np.linalg.svd(lin.jacobian)[0][:, -1]
    curvature = float(w @ ((family.linearise(x + h * v, omega, p).jacobian - lin.jacobian) @ v) / h)
    return -float(np.sign(curvature * float(w @ lin.parameter_derivative))) or 1.0
