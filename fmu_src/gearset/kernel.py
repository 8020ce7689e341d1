"""The time-domain kernel: mesh elements, right-hand side and a fixed-step RK4 integrator.

Every function here is written once. With numba installed, the entry points are compiled
(``register_jitable`` lets the same source run as plain Python too); without it, or with
``backend="python"``, the interpreted path runs the identical arithmetic, so both give the same
answer to rounding. The state is y = [q (n), q' (n), phi (1)]: rotations in rad, speeds in
rad/s and the global mesh phase in rad (2*pi per tooth).
"""

from __future__ import annotations

import math
import os
from typing import NamedTuple

import numpy as np

try:  # numba is optional: the interpreted path gives the same answer, only slower.
    import numba
    from numba.extending import register_jitable

    HAVE_NUMBA = os.environ.get("GEARSET_DISABLE_NUMBA", "") != "1"
    _WHY_INTERPRETED = "numba is disabled (GEARSET_DISABLE_NUMBA=1)"
except ImportError:  # pragma: no cover - exercised on machines without numba
    numba = None
    HAVE_NUMBA = False
    _WHY_INTERPRETED = "numba is not installed (pip install numba)"

    def register_jitable(*args, **kwargs):  # type: ignore[no-redef]
        return args[0] if args and callable(args[0]) else (lambda fn: fn)


from .assembly import GearSystem

#: what users are told once when the kernel runs interpreted
INTERPRETED_WARNING = (
    f"{_WHY_INTERPRETED}: the time-domain kernel runs interpreted, about 80x slower than compiled"
)

STATUS_OK = 0
STATUS_NONFINITE = 1


class KernelData(NamedTuple):
    """Arrays the kernel reads (SI units; see GearSystem for their meaning), packed into few
    arrays because numba unboxes every array argument on each call.

    minv: M^-1. g_idx, g_val: G in row-sparse form, G[m, g_idx[m, j]] = g_val[m, j] (padded).
    mesh: per mesh [k_m, c, b/2, e_m, contact-only damping (1.0/0.0), KC(H), KS(H), EC(H), ES(H)].
    dof: per coordinate [T_m, TC(H), TS(H), k_support, c_support, d phi/dq (rolling)].
    """

    minv: np.ndarray
    g_idx: np.ndarray
    g_val: np.ndarray
    mesh: np.ndarray
    dof: np.ndarray


# The compiled code indexes the data as a plain tuple: two NamedTuple classes of one name (the
# host's gearset and an FMU's bundled copy) would collide in numba's type cache and push every
# call onto its slow typing path.
D_MINV, D_GIDX, D_GVAL, D_MESH, D_DOF = 0, 1, 2, 3, 4

# column layout of KernelData.mesh and KernelData.dof (H = number of harmonics)
MESH_KM, MESH_C, MESH_HB, MESH_EM, MESH_CONTACT_DAMPING, MESH_HARMONICS = 0, 1, 2, 3, 4, 5
DOF_TM, DOF_HARMONICS = 0, 1


@register_jitable
def n_harmonics(d: KernelData) -> int:
    return (d[D_MESH].shape[1] - MESH_HARMONICS) // 4


def kernel_data(system: GearSystem) -> KernelData:
    """The system's arrays in the kernel's packed, contiguous float64 layout."""
    s = system
    g_idx, g_val = _row_sparse(s.mesh_matrix)
    mesh = np.column_stack(
        [
            s.mean_stiffness,
            s.damping,
            s.half_backlash,
            s.te_mean,
            s.contact_damping,
            s.stiffness_cos,
            s.stiffness_sin,
            s.te_cos,
            s.te_sin,
        ]
    )
    dof = np.column_stack(
        [s.torque_mean, s.torque_cos, s.torque_sin, s.support_stiffness, s.support_damping, s.rolling_vector]
    )
    c = np.ascontiguousarray
    return KernelData(
        c(s.mass_inverse, dtype=np.float64), g_idx, g_val, c(mesh, dtype=np.float64), c(dof, dtype=np.float64)
    )


def torque_column(d: KernelData) -> np.ndarray:
    """View of the mean external torque per coordinate (writable: co-simulation inputs)."""
    return d[D_DOF][:, DOF_TM]


def _row_sparse(g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each mesh touches at most three coordinates; the kernel loops over those only."""
    width = max(1, int((g != 0).sum(axis=1).max()))
    idx = np.zeros((g.shape[0], width), dtype=np.int64)
    val = np.zeros((g.shape[0], width))
    for m, row in enumerate(g):
        nz = np.flatnonzero(row)
        idx[m, : nz.size] = nz
        val[m, : nz.size] = row[nz]
    return idx, val


@register_jitable
def dead_zone(delta: float, half_gap: float) -> float:
    """Eq. 4: the elastic deflection beyond the half backlash (0 inside the gap)."""
    if delta > half_gap:
        return delta - half_gap
    if delta < -half_gap:
        return delta + half_gap
    return 0.0


@register_jitable
def dead_zone_slope(delta: float, half_gap: float) -> float:
    """d f / d delta of the dead zone (1 in contact, 0 in the gap)."""
    if delta > half_gap or delta < -half_gap:
        return 1.0
    return 0.0


@register_jitable
def mesh_force(delta: float, rate: float, k: float, c: float, half_gap: float, contact_only: float) -> float:
    """The dynamic mesh force, N, from deflection (m), its rate (m/s), stiffness k (N/m) and
    damping c (N s/m).

    viscous (contact_only = 0, the paper's): k f(delta) + c delta', the damping acting in the
    gap too. contact (contact_only = 1, Modelica's ElastoBacklash): zero in the gap; in contact,
    with the elastic force F_k = k f(delta) and the damping force F_c = c delta', the force is
    F_k + min(F_k, F_c) on the positive flank (max on the negative one) and zero where F_k + F_c
    would pull. |damping part| <= |F_k|, so the force is continuous at the contact (F_k = 0
    there) and never changes sign within a contact. Without backlash the mesh is bilateral and
    both models are the viscous one, as in ElastoBacklash."""
    elastic = k * dead_zone(delta, half_gap)
    damper = c * rate
    if contact_only == 0.0 or half_gap <= 0.0:
        return elastic + damper
    if delta > half_gap:
        if elastic + damper <= 0.0:
            return 0.0
        return elastic + min(elastic, damper)
    if delta < -half_gap:
        if elastic + damper >= 0.0:
            return 0.0
        return elastic + max(elastic, damper)
    return 0.0


@register_jitable
def phase_basis(phi: float, cos_b: np.ndarray, sin_b: np.ndarray) -> None:
    for h in range(cos_b.shape[0]):
        cos_b[h] = math.cos((h + 1) * phi)
        sin_b[h] = math.sin((h + 1) * phi)


@register_jitable
def phase_rate(v: np.ndarray, omega: float, d: KernelData) -> float:
    """d phi / dt: the prescribed mesh frequency plus, in rolling mode, z * relative speed."""
    rate = omega
    col = d[D_DOF].shape[1] - 1
    for j in range(v.shape[0]):
        rate += d[D_DOF][j, col] * v[j]
    return rate


@register_jitable
def mesh_stiffness(row: np.ndarray, cos_b: np.ndarray, sin_b: np.ndarray) -> float:
    """k(phi) = k_m + sum_h KC_h cos(h phi) + KS_h sin(h phi) of one KernelData.mesh row, N/m."""
    n_h = cos_b.shape[0]
    km = row[MESH_KM]
    for h in range(n_h):
        km += row[MESH_HARMONICS + h] * cos_b[h] + row[MESH_HARMONICS + n_h + h] * sin_b[h]
    return km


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
    mesh force (N) of ``mesh_force``, the single definition of the mesh force."""
    n_h = cos_b.shape[0]
    ec, es = MESH_HARMONICS + 2 * n_h, MESH_HARMONICS + 3 * n_h
    for m in range(d[D_MESH].shape[0]):
        row = d[D_MESH][m]
        km = mesh_stiffness(row, cos_b, sin_b)
        e = row[MESH_EM]
        de = 0.0
        for h in range(n_h):
            e += row[ec + h] * cos_b[h] + row[es + h] * sin_b[h]
            de += (h + 1) * (row[es + h] * cos_b[h] - row[ec + h] * sin_b[h])
        x = -e
        xd = -de * phidot
        for j in range(d[D_GIDX].shape[1]):
            x += d[D_GVAL][m, j] * q[d[D_GIDX][m, j]]
            xd += d[D_GVAL][m, j] * v[d[D_GIDX][m, j]]
        delta[m] = x
        ddelta[m] = xd
        k[m] = km
        force[m] = mesh_force(x, xd, km, row[MESH_C], row[MESH_HB], row[MESH_CONTACT_DAMPING])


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


@register_jitable
def rhs(
    t: float,
    y: np.ndarray,
    omega: float,
    qb0: np.ndarray,
    vb: np.ndarray,
    t_base: float,
    d: KernelData,
    w: Workspace,
    out: np.ndarray,
) -> None:
    """dy/dt of M q'' + G^T F + K_s (q - q_b) + C_s (q' - w_b) = T(phi), phi' = phase_rate."""
    n = d[D_MINV].shape[0]
    q = y[:n]
    v = y[n : 2 * n]
    phase_basis(y[2 * n], w.cos_b, w.sin_b)
    phidot = phase_rate(v, omega, d)
    mesh_state(q, v, phidot, w.cos_b, w.sin_b, d, w.delta, w.ddelta, w.k, w.force)
    n_h = w.cos_b.shape[0]
    tc, ts, ksup = DOF_HARMONICS, DOF_HARMONICS + n_h, DOF_HARMONICS + 2 * n_h
    for i in range(n):
        row = d[D_DOF][i]
        gen = row[DOF_TM]
        for h in range(n_h):
            gen += row[tc + h] * w.cos_b[h] + row[ts + h] * w.sin_b[h]
        gen -= row[ksup] * (q[i] - qb0[i] - vb[i] * (t - t_base)) + row[ksup + 1] * (v[i] - vb[i])
        w.gen[i] = gen
    for m in range(d[D_MESH].shape[0]):
        for j in range(d[D_GIDX].shape[1]):
            w.gen[d[D_GIDX][m, j]] -= d[D_GVAL][m, j] * w.force[m]
    for i in range(n):
        acc = 0.0
        for j in range(n):
            acc += d[D_MINV][i, j] * w.gen[j]
        out[i] = v[i]
        out[n + i] = acc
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
    omega: float,
    qb0: np.ndarray,
    vb: np.ndarray,
    t_base: float,
    d: KernelData,
    w: Workspace,
    k1: np.ndarray,
    k2: np.ndarray,
    k3: np.ndarray,
    k4: np.ndarray,
    tmp: np.ndarray,
    start_delta: np.ndarray,
) -> bool:
    """One classic RK4 step of ``dt`` from ``t`` on ``y`` in place; False (``y`` unchanged) if the
    new state is not finite. ``start_delta`` receives the mesh deflections at the step's start
    (the first stage computes them anyway)."""
    ny = y.shape[0]
    rhs(t, y, omega, qb0, vb, t_base, d, w, k1)
    for m in range(start_delta.shape[0]):
        start_delta[m] = w.delta[m]
    for i in range(ny):
        tmp[i] = y[i] + 0.5 * dt * k1[i]
    rhs(t + 0.5 * dt, tmp, omega, qb0, vb, t_base, d, w, k2)
    for i in range(ny):
        tmp[i] = y[i] + 0.5 * dt * k2[i]
    rhs(t + 0.5 * dt, tmp, omega, qb0, vb, t_base, d, w, k3)
    for i in range(ny):
        tmp[i] = y[i] + dt * k3[i]
    rhs(t + dt, tmp, omega, qb0, vb, t_base, d, w, k4)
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
    for step in range(n_steps):
        if not rk4_step(y, t0 + step * dt, dt, omega, qb0, vb, t0, d, w, k1, k2, k3, k4, tmp, start_delta):
            return STATUS_NONFINITE, step + 1
        r = (step + 1) // record_every
        if (step + 1) % record_every == 0 and r < n_rec:
            records[r, :] = y
    return STATUS_OK, n_steps


@register_jitable
def mesh_history(
    states: np.ndarray,
    omega: float,
    d: KernelData,
    delta: np.ndarray,
    ddelta: np.ndarray,
    k: np.ndarray,
    force: np.ndarray,
) -> None:
    """mesh_state for every row of ``states`` (samples x (2n+1)); outputs are samples x n_mesh."""
    n = d[D_MINV].shape[0]
    n_h = n_harmonics(d)
    cos_b = np.zeros(n_h)
    sin_b = np.zeros(n_h)
    for s in range(states.shape[0]):
        y = states[s]
        phase_basis(y[2 * n], cos_b, sin_b)
        v = y[n : 2 * n]
        phidot = phase_rate(v, omega, d)
        mesh_state(y[:n], v, phidot, cos_b, sin_b, d, delta[s], ddelta[s], k[s], force[s])


@register_jitable
def variational_rhs(
    phi: float,
    p: np.ndarray,
    slopes: np.ndarray,
    d: KernelData,
    cos_b: np.ndarray,
    sin_b: np.ndarray,
    kd: np.ndarray,
    gen: np.ndarray,
    out: np.ndarray,
) -> None:
    """d/dt of perturbations p (2n x k columns of [dq, dq']) of a trajectory at mesh phase phi.

    This is the state derivative of ``rhs`` with the force of ``mesh_state``: d F / d delta =
    k(phi) f'(delta) with the contact slope f' given per mesh in ``slopes`` (1 in contact, 0 in
    the gap), and d F / d delta' = c: the viscous damping model (the harmonic balance, its only
    user, refuses the contact model). The mesh phase is prescribed (it does not depend on the
    state), so the phase row of the Jacobian is zero and left out."""
    n = d[D_MINV].shape[0]
    n_h = cos_b.shape[0]
    ksup = DOF_HARMONICS + 2 * n_h
    phase_basis(phi, cos_b, sin_b)
    for m in range(d[D_MESH].shape[0]):
        kd[m] = mesh_stiffness(d[D_MESH][m], cos_b, sin_b) * slopes[m]
    for col in range(p.shape[1]):
        for i in range(n):
            gen[i] = -d[D_DOF][i, ksup] * p[i, col] - d[D_DOF][i, ksup + 1] * p[n + i, col]
        for m in range(d[D_MESH].shape[0]):
            x = 0.0
            xd = 0.0
            for j in range(d[D_GIDX].shape[1]):
                x += d[D_GVAL][m, j] * p[d[D_GIDX][m, j], col]
                xd += d[D_GVAL][m, j] * p[n + d[D_GIDX][m, j], col]
            f = kd[m] * x + d[D_MESH][m, MESH_C] * xd
            for j in range(d[D_GIDX].shape[1]):
                gen[d[D_GIDX][m, j]] -= d[D_GVAL][m, j] * f
        for i in range(n):
            acc = 0.0
            for j in range(n):
                acc += d[D_MINV][i, j] * gen[j]
            out[i, col] = p[n + i, col]
            out[n + i, col] = acc


@register_jitable
def propagate_variations(
    p: np.ndarray, times: np.ndarray, slopes: np.ndarray, omega: float, d: KernelData
) -> None:
    """Advance perturbations p (2n x k) in place along a trajectory with prescribed mesh phase
    phi = omega t: one RK4 step on each interval [times[i], times[i + 1]], with the contact slopes
    slopes[i] (n_mesh) held over the interval. Put every contact switch on an interval boundary:
    the slope is then constant inside each interval and the result is fourth-order accurate."""
    n_h = n_harmonics(d)
    n_m = d[D_MESH].shape[0]
    cos_b = np.zeros(n_h)
    sin_b = np.zeros(n_h)
    kd = np.zeros(n_m)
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
        sl = slopes[s]
        variational_rhs(omega * t, p, sl, d, cos_b, sin_b, kd, gen, k1)
        for i in range(rows):
            for j in range(cols):
                tmp[i, j] = p[i, j] + 0.5 * dt * k1[i, j]
        variational_rhs(omega * (t + 0.5 * dt), tmp, sl, d, cos_b, sin_b, kd, gen, k2)
        for i in range(rows):
            for j in range(cols):
                tmp[i, j] = p[i, j] + 0.5 * dt * k2[i, j]
        variational_rhs(omega * (t + 0.5 * dt), tmp, sl, d, cos_b, sin_b, kd, gen, k3)
        for i in range(rows):
            for j in range(cols):
                tmp[i, j] = p[i, j] + dt * k3[i, j]
        variational_rhs(omega * (t + dt), tmp, sl, d, cos_b, sin_b, kd, gen, k4)
        for i in range(rows):
            for j in range(cols):
                p[i, j] += dt / 6.0 * (k1[i, j] + 2.0 * k2[i, j] + 2.0 * k3[i, j] + k4[i, j])


# --- per-mesh-cycle statistics ------------------------------------------------------------------
# A mesh cycle is one turn of the global mesh phase, [2 pi k, 2 pi (k + 1)). Its statistics are
# taken over the committed internal grid points inside it plus its two ends; an end between two
# grid points is located on the straight line between them (in phase, and the deflection and
# time on the same line). On that piecewise-linear deflection: min and max over the points,
# mean, mean square and the Fourier coefficients by the trapezoid rule in phase, and the
# separated fraction as the phase measure of the line inside the gap. A cycle whose end is
# within CYCLE_SNAP of a step, or PHASE_SNAP of the phase, before a grid point ends at that grid
# point (prescribed mode with whole periods: the ends are grid points up to the rounding of the
# integrated phase, which over many steps grows to ~1e-11 of the phase).

#: harmonics of the mesh frequency published per cycle
CYCLE_HARMONICS = 4
CYCLE_SNAP = 1e-6
PHASE_SNAP = 1e-10
# accumulator columns per mesh (CYC_COS / CYC_SIN + h: integrals of x cos / sin((h+1) phi))
CYC_PREV, CYC_MIN, CYC_MAX, CYC_INT, CYC_INT2, CYC_SEP, CYC_START, CYC_COS = 0, 1, 2, 3, 4, 5, 6, 7
CYC_SIN = CYC_COS + CYCLE_HARMONICS
CYC_COLUMNS = CYC_SIN + CYCLE_HARMONICS
# global accumulator entries
CG_PHI, CG_TIME, CG_INDEX, CG_START_PHI, CG_COUNT, CG_END_TIME = 0, 1, 2, 3, 4, 5
CG_BASIS = 6  # cos(h phi), then sin(h phi), h = 1..CYCLE_HARMONICS, at CG_PHI
CG_SIZE = CG_BASIS + 2 * CYCLE_HARMONICS
# published columns per mesh: min, max, mean, rms, Poincare (cycle start), separated fraction,
# cos / sin coefficients a_h, b_h (x ~ mean + sum a_h cos(h phi) + b_h sin(h phi)), amplitudes
OUT_MIN, OUT_MAX, OUT_MEAN, OUT_RMS, OUT_POINCARE, OUT_SEPARATED, OUT_A = 0, 1, 2, 3, 4, 5, 6
OUT_B = OUT_A + CYCLE_HARMONICS
OUT_AMP = OUT_B + CYCLE_HARMONICS
OUT_COLUMNS = OUT_AMP + CYCLE_HARMONICS


@register_jitable
def gap_fraction(x0: float, x1: float, half_gap: float) -> float:
    """Fraction of the straight line from x0 to x1 that lies inside the gap (-b/2, b/2)."""
    if (x0 >= half_gap and x1 >= half_gap) or (x0 <= -half_gap and x1 <= -half_gap):
        return 0.0  # in contact on one flank throughout (the common case: no divisions)
    if x0 == x1:
        return 1.0 if -half_gap < x0 < half_gap else 0.0
    sa = (-half_gap - x0) / (x1 - x0)
    sb = (half_gap - x0) / (x1 - x0)
    lo = max(0.0, min(sa, sb))
    hi = min(1.0, max(sa, sb))
    return max(0.0, hi - lo)


@register_jitable
def harmonic_basis(phi: float, out: np.ndarray, offset: int) -> None:
    """cos(h phi) then sin(h phi), h = 1..CYCLE_HARMONICS, into out[offset:] (by the angle-sum
    recurrence: two trigonometric calls per point, shared by every mesh)."""
    c, s = math.cos(phi), math.sin(phi)
    ch, sh = c, s
    for h in range(CYCLE_HARMONICS):
        out[offset + h] = ch
        out[offset + CYCLE_HARMONICS + h] = sh
        ch, sh = ch * c - sh * s, sh * c + ch * s


@register_jitable
def cycle_reset(phi: float, t: float, x: np.ndarray, acc: np.ndarray, glob: np.ndarray) -> None:
    """Start a cycle at phase ``phi`` (rad), time ``t`` (s) with deflections ``x`` (m)."""
    for m in range(acc.shape[0]):
        for j in range(acc.shape[1]):
            acc[m, j] = 0.0
        acc[m, CYC_PREV] = x[m]
        acc[m, CYC_MIN] = x[m]
        acc[m, CYC_MAX] = x[m]
        acc[m, CYC_START] = x[m]
    glob[CG_PHI] = phi
    glob[CG_TIME] = t
    glob[CG_START_PHI] = phi
    harmonic_basis(phi, glob, CG_BASIS)


@register_jitable
def cycle_index(phi: float) -> float:
    """k of the cycle [2 pi k, 2 pi (k + 1)) a start at ``phi`` belongs to (an end within
    CYCLE_SNAP of a cycle of it counts as that end)."""
    k = math.floor(phi / (2.0 * math.pi))
    if 2.0 * math.pi * (k + 1) - phi <= max(CYCLE_SNAP * 2.0 * math.pi, PHASE_SNAP * abs(phi)):
        k += 1
    return float(k)


@register_jitable
def _cycle_segment(
    dphi: float,
    x0: float,
    x1: float,
    half_gap: float,
    b0: np.ndarray,
    o0: int,
    b1: np.ndarray,
    o1: int,
    acc: np.ndarray,
    m: int,
) -> None:
    """Add the line from x0 to x1 over a phase ``dphi`` to mesh m's accumulator row; b0[o0:] and
    b1[o1:] hold the harmonic basis at its ends."""
    w = 0.5 * dphi
    acc[m, CYC_INT] += w * (x0 + x1)
    acc[m, CYC_INT2] += w * (x0 * x0 + x1 * x1)
    acc[m, CYC_SEP] += dphi * gap_fraction(x0, x1, half_gap)
    n_h = CYCLE_HARMONICS
    for h in range(n_h):
        acc[m, CYC_COS + h] += w * (x0 * b0[o0 + h] + x1 * b1[o1 + h])
        acc[m, CYC_SIN + h] += w * (x0 * b0[o0 + n_h + h] + x1 * b1[o1 + n_h + h])
    if x1 < acc[m, CYC_MIN]:
        acc[m, CYC_MIN] = x1
    if x1 > acc[m, CYC_MAX]:
        acc[m, CYC_MAX] = x1
    acc[m, CYC_PREV] = x1


@register_jitable
def _cycle_publish(span: float, acc: np.ndarray, out: np.ndarray) -> None:
    for m in range(acc.shape[0]):
        row, o = acc[m], out[m]
        o[OUT_MIN] = row[CYC_MIN]
        o[OUT_MAX] = row[CYC_MAX]
        o[OUT_MEAN] = row[CYC_INT] / span
        o[OUT_RMS] = math.sqrt(max(row[CYC_INT2] / span, 0.0))
        o[OUT_POINCARE] = row[CYC_START]
        o[OUT_SEPARATED] = row[CYC_SEP] / span
        for h in range(CYCLE_HARMONICS):
            a = 2.0 * row[CYC_COS + h] / span
            b = 2.0 * row[CYC_SIN + h] / span
            o[OUT_A + h] = a
            o[OUT_B + h] = b
            o[OUT_AMP + h] = math.sqrt(a * a + b * b)


@register_jitable
def cycle_advance(
    phi1: float,
    t1: float,
    x: np.ndarray,
    d: KernelData,
    acc: np.ndarray,
    glob: np.ndarray,
    out: np.ndarray,
    basis: np.ndarray,
) -> None:
    """Extend the current cycle to the next committed grid point (phase ``phi1``, time ``t1``,
    deflections ``x``), publishing into ``out`` every cycle that ends on the way. ``basis``:
    scratch of 4 CYCLE_HARMONICS entries."""
    phi0, t0 = glob[CG_PHI], glob[CG_TIME]
    n_m = acc.shape[0]
    nb = 2 * CYCLE_HARMONICS
    harmonic_basis(phi1, basis, 0)
    while True:
        span = phi1 - phi0
        phi_end = 2.0 * math.pi * (glob[CG_INDEX] + 1.0)
        if span <= 0.0 or phi_end - phi1 > max(CYCLE_SNAP * span, PHASE_SNAP * abs(phi1)):
            break
        s = min(1.0, max(0.0, (phi_end - phi0) / span))
        phi_c = phi0 + s * span if s < 1.0 else phi1
        t_c = t0 + s * (t1 - t0)
        harmonic_basis(phi_c, basis, nb)
        for m in range(n_m):
            x0 = acc[m, CYC_PREV]
            _cycle_segment(
                phi_c - phi0,
                x0,
                x0 + s * (x[m] - x0),
                d[D_MESH][m, MESH_HB],
                glob,
                CG_BASIS,
                basis,
                nb,
                acc,
                m,
            )
        _cycle_publish(phi_c - glob[CG_START_PHI], acc, out)
        glob[CG_COUNT] += 1.0
        glob[CG_END_TIME] = t_c
        glob[CG_INDEX] += 1.0
        for m in range(n_m):
            xc = acc[m, CYC_PREV]
            for j in range(acc.shape[1]):
                acc[m, j] = 0.0
            acc[m, CYC_PREV] = xc
            acc[m, CYC_MIN] = xc
            acc[m, CYC_MAX] = xc
            acc[m, CYC_START] = xc
        glob[CG_START_PHI] = phi_c
        for j in range(nb):
            glob[CG_BASIS + j] = basis[nb + j]
        phi0, t0 = phi_c, t_c
    for m in range(n_m):
        _cycle_segment(
            phi1 - phi0, acc[m, CYC_PREV], x[m], d[D_MESH][m, MESH_HB], glob, CG_BASIS, basis, 0, acc, m
        )
    for j in range(nb):
        glob[CG_BASIS + j] = basis[j]
    glob[CG_PHI] = phi1
    glob[CG_TIME] = t1


def cosim_buffers(n_state: int, n_mesh: int) -> dict[str, slice]:
    """Layout of cosim_advance's output buffer: the state and its derivative at the
    communication point, then per mesh deflection, rate, stiffness and force."""
    sizes = (
        ("y_out", n_state),
        ("deriv", n_state),
        ("delta", n_mesh),
        ("delta_rate", n_mesh),
        ("stiffness", n_mesh),
        ("force", n_mesh),
    )
    out, at = {}, 0
    for name, size in sizes:
        out[name] = slice(at, at + size)
        at += size
    return out


def cycle_array(n_mesh: int) -> np.ndarray:
    """cosim_advance's cycle array: rows 0..m-1 the accumulators (CYC_COLUMNS), rows m..2m-1 the
    last cycle (OUT_COLUMNS), row 2m the global entries (CG_SIZE)."""
    return np.zeros((2 * n_mesh + 1, max(CYC_COLUMNS, OUT_COLUMNS, CG_SIZE)))


@register_jitable
def cosim_advance(
    y: np.ndarray,
    t0: float,
    dt: float,
    n_steps: int,
    remainder: float,
    omega: float,
    base: np.ndarray,
    d: KernelData,
    buf: np.ndarray,
    cycles: int,
    cyc: np.ndarray,
) -> tuple[int, int]:
    """One communication step in a single call: ``n_steps`` committed grid steps on ``y``, then
    an uncommitted partial step of ``remainder`` s, and the outputs at the communication point
    into ``buf`` (layout: cosim_buffers). Base motion is q_b(t) = base[0] + base[1] (t - t0).
    With ``cycles`` set, every committed grid point extends the mesh-cycle statistics in ``cyc``
    (layout: cycle_array). Few array arguments: numba unboxes each one on every call.

    All-or-nothing: on a non-finite state nothing is written (y, cyc and buf keep their values)
    and (STATUS_NONFINITE, bad step) is returned."""
    n = d[D_MINV].shape[0]
    ny = y.shape[0]
    n_m = d[D_MESH].shape[0]
    qb0, vb = base[0], base[1]
    w = workspace(d)
    k1, k2, k3, k4, tmp = np.zeros(ny), np.zeros(ny), np.zeros(ny), np.zeros(ny), np.zeros(ny)
    x = np.zeros(n_m)
    basis = np.zeros(4 * CYCLE_HARMONICS)
    yc = y.copy()
    cc = cyc.copy()
    acc, out, glob = cc[:n_m, :CYC_COLUMNS], cc[n_m : 2 * n_m, :OUT_COLUMNS], cc[2 * n_m, :CG_SIZE]
    for step in range(n_steps):
        phi = yc[2 * n]
        if not rk4_step(yc, t0 + step * dt, dt, omega, qb0, vb, t0, d, w, k1, k2, k3, k4, tmp, x):
            return STATUS_NONFINITE, step + 1
        if cycles and step > 0:  # the deflections at the step's start: grid point ``step``
            cycle_advance(phi, t0 + step * dt, x, d, acc, glob, out, basis)
    t_grid = t0 + n_steps * dt
    qb = np.empty(n)
    for i in range(n):
        qb[i] = qb0[i] + vb[i] * (t_grid - t0)
    if cycles and n_steps > 0:
        phase_basis(yc[2 * n], w.cos_b, w.sin_b)
        mesh_state(
            yc[:n],
            yc[n : 2 * n],
            phase_rate(yc[n : 2 * n], omega, d),
            w.cos_b,
            w.sin_b,
            d,
            w.delta,
            w.ddelta,
            w.k,
            w.force,
        )
        cycle_advance(yc[2 * n], t_grid, w.delta, d, acc, glob, out, basis)
    yo = yc.copy()
    if remainder > 0.0:
        if not rk4_step(yo, t_grid, remainder, omega, qb, vb, t_grid, d, w, k1, k2, k3, k4, tmp, x):
            return STATUS_NONFINITE, n_steps + 1
    m0 = 2 * ny
    wo = Workspace(w.cos_b, w.sin_b, np.zeros(n_m), np.zeros(n_m), np.zeros(n_m), np.zeros(n_m), w.gen)
    deriv = np.zeros(ny)
    rhs(t_grid + remainder, yo, omega, qb, vb, t_grid, d, wo, deriv)
    y[:] = yc
    for i in range(ny):
        buf[i] = yo[i]
        buf[ny + i] = deriv[i]
    for j in range(n_m):
        buf[m0 + j] = wo.delta[j]
        buf[m0 + n_m + j] = wo.ddelta[j]
        buf[m0 + 2 * n_m + j] = wo.k[j]
        buf[m0 + 3 * n_m + j] = wo.force[j]
    cyc[:, :] = cc
    return STATUS_OK, n_steps


BACKENDS = ("numba", "python") if HAVE_NUMBA else ("python",)


def _compiled(fn):
    return numba.njit(cache=True, nogil=True)(fn)


_ENTRY_POINTS = {
    "python": {
        "run_rk4": run_rk4,
        "mesh_history": mesh_history,
        "rhs": rhs,
        "cosim_advance": cosim_advance,
        "propagate_variations": propagate_variations,
    }
}
if HAVE_NUMBA:
    _ENTRY_POINTS["numba"] = {name: _compiled(fn) for name, fn in _ENTRY_POINTS["python"].items()}


def default_backend() -> str:
    return BACKENDS[0]


def entry_point(name: str, backend: str | None = None):
    """The kernel function ``name`` for ``backend`` ("numba" or "python"; default: fastest).
    Pass the kernel data to it as ``tuple(data)``."""
    backend = backend or default_backend()
    if backend not in _ENTRY_POINTS:
        raise ValueError(f"backend {backend!r} is not available; choose from {BACKENDS}")
    return _ENTRY_POINTS[backend][name]


def contact_slope(delta: np.ndarray, half_backlash: np.ndarray) -> np.ndarray:
    """Vectorised dead_zone_slope: 1.0 where the mesh is in contact, 0.0 in the gap."""
    return (np.abs(delta) > half_backlash).astype(np.float64)


def dead_zone_array(delta: np.ndarray, half_backlash: np.ndarray) -> np.ndarray:
    """Vectorised dead_zone: delta minus its clip to the gap [-b/2, b/2] (broadcasts)."""
    return delta - np.clip(delta, -half_backlash, half_backlash)


def contact_state(delta: np.ndarray, half_backlash: np.ndarray) -> np.ndarray:
    """+1 contact on the positive flank, 0 separated, -1 contact on the negative flank."""
    return (np.sign(delta) * (np.abs(delta) > half_backlash)).astype(np.int8)
