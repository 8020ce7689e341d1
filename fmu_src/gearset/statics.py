"""Static equilibrium of the mean load: G^T k_m f(G q - e_m) + K_s q = T_m (no backlash-free
assumption: the dead zone is honoured). Solved in the elastic subspace, so rigid-body modes are
left at zero rotation."""

from __future__ import annotations

import numpy as np

from .assembly import GearSystem
from .element import mesh_element_array
from .errors import SimulationError


def _elastic_force(system: GearSystem, delta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mesh forces (N) and d force / d delta (N/m) at rest: mean stiffness, no deflection rate."""
    force, slope, _ = mesh_element_array(
        delta, 0.0, system.mean_stiffness, system.damping, system.half_backlash, system.contact_damping
    )
    return force, slope


def static_equilibrium(system: GearSystem, max_iterations: int = 50) -> np.ndarray:
    """Rotations q (rad) in static equilibrium under the mean torques and mean TE."""
    g, km, hb, em = system.mesh_matrix, system.mean_stiffness, system.half_backlash, system.te_mean
    e_basis = system.elastic_basis
    ks = np.diag(system.support_stiffness)
    t = system.torque_mean
    k_full = e_basis.T @ system.mean_stiffness_matrix() @ e_basis
    rhs_lin = e_basis.T @ (t + g.T @ (km * em))
    a = np.linalg.solve(k_full, rhs_lin)
    # Guess the contact side from the backlash-free solution, then shift by half the backlash.
    delta_lin = g @ e_basis @ a - em
    force_lin = km * delta_lin
    shift = np.sign(force_lin) * hb * (np.abs(force_lin) > 1e-12 * max(1.0, np.abs(force_lin).max()))
    a = a + np.linalg.lstsq(g @ e_basis, shift, rcond=None)[0]
    for _ in range(max_iterations):
        q = e_basis @ a
        force, slope = _elastic_force(system, g @ q - em)
        residual = e_basis.T @ (t - g.T @ force - ks @ q)
        jac = e_basis.T @ (g.T @ (slope[:, None] * g) + ks) @ e_basis
        step = np.linalg.lstsq(jac, residual, rcond=None)[0]
        a = a + step
        if np.linalg.norm(step) <= 1e-13 * max(1.0, np.linalg.norm(a)):
            break
    else:
        raise SimulationError(f"static equilibrium did not converge in {max_iterations} iterations")
    q = e_basis @ a
    force, _ = _elastic_force(system, g @ q - em)
    residual = e_basis.T @ (t - g.T @ force - ks @ q)
    scale = max(1.0, float(np.abs(t).max()))
    if np.abs(residual).max() > 1e-6 * scale:
        raise SimulationError(
            f"static equilibrium residual {np.abs(residual).max():.3g} N m: the mean load has no "
            "static solution (check the torques against the kinematics)"
        )
    return q
