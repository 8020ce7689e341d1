"""The equations of motion and their fixed-step RK4 integration.

M q'' + G^T F + K_s (q - q_b) + C_s (q' - w_b) = T(phi), phi' = phase_rate, with the mesh
force F of ``element.mesh_element``. Every function here runs compiled (numba) or interpreted
with the identical arithmetic (see ``jit``).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .element import mesh_element
from .jit import register_jitable
from .layout import (
    D_DOF,
    D_GIDX,
    D_GVAL,
    D_MESH,
    D_MINV,
    DOF_HARMONICS,
    DOF_TM,
    MESH_C,
    MESH_CONTACT_DAMPING,
    MESH_HARMONICS,
    MESH_HB,
    STATUS_NONFINITE,
    STATUS_OK,
    KernelData,
    mesh_stiffness,
    n_harmonics,
    phase_basis,
    phase_rate,
    static_te,
)


@register_jitable
def row_element(row: np.ndarray, delta: float, rate: float, k: float) -> tuple[float, float, float]:
    """``element.mesh_element`` of the mesh whose KernelData.mesh row is ``row``, at stiffness k."""
    return mesh_element(delta, rate, k, row[MESH_C], row[MESH_HB], row[MESH_CONTACT_DAMPING])


@register_jitable
def mesh_dot(d: KernelData, m: int, x: np.ndarray, offset: int, start: float) -> float:
    """``start`` + (G x[offset:])_m, the row of mesh m of the mesh matrix applied to coordinates."""
    acc = start
    for j in range(d[D_GIDX].shape[1]):
        acc += d[D_GVAL][m, j] * x[offset + d[D_GIDX][m, j]]
    return acc


@register_jitable
def mesh_scatter(d: KernelData, m: int, f: float, gen: np.ndarray) -> None:
    """gen -= G_m^T f: mesh m's force ``f`` on the generalised forces."""
    for j in range(d[D_GIDX].shape[1]):
        gen[d[D_GIDX][m, j]] -= d[D_GVAL][m, j] * f


@register_jitable
def inverse_mass_row(d: KernelData, i: int, gen: np.ndarray) -> float:
    """(M^-1 gen)_i."""
    acc = 0.0
    for j in range(d[D_MINV].shape[0]):
        acc += d[D_MINV][i, j] * gen[j]
    return acc


@register_jitable
def mesh_state(
    q: np.ndarray,
    v: np.ndarray,
    phidot: float,
    cos_b: np.ndarray,
    sin_b: np.ndarray,
    d: KernelData,
    delta: np.ndarray,
    ddelta: np.ndarray,
    k: np.ndarray,
    force: np.ndarray,
) -> None:
    """Per mesh: deflection G q - e (m), its rate (m/s), stiffness k (N/m) and the dynamic
    mesh force (N) of ``element.mesh_element``."""
    n_h = cos_b.shape[0]
    ec, es = MESH_HARMONICS + 2 * n_h, MESH_HARMONICS + 3 * n_h
    for m in range(d[D_MESH].shape[0]):
        row = d[D_MESH][m]
        km = mesh_stiffness(row, cos_b, sin_b)
        e = static_te(row, cos_b, sin_b)
        de = 0.0
        for h in range(n_h):
            de += (h + 1) * (row[es + h] * cos_b[h] - row[ec + h] * sin_b[h])
        x = mesh_dot(d, m, q, 0, -e)
        xd = mesh_dot(d, m, v, 0, -de * phidot)
        delta[m] = x
        ddelta[m] = xd
        k[m] = km
        force[m] = row_element(row, x, xd, km)[0]


@register_jitable
def support_torque(k: float, c: float, q: float, v: float, q_base: float, w_base: float, dt: float) -> float:
    """Torque (N m) on a member at angle q (rad), speed v (rad/s) from a spring k (N m/rad) and
    damper c (N m s/rad) to a base at angle q_base + w_base dt, speed w_base."""
    return -(k * (q - q_base - w_base * dt) + c * (v - w_base))


class Workspace(NamedTuple):
    cos_b: np.ndarray
    sin_b: np.ndarray
    delta: np.ndarray
    ddelta: np.ndarray
    k: np.ndarray
    force: np.ndarray
    gen: np.ndarray


@register_jitable
def workspace(d: KernelData) -> Workspace:
    """Scratch arrays for ``rhs`` (callable from compiled and Python code alike)."""
    n_m, n_h = d[D_MESH].shape[0], n_harmonics(d)
    n = d[D_MINV].shape[0]
    return Workspace(
        np.zeros(n_h),
        np.zeros(n_h),
        np.zeros(n_m),
        np.zeros(n_m),
        np.zeros(n_m),
        np.zeros(n_m),
        np.zeros(n),
    )


class Drive(NamedTuple):
    """What drives the equations besides the state: the prescribed mesh frequency ``omega``
    (rad/s; 0 in rolling mode), and the supports' base angles ``qb0`` (rad) at time ``t_base``
    (s) and base speeds ``vb`` (rad/s), one per coordinate."""

    omega: float
    qb0: np.ndarray
    vb: np.ndarray
    t_base: float


@register_jitable
def rhs(t: float, y: np.ndarray, omega: float, qb0: np.ndarray, vb: np.ndarray, t_base: float, *rest) -> None:
    """``drive_rhs`` with the Drive's fields one by one, then (d, w, out[, mesh_ready])."""
    drive_rhs(t, y, Drive(omega, qb0, vb, t_base), *rest)


@register_jitable
def drive_rhs(
    t: float,
    y: np.ndarray,
    drive: Drive,
    d: KernelData,
    w: Workspace,
    out: np.ndarray,
    mesh_ready: bool = False,
) -> None:
    """dy/dt of M q'' + G^T F + K_s (q - q_b) + C_s (q' - w_b) = T(phi), phi' = phase_rate.
    ``mesh_ready``: ``w`` holds the harmonic basis and the mesh state at ``y`` already."""
    n = d[D_MINV].shape[0]
    q = y[:n]
    v = y[n : 2 * n]
    omega, qb0, vb, t_base = drive
    phidot = phase_rate(v, omega, d)
    if not mesh_ready:
        phase_basis(y[2 * n], w.cos_b, w.sin_b)
        mesh_state(q, v, phidot, w.cos_b, w.sin_b, d, w.delta, w.ddelta, w.k, w.force)
    n_h = w.cos_b.shape[0]
    tc, ts, ksup = DOF_HARMONICS, DOF_HARMONICS + n_h, DOF_HARMONICS + 2 * n_h
    for i in range(n):
        row = d[D_DOF][i]
        gen = row[DOF_TM]
        for h in range(n_h):
            gen += row[tc + h] * w.cos_b[h] + row[ts + h] * w.sin_b[h]
        gen += support_torque(row[ksup], row[ksup + 1], q[i], v[i], qb0[i], vb[i], t - t_base)
        w.gen[i] = gen
    for m in range(d[D_MESH].shape[0]):
        mesh_scatter(d, m, w.force[m], w.gen)
    for i in range(n):
        out[i] = v[i]
        out[n + i] = inverse_mass_row(d, i, w.gen)
    out[2 * n] = phidot


@register_jitable
def _all_finite(y: np.ndarray) -> bool:
    for i in range(y.shape[0]):
        if not math.isfinite(y[i]):
            return False
    return True


@register_jitable
def rk4_step(
    y: np.ndarray,
    t: float,
    dt: float,
    drive: Drive,
    d: KernelData,
    w: Workspace,
    k1: np.ndarray,
    k2: np.ndarray,
    k3: np.ndarray,
    k4: np.ndarray,
    tmp: np.ndarray,
    start_delta: np.ndarray,
    start_ready: bool = False,
    k1_ready: bool = False,
) -> bool:
    """One classic RK4 step of ``dt`` from ``t`` on ``y`` in place; False (``y`` unchanged) if the
    new state is not finite. ``start_delta`` receives the mesh deflections at the step's start
    (the first stage computes them anyway); ``start_ready``: ``w`` holds the basis and mesh
    state at ``y`` already (see ``drive_rhs``); ``k1_ready``: and ``k1`` the first stage."""
    ny = y.shape[0]
    if not k1_ready:
        drive_rhs(t, y, drive, d, w, k1, start_ready)
    for m in range(start_delta.shape[0]):
        start_delta[m] = w.delta[m]
    for i in range(ny):
        tmp[i] = y[i] + 0.5 * dt * k1[i]
    drive_rhs(t + 0.5 * dt, tmp, drive, d, w, k2)
    for i in range(ny):
        tmp[i] = y[i] + 0.5 * dt * k2[i]
    drive_rhs(t + 0.5 * dt, tmp, drive, d, w, k3)
    for i in range(ny):
        tmp[i] = y[i] + dt * k3[i]
    drive_rhs(t + dt, tmp, drive, d, w, k4)
    for i in range(ny):
        tmp[i] = y[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    if not _all_finite(tmp):
        return False
    for i in range(ny):
        y[i] = tmp[i]
    return True


@register_jitable
def run_rk4(
    y: np.ndarray,
    t0: float,
    dt: float,
    n_steps: int,
    omega: float,
    qb0: np.ndarray,
    vb: np.ndarray,
    d: KernelData,
    record_every: int,
    records: np.ndarray,
) -> tuple[int, int]:
    """Classic 4th-order Runge-Kutta, ``n_steps`` of ``dt`` from ``t0``, advancing ``y`` in place.

    records[r] receives the state after step r * record_every (records[0] = initial state).
    Returns (status, step): STATUS_NONFINITE and the first bad step if the state blew up, in
    which case ``y`` holds the last finite state.
    """
    w = workspace(d)
    ny = y.shape[0]
    k1 = np.zeros(ny)
    k2 = np.zeros(ny)
    k3 = np.zeros(ny)
    k4 = np.zeros(ny)
    tmp = np.zeros(ny)
    start_delta = np.zeros(d[D_MESH].shape[0])
    n_rec = records.shape[0]
    if n_rec > 0:
        records[0, :] = y
    drive = Drive(omega, qb0, vb, t0)
    for step in range(n_steps):
        if not rk4_step(y, t0 + step * dt, dt, drive, d, w, k1, k2, k3, k4, tmp, start_delta):
            return STATUS_NONFINITE, step + 1
        r = (step + 1) // record_every
        if (step + 1) % record_every == 0 and r < n_rec:
            records[r, :] = y
    return STATUS_OK, n_steps


@register_jitable
def mesh_history(states: np.ndarray, omega: float, d: KernelData, out: np.ndarray) -> None:
    """mesh_state for every row of ``states`` (samples x (2n+1)) into ``out`` (4 x samples x
    n_mesh: deflection, its rate, stiffness, force)."""
    n = d[D_MINV].shape[0]
    n_h = n_harmonics(d)
    cos_b = np.zeros(n_h)
    sin_b = np.zeros(n_h)
    for s in range(states.shape[0]):
        y = states[s]
        phase_basis(y[2 * n], cos_b, sin_b)
        v = y[n : 2 * n]
        phidot = phase_rate(v, omega, d)
        mesh_state(y[:n], v, phidot, cos_b, sin_b, d, out[0, s], out[1, s], out[2, s], out[3, s])
