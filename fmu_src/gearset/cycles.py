"""Per-mesh-cycle statistics of the committed grid (the co-simulation step keeps them).

A mesh cycle is one turn of the global mesh phase, [2 pi k, 2 pi (k + 1)). Its statistics are
taken over the committed internal grid points inside it plus its two ends; an end between two
grid points is located on the straight line between them (in phase, and the deflection and
time on the same line). On that piecewise-linear deflection: min and max over the points,
mean, mean square and the Fourier coefficients by the trapezoid rule in phase, and the
separated fraction as the phase measure of the line inside the gap. A cycle whose end is
within CYCLE_SNAP of a step, or PHASE_SNAP of the phase, before a grid point ends at that grid
point (prescribed mode with whole periods: the ends are grid points up to the rounding of the
integrated phase, which over many steps grows to ~1e-11 of the phase).
"""

from __future__ import annotations

import math

import numpy as np

from .jit import register_jitable
from .layout import D_MESH, MESH_HB, KernelData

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
def _start_row(acc: np.ndarray, m: int, x: float) -> None:
    """Mesh m's accumulator row for a cycle starting at deflection x (m)."""
    for j in range(acc.shape[1]):
        acc[m, j] = 0.0
    acc[m, CYC_PREV] = x
    acc[m, CYC_MIN] = x
    acc[m, CYC_MAX] = x
    acc[m, CYC_START] = x


@register_jitable
def cycle_reset(phi: float, t: float, x: np.ndarray, acc: np.ndarray, glob: np.ndarray) -> None:
    """Start a cycle at phase ``phi`` (rad), time ``t`` (s) with deflections ``x`` (m)."""
    for m in range(acc.shape[0]):
        _start_row(acc, m, x[m])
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
            _start_row(acc, m, acc[m, CYC_PREV])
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
