"""The numbers of an assembled system that need dense linear algebra, as compiled code: the
rigid-body and elastic bases, the highest natural frequency (the step bound) and the static
equilibrium of the mean load. GearSystem, the statics and the linear analysis call them through
one compiled entry point (``system_numbers``), and the co-simulation set-up (gearset.cosim_setup)
calls them directly, so the in-process model and the native FMU compute them once, the same way.
All linear algebra is exact_linalg's: the same bits on every machine.
"""

from __future__ import annotations

import math

import numpy as np

from . import exact_linalg as L
from .element import mesh_element
from .jit import register_jitable, setup_entry

#: Singular values below this fraction of the largest count as zero (rigid-body modes).
NULL_TOLERANCE = 1e-10
#: the largest residual a static solution may keep, relative to the largest torque (>= 1 N m)
STATIC_TOLERANCE = 1e-6


@register_jitable
def rigid_modes_of(mesh_matrix, support_stiffness):
    """Orthonormal basis (n x r) of the rigid-body modes: null space of [G; sqrt(K_s)]."""
    m, n = mesh_matrix.shape
    stacked = np.zeros((m + n, n))
    for k in range(m):  # an explicit copy: a slice assignment's shape check builds its message at run time
        for j in range(n):
            stacked[k, j] = mesh_matrix[k, j]
    for i in range(n):
        stacked[m + i, i] = math.sqrt(support_stiffness[i])
    return L.null_space(stacked, NULL_TOLERANCE)


@register_jitable
def elastic_basis_of(rigid, mass):
    """Orthonormal basis (n x (n - r)) of the elastic subspace: the M-orthogonal complement of
    the rigid-body modes ``rigid`` (n x r), so elastic and rigid-body motion decouple exactly."""
    if rigid.shape[1] == 0:
        return np.eye(mass.shape[0])
    return L.null_space(L.matmul(rigid.T.copy(), mass), -1.0)


@register_jitable
def kinematic_speeds_of(rigid, reference, speed):
    """The single rigid-body mode's speeds (rad/s per coordinate) scaled so that coordinate
    ``reference`` turns at ``speed`` (see ``kinematic_speeds``)."""
    v = rigid[:, 0].copy()
    return v * (speed / v[reference])


@register_jitable
def elastic_eigenproblem_of(mass, mesh_matrix, mean_stiffness, support_stiffness, elastic_basis):
    """(w^2 in (rad/s)^2, ascending; mode vectors in the elastic coordinates, X^T M_e X = I) of
    K phi = w^2 M phi on the elastic subspace E: K_e = E^T K E, M_e = E^T M E, with
    K = G^T diag(k_m) G + K_s."""
    e = elastic_basis
    k_mean = stiffness_matrix_of(mesh_matrix, mean_stiffness, support_stiffness)
    et = e.T.copy()
    return L.generalized_sym_eig(L.matmul(L.matmul(et, k_mean), e), L.matmul(L.matmul(et, mass), e))


@register_jitable
def highest_natural_frequency_of(mass, mesh_matrix, mean_stiffness, support_stiffness, elastic_basis):
    """Largest natural frequency (rad/s) of the elastic eigenproblem (see ``modes``)."""
    w2, _ = elastic_eigenproblem_of(mass, mesh_matrix, mean_stiffness, support_stiffness, elastic_basis)
    return math.sqrt(max(_largest(w2), 0.0))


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
    g, em, km, c, hb, contact, t, ks, e, sk = s
    q = L.matvec(e, a)
    force = _mesh_forces(g, em, km, c, hb, contact, q)[0]
    elastic = L.fsum(force * force / km)
    return 0.5 * elastic + 0.5 * L.dot(q, L.matvec(ks, q)) - L.dot(t, q)


@register_jitable
def _energy_residual(s, a):
    g, em, km, c, hb, contact, t, ks, e, sk = s
    q = L.matvec(e, a)
    force = _mesh_forces(g, em, km, c, hb, contact, q)[0]
    return L.matvec(e.T.copy(), t - L.matvec(g.T.copy(), force) - L.matvec(ks, q))


@register_jitable
def _energy_hessian(s, a):
    g, em, km, c, hb, contact, t, ks, e, sk = s
    slope = _mesh_forces(g, em, km, c, hb, contact, L.matvec(e, a))[1]
    inner = stiffness_matrix_of(g, slope, sk)
    return L.matmul(L.matmul(e.T.copy(), inner), e)


@register_jitable
def stiffness_matrix_of(mesh_matrix, mesh_stiffness, support_stiffness):
    """G^T diag(k) G + K_s, N m/rad: the stiffness of meshes of stiffness ``mesh_stiffness`` (N/m
    per mesh: k_m, or a mesh's slope dF/d delta) and the supports (N m/rad per coordinate)."""
    g = mesh_matrix
    weighted = np.empty_like(g)
    for k in range(g.shape[0]):
        for j in range(g.shape[1]):
            weighted[k, j] = mesh_stiffness[k] * g[k, j]
    return L.matmul(g.T.copy(), weighted) + np.diag(support_stiffness)


@register_jitable
def _largest(x) -> float:
    """The largest entry of the 1-D ``x`` (a loop: the array method reshapes through numba's
    run-time library)."""
    top = x[0]
    for v in x:
        top = max(top, v)
    return top


@register_jitable
def _max_abs(x) -> float:
    """The largest magnitude in the 1-D ``x``."""
    top = 0.0
    for v in x:
        top = max(top, abs(v))
    return top


@register_jitable
def _max_abs_matrix(x) -> float:
    """The largest magnitude in the 2-D ``x``."""
    top = 0.0
    for row in x:
        top = max(top, _max_abs(row))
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
    s = (g, em, km, c, hb, contact, t, ks, e, support_stiffness)
    k_mean = stiffness_matrix_of(g, km, support_stiffness)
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
    mu = 1e-9 * max(1.0, _max_abs_matrix(hessian))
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


@register_jitable
def system_numbers(mass, mesh_matrix, mean_stiffness, damping, half_backlash, contact, te_mean, torque_mean,
                   support_stiffness, statics):  # fmt: skip
    """(rigid-body modes, elastic basis, the elastic eigenproblem's w^2 and vectors, static
    rotations q rad, the statics' largest residual N m) of an assembled system's arrays; with
    ``statics`` off, q is empty and the residual 0."""
    rigid = rigid_modes_of(mesh_matrix, support_stiffness)
    e = elastic_basis_of(rigid, mass)
    w2, vectors = elastic_eigenproblem_of(mass, mesh_matrix, mean_stiffness, support_stiffness, e)
    if not statics:
        return rigid, e, w2, vectors, np.zeros(0), 0.0
    q, residual = static_equilibrium_arrays(
        mesh_matrix,
        mean_stiffness,
        damping,
        half_backlash,
        contact,
        te_mean,
        torque_mean,
        support_stiffness,
        e,
        50,
    )
    return rigid, e, w2, vectors, q, residual


#: the numbers as Python calls them (one compiled entry point)
compiled_system_numbers = setup_entry(system_numbers, pure=True)
