"""Static equilibrium of the mean load: G^T k_m f(G q - e_m) + K_s q = T_m (no backlash-free
assumption: the dead zone is honoured). Solved in the elastic subspace, so rigid-body modes are
left at zero rotation. All linear algebra is exact_order's, so the state is the same on
every machine.

The equilibrium minimises the potential energy V(q) = 1/2 sum k_m f(G q - e_m)^2 + 1/2 q^T K_s q
- T_m^T q, which is convex and piecewise quadratic (f is the dead zone). Newton's method from the
backlash-free guess usually finds it in a few steps. Where a mesh the guess put in contact is
really in its gap (or the reverse), Newton can stop with a residual: a member whose meshes are
all in their gaps has no stiffness, its Jacobian no row, and the step nothing to move it. Then a
regularised Newton step with a backtracking line search on V takes over, which decreases V at
every step and so ends at the minimum."""

from __future__ import annotations

import math

import numpy as np

from . import exact_order as X
from .assembly import GearSystem
from .element import mesh_element_array
from .errors import SimulationError


class _Energy:
    """V, its residual -dV/da and its Hessian in the elastic coordinates a (q = E a). The mesh
    forces at rest (mean stiffness, no deflection rate) come from the mesh element: F = k_m f,
    so the elastic energy 1/2 k_m f^2 is F^2 / (2 k_m)."""

    def __init__(self, system: GearSystem) -> None:
        self.system = system
        self.g, self.km = system.mesh_matrix, system.mean_stiffness
        self.em, self.e, self.t = system.te_mean, system.elastic_basis, system.torque_mean
        self.ks = np.diag(system.support_stiffness)

    def _forces(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = self.system
        force, slope, _ = mesh_element_array(
            X.matvec(self.g, q) - self.em,
            0.0,
            s.mean_stiffness,
            s.damping,
            s.half_backlash,
            s.contact_damping,
        )
        return force, slope

    def value(self, a: np.ndarray) -> float:
        q = X.matvec(self.e, a)
        force = self._forces(q)[0]
        elastic = math.fsum(force * force / self.km)
        return 0.5 * elastic + 0.5 * X.dot(q, X.matvec(self.ks, q)) - X.dot(self.t, q)

    def residual(self, a: np.ndarray) -> np.ndarray:
        q = X.matvec(self.e, a)
        return X.matvec(self.e.T, self.t - X.matvec(self.g.T, self._forces(q)[0]) - X.matvec(self.ks, q))

    def hessian(self, a: np.ndarray) -> np.ndarray:
        slope = self._forces(X.matvec(self.e, a))[1]
        inner = X.matmul(self.g.T, slope[:, None] * self.g) + self.ks
        return X.matmul(X.matmul(self.e.T, inner), self.e)


def _newton(energy: _Energy, a: np.ndarray, max_iterations: int) -> tuple[np.ndarray, bool]:
    """Newton's method from ``a``: (a, whether its step became negligible)."""
    for _ in range(max_iterations):
        step = X.lstsq(energy.hessian(a), energy.residual(a))
        a = a + step
        if X.norm(step) <= 1e-13 * max(1.0, X.norm(a)):
            return a, True
    return a, False


def _descent(energy: _Energy, a: np.ndarray, max_iterations: int, tolerance: float) -> np.ndarray:
    """Regularised Newton with backtracking on V: a descent direction even where the Hessian
    is singular (mu scales with its largest entry), and V decreases at every accepted step."""
    hessian = energy.hessian(a)
    mu = 1e-9 * max(1.0, float(np.abs(hessian).max()))
    for _ in range(max_iterations):
        residual = energy.residual(a)
        if np.abs(residual).max() <= tolerance:
            return a
        hessian = energy.hessian(a)
        step = X.solve(hessian + mu * np.eye(len(a)), residual)
        v0, slope = energy.value(a), X.dot(residual, step)
        s = 1.0
        while energy.value(a + s * step) > v0 - 1e-4 * s * slope and s > 1e-30:
            s *= 0.5
        a = a + s * step
    return a


def static_equilibrium(system: GearSystem, max_iterations: int = 50) -> np.ndarray:
    """Rotations q (rad) in static equilibrium under the mean torques and mean TE."""
    g, km, hb, em = system.mesh_matrix, system.mean_stiffness, system.half_backlash, system.te_mean
    e_basis = system.elastic_basis
    t = system.torque_mean
    energy = _Energy(system)
    k_full = X.matmul(X.matmul(e_basis.T, system.mean_stiffness_matrix()), e_basis)
    rhs_lin = X.matvec(e_basis.T, t + X.matvec(g.T, km * em))
    a = X.solve(k_full, rhs_lin)
    # Guess the contact side from the backlash-free solution, then shift by half the backlash.
    g_e = X.matmul(g, e_basis)
    delta_lin = X.matvec(g_e, a) - em
    force_lin = km * delta_lin
    shift = np.sign(force_lin) * hb * (np.abs(force_lin) > 1e-12 * max(1.0, np.abs(force_lin).max()))
    a = a + X.lstsq(g_e, shift)
    scale = max(1.0, float(np.abs(t).max()))
    a, converged = _newton(energy, a, max_iterations)
    if not converged or np.abs(energy.residual(a)).max() > 1e-6 * scale:
        a = _descent(energy, a, 20 * max_iterations, 1e-9 * scale)
    residual = energy.residual(a)
    if np.abs(residual).max() > 1e-6 * scale:
        raise SimulationError(
            f"static equilibrium residual {np.abs(residual).max():.3g} N m: the mean load has no "
            "static solution (check the torques against the kinematics)"
        )
    return X.matvec(e_basis, a)
