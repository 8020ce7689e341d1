"""The variational equation of the equations of motion, for monodromy matrices.

Perturbations p = [dq, dq'] of a trajectory with prescribed mesh phase obey
p' = [dq', M^-1 (-K_s dq - C_s dq' - G^T (dF/d delta G dq + dF/d delta' G dq'))], with the mesh
force derivatives of ``element.mesh_element`` along the trajectory. The mesh phase does not
depend on the state, so its row of the Jacobian is zero and left out.
"""

from __future__ import annotations

import numpy as np

from .integrator import inverse_mass_row, mesh_dot, mesh_scatter, row_element
from .jit import register_jitable
from .layout import D_DOF, D_MESH, D_MINV, DOF_HARMONICS, KernelData, mesh_stiffness, n_harmonics, phase_basis


@register_jitable
def variational_rhs(
    phi: float,
    p: np.ndarray,
    delta: np.ndarray,
    rate: np.ndarray,
    d: KernelData,
    cos_b: np.ndarray,
    sin_b: np.ndarray,
    kd: np.ndarray,
    cd: np.ndarray,
    gen: np.ndarray,
    out: np.ndarray,
) -> None:
    """d/dt of perturbations p (2n x k columns of [dq, dq']) at mesh phase phi, where the
    trajectory's mesh deflections are ``delta`` (m) and their rates ``rate`` (m/s)."""
    n = d[D_MINV].shape[0]
    n_h = cos_b.shape[0]
    ksup = DOF_HARMONICS + 2 * n_h
    phase_basis(phi, cos_b, sin_b)
    for m in range(d[D_MESH].shape[0]):
        row = d[D_MESH][m]
        _, slope, damping = row_element(row, delta[m], rate[m], mesh_stiffness(row, cos_b, sin_b))
        kd[m] = slope
        cd[m] = damping
    for col in range(p.shape[1]):
        pc = p[:, col]
        for i in range(n):
            gen[i] = -d[D_DOF][i, ksup] * pc[i] - d[D_DOF][i, ksup + 1] * pc[n + i]
        for m in range(d[D_MESH].shape[0]):
            mesh_scatter(d, m, kd[m] * mesh_dot(d, m, pc, 0, 0.0) + cd[m] * mesh_dot(d, m, pc, n, 0.0), gen)
        for i in range(n):
            out[i, col] = pc[n + i]
            out[n + i, col] = inverse_mass_row(d, i, gen)


@register_jitable
def propagate_variations(
    p: np.ndarray, times: np.ndarray, delta: np.ndarray, rate: np.ndarray, omega: float, d: KernelData
) -> None:
    """Advance perturbations p (2n x k) in place along a trajectory with prescribed mesh phase
    phi = omega t: one RK4 step on each interval [times[i], times[i + 1]], with the trajectory's
    mesh deflections delta[i] and rates rate[i] (n_mesh each, at the interval's middle, say)
    choosing the mesh element's branch over the interval. Put every branch switch (contact, and
    for the contact damping model the damping limit) on an interval boundary: the derivatives
    are then smooth inside each interval and the result is fourth-order accurate."""
    n_h = n_harmonics(d)
    n_m = d[D_MESH].shape[0]
    cos_b = np.zeros(n_h)
    sin_b = np.zeros(n_h)
    kd = np.zeros(n_m)
    cd = np.zeros(n_m)
    gen = np.zeros(d[D_MINV].shape[0])
    k1 = np.zeros_like(p)
    k2 = np.zeros_like(p)
    k3 = np.zeros_like(p)
    k4 = np.zeros_like(p)
    tmp = np.zeros_like(p)
    rows, cols = p.shape
    for s in range(times.shape[0] - 1):
        t = times[s]
        dt = times[s + 1] - t
        x, xd = delta[s], rate[s]
        variational_rhs(omega * t, p, x, xd, d, cos_b, sin_b, kd, cd, gen, k1)
        for i in range(rows):
            for j in range(cols):
                tmp[i, j] = p[i, j] + 0.5 * dt * k1[i, j]
        variational_rhs(omega * (t + 0.5 * dt), tmp, x, xd, d, cos_b, sin_b, kd, cd, gen, k2)
        for i in range(rows):
            for j in range(cols):
                tmp[i, j] = p[i, j] + 0.5 * dt * k2[i, j]
        variational_rhs(omega * (t + 0.5 * dt), tmp, x, xd, d, cos_b, sin_b, kd, cd, gen, k3)
        for i in range(rows):
            for j in range(cols):
                tmp[i, j] = p[i, j] + dt * k3[i, j]
        variational_rhs(omega * (t + dt), tmp, x, xd, d, cos_b, sin_b, kd, cd, gen, k4)
        for i in range(rows):
            for j in range(cols):
                p[i, j] += dt / 6.0 * (k1[i, j] + 2.0 * k2[i, j] + 2.0 * k3[i, j] + k4[i, j])
