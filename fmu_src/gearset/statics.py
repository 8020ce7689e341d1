"""Static equilibrium of the mean load: G^T k_m f(G q - e_m) + K_s q = T_m (no backlash-free
assumption: the dead zone is honoured). Solved in the elastic subspace, so rigid-body modes are
left at zero rotation. All linear algebra is exact_linalg's, so the state is the same on
every machine; the same compiled code runs in process and in the native FMU.

The equilibrium minimises the potential energy V(q) = 1/2 sum k_m f(G q - e_m)^2 + 1/2 q^T K_s q
- T_m^T q, which is convex and piecewise quadratic (f is the dead zone). Newton's method from the
backlash-free guess usually finds it in a few steps. Where a mesh the guess put in contact is
really in its gap (or the reverse), Newton can stop with a residual: a member whose meshes are
all in their gaps has no stiffness, its Jacobian no row, and the step nothing to move it. Then a
regularised Newton step with a backtracking line search on V takes over, which decreases V at
every step and so ends at the minimum."""

from __future__ import annotations

import numpy as np

from . import exact_linalg as L
from .assembly import GearSystem
from .element import mesh_element
from .errors import SimulationError
from .jit import register_jitable, setup_entry


def static_equilibrium(system: GearSystem, max_iterations: int = 50) -> np.ndarray:
    """Rotations q (rad) in static equilibrium under the mean torques and mean TE."""
    q, residual = _static_equilibrium(
        system.mesh_matrix, system.mean_stiffness, system.damping, system.half_backlash,
        system.contact_damping, system.te_mean, system.torque_mean, system.support_stiffness,
        system.elastic_basis, max_iterations,
    )  # fmt: skip
    if residual > STATIC_TOLERANCE * max(1.0, float(np.abs(system.torque_mean).max())):
        raise SimulationError(STATIC_FAILURE.format(residual=residual))
    return q


#: the largest residual a static solution may keep, relative to the largest torque (>= 1 N m)
STATIC_TOLERANCE = 1e-6
STATIC_FAILURE = (
    "static equilibrium residual {residual:.3g} N m: the mean load has no static solution "
    "(check the torques against the kinematics)"
)


@register_jitable
def _mesh_forces(g, em, km, c, hb, contact, q):
    """Mesh forces at rest (no deflection rate) and their slopes at rotations ``q``."""
    delta = L.matvec(g, q) - em
    force, slope = np.empty(km.shape[0]), np.empty(km.shape[0])
    for k in range(km.shape[0]):
        force[k], slope[k], _ = mesh_element(delta[k], 0.0, km[k], c[k], hb[k], contact[k])
    return force, slope


@register_jitable
def _energy_value(s, a):
    g, em, km, c, hb, contact, t, ks, e = s
    q = L.matvec(e, a)
    force = _mesh_forces(g, em, km, c, hb, contact, q)[0]
    elastic = L.fsum(force * force / km)
    return 0.5 * elastic + 0.5 * L.dot(q, L.matvec(ks, q)) - L.dot(t, q)


@register_jitable
def _energy_residual(s, a):
    g, em, km, c, hb, contact, t, ks, e = s
    q = L.matvec(e, a)
    force = _mesh_forces(g, em, km, c, hb, contact, q)[0]
    return L.matvec(e.T.copy(), t - L.matvec(g.T.copy(), force) - L.matvec(ks, q))


@register_jitable
def _energy_hessian(s, a):
    g, em, km, c, hb, contact, t, ks, e = s
    slope = _mesh_forces(g, em, km, c, hb, contact, L.matvec(e, a))[1]
    weighted = np.empty_like(g)
    for k in range(g.shape[0]):
        for j in range(g.shape[1]):
            weighted[k, j] = slope[k] * g[k, j]
    inner = L.matmul(g.T.copy(), weighted) + ks
    return L.matmul(L.matmul(e.T.copy(), inner), e)


@register_jitable
def _max_abs(x) -> float:
    top = 0.0
    for v in x.ravel():
        top = max(top, abs(v))
    return top


@register_jitable
def static_equilibrium_arrays(
    g, km, c, hb, contact, em, t, support_stiffness, e, max_iterations
):  # fmt: skip
    """(q rad, the largest residual N m) of the static equilibrium of ``static_equilibrium``,
    from the GearSystem's arrays (mesh matrix, k_m, c, b/2, contact-damping flags, e_m, T_m,
    support stiffness) and its elastic basis ``e``. A residual above 1e-6 times the largest
    torque (at least 1 N m) means the mean load has no static solution."""
    n = g.shape[1]
    ks = np.zeros((n, n))
    for i in range(n):
        ks[i, i] = support_stiffness[i]
    s = (g, em, km, c, hb, contact, t, ks, e)
    weighted = np.empty_like(g)
    for k in range(g.shape[0]):
        for j in range(n):
            weighted[k, j] = km[k] * g[k, j]
    k_mean = L.matmul(g.T.copy(), weighted) + ks
    k_full = L.matmul(L.matmul(e.T.copy(), k_mean), e)
    rhs_lin = L.matvec(e.T.copy(), t + L.matvec(g.T.copy(), km * em))
    a = L.solve_vector(k_full, rhs_lin)
    # Guess the contact side from the backlash-free solution, then shift by half the backlash.
    g_e = L.matmul(g, e)
    force_lin = km * (L.matvec(g_e, a) - em)
    floor = 1e-12 * max(1.0, _max_abs(force_lin))
    shift = np.empty_like(force_lin)
    for k in range(force_lin.shape[0]):
        shift[k] = (np.sign(force_lin[k]) * hb[k]) * (1.0 if abs(force_lin[k]) > floor else 0.0)
    a = a + L.lstsq(g_e, shift, -1.0)
    scale = max(1.0, _max_abs(t))
    converged = False
    for _ in range(max_iterations):  # Newton
        step = L.lstsq(_energy_hessian(s, a), _energy_residual(s, a), -1.0)
        a = a + step
        if L.norm(step) <= 1e-13 * max(1.0, L.norm(a)):
            converged = True
            break
    if not converged or _max_abs(_energy_residual(s, a)) > STATIC_TOLERANCE * scale:
        a = _descent_arrays(s, a, 20 * max_iterations, 1e-9 * scale)
    return L.matvec(e, a), _max_abs(_energy_residual(s, a))


@register_jitable
def _descent_arrays(s, a, max_iterations, tolerance):
    """Regularised Newton with backtracking on V (see ``_descent``)."""
    hessian = _energy_hessian(s, a)
    mu = 1e-9 * max(1.0, _max_abs(hessian))
    for _ in range(max_iterations):
        residual = _energy_residual(s, a)
        if _max_abs(residual) <= tolerance:
            return a
        hessian = _energy_hessian(s, a)
        step = L.solve_vector(hessian + mu * np.eye(a.shape[0]), residual)
        v0, slope = _energy_value(s, a), L.dot(residual, step)
        f = 1.0
        while _energy_value(s, a + f * step) > v0 - 1e-4 * f * slope and f > 1e-30:
            f *= 0.5
        a = a + f * step
    return a


_static_equilibrium = setup_entry(static_equilibrium_arrays)
