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

Storage (flat float64 arrays, bound once): the accumulators ``acc`` are ACC_ROWS rows of one
entry per mesh, so that every per-point loop runs over the meshes in contiguous memory; the
last cycle's published statistics ``out`` are OUT_COLUMNS entries per mesh; ``glob`` holds
the entries shared by all meshes. A grid point's products with the harmonic basis are kept
(ACC_PCOS / ACC_PSIN) for the next segment, whose start it is: each point's cos(h phi) and
sin(h phi) come from one cos and one sin (angle-sum recurrence) and each product is formed once.
"""

from __future__ import annotations

import math

import numpy as np

from .jit import register_jitable
from .layout import D_MESH, MESH_HB, KernelData
from .trig import sin_cos

#: harmonics of the mesh frequency published per cycle
CYCLE_HARMONICS = 4
CYCLE_SNAP = 1e-6
PHASE_SNAP = 1e-10
# accumulator rows (each one entry per mesh): the previous point's deflection, its square,
# min, max, integrals of x and x^2, separated phase, the cycle's start, integrals of
# x cos / sin((h+1) phi) (ACC_COS / ACC_SIN + h), the previous point's x cos / sin((h+1) phi)
ACC_PREV, ACC_PREV_SQ, ACC_MIN, ACC_MAX, ACC_INT, ACC_INT2, ACC_SEP, ACC_START = range(8)
ACC_COS = 8
ACC_SIN = ACC_COS + CYCLE_HARMONICS
ACC_PCOS = ACC_SIN + CYCLE_HARMONICS
ACC_PSIN = ACC_PCOS + CYCLE_HARMONICS
ACC_ROWS = ACC_PSIN + CYCLE_HARMONICS
#: rows a new cycle starts from zero (the integrals)
ACC_SUMS = (ACC_INT, ACC_INT2, ACC_SEP)
# global entries
CG_PHI, CG_TIME, CG_INDEX, CG_START_PHI, CG_COUNT, CG_END_TIME = 0, 1, 2, 3, 4, 5
CG_SIZE = 6
# published columns per mesh: min, max, mean, rms, Poincare (cycle start), separated fraction,
# cos / sin coefficients a_h, b_h (x ~ mean + sum a_h cos(h phi) + b_h sin(h phi)), amplitudes
OUT_MIN, OUT_MAX, OUT_MEAN, OUT_RMS, OUT_POINCARE, OUT_SEPARATED, OUT_A = 0, 1, 2, 3, 4, 5, 6
OUT_B = OUT_A + CYCLE_HARMONICS
OUT_AMP = OUT_B + CYCLE_HARMONICS
OUT_COLUMNS = OUT_AMP + CYCLE_HARMONICS
#: cycle_advance's scratch: the harmonic basis at two phases, then one entry per mesh
BASIS_SIZE = 4 * CYCLE_HARMONICS


@register_jitable
def storage_sizes(n_mesh: int) -> tuple:
    """(acc, out, glob) sizes for ``n_mesh`` meshes."""
    return ACC_ROWS * n_mesh, OUT_COLUMNS * n_mesh, CG_SIZE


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
    s, c = sin_cos(phi)
    ch, sh = c, s
    for h in range(CYCLE_HARMONICS):
        out[offset + h] = ch
        out[offset + CYCLE_HARMONICS + h] = sh
        ch, sh = ch * c - sh * s, sh * c + ch * s


@register_jitable
def _start_cycle(acc: np.ndarray, nm: int) -> None:
    """Every mesh's cycle starts at its previous point: sums zeroed, min, max and start there."""
    for r in ACC_SUMS:
        for j in range(nm):
            acc[r * nm + j] = 0.0
    for r in range(ACC_COS, ACC_PCOS):
        for j in range(nm):
            acc[r * nm + j] = 0.0
    for j in range(nm):
        x = acc[ACC_PREV * nm + j]
        acc[ACC_MIN * nm + j] = x
        acc[ACC_MAX * nm + j] = x
        acc[ACC_START * nm + j] = x


@register_jitable
def _set_previous(acc: np.ndarray, x: np.ndarray, basis: np.ndarray, offset: int) -> None:
    """The previous point of every mesh: deflections ``x`` (m), harmonic basis at basis[offset:]."""
    nm = x.shape[0]
    n_h = CYCLE_HARMONICS
    for j in range(nm):
        acc[ACC_PREV * nm + j] = x[j]
        acc[ACC_PREV_SQ * nm + j] = x[j] * x[j]
    for h in range(n_h):
        c, s = basis[offset + h], basis[offset + n_h + h]
        for j in range(nm):
            acc[(ACC_PCOS + h) * nm + j] = x[j] * c
            acc[(ACC_PSIN + h) * nm + j] = x[j] * s


@register_jitable
def cycle_reset(phi: float, t: float, x: np.ndarray, acc: np.ndarray, glob: np.ndarray) -> None:
    """Start a cycle at phase ``phi`` (rad), time ``t`` (s) with deflections ``x`` (m)."""
    cycle_reset_into(phi, t, x, acc, glob, np.empty(2 * CYCLE_HARMONICS))


@register_jitable
def cycle_reset_into(
    phi: float, t: float, x: np.ndarray, acc: np.ndarray, glob: np.ndarray, basis: np.ndarray
) -> None:
    """``cycle_reset`` with the harmonic basis in ``basis`` (at least 2 CYCLE_HARMONICS long):
    code compiled ahead of time for the native FMU allocates nothing."""
    harmonic_basis(phi, basis, 0)
    _set_previous(acc, x, basis, 0)
    _start_cycle(acc, x.shape[0])
    glob[CG_PHI] = phi
    glob[CG_TIME] = t
    glob[CG_START_PHI] = phi


@register_jitable
def cycle_index(phi: float) -> float:
    """k of the cycle [2 pi k, 2 pi (k + 1)) a start at ``phi`` belongs to (an end within
    CYCLE_SNAP of a cycle of it counts as that end)."""
    k = math.floor(phi / (2.0 * math.pi))
    if 2.0 * math.pi * (k + 1) - phi <= max(CYCLE_SNAP * 2.0 * math.pi, PHASE_SNAP * abs(phi)):
        k += 1
    return float(k)


@register_jitable
def _segments(
    dphi: float, x1: np.ndarray, d: KernelData, basis: np.ndarray, offset: int, acc: np.ndarray
) -> None:
    """Add every mesh's line from its previous point to ``x1`` over a phase ``dphi``; basis[offset:]
    holds the harmonic basis at the line's end, which becomes the previous point."""
    nm = x1.shape[0]
    w = 0.5 * dphi
    for j in range(nm):
        x0, x = acc[ACC_PREV * nm + j], x1[j]
        sq = x * x
        acc[ACC_INT * nm + j] += w * (x0 + x)
        acc[ACC_INT2 * nm + j] += w * (acc[ACC_PREV_SQ * nm + j] + sq)
        acc[ACC_SEP * nm + j] += dphi * gap_fraction(x0, x, d[D_MESH][j, MESH_HB])
        if x < acc[ACC_MIN * nm + j]:
            acc[ACC_MIN * nm + j] = x
        if x > acc[ACC_MAX * nm + j]:
            acc[ACC_MAX * nm + j] = x
        acc[ACC_PREV * nm + j] = x
        acc[ACC_PREV_SQ * nm + j] = sq
    n_h = CYCLE_HARMONICS
    for h in range(n_h):
        c, s = basis[offset + h], basis[offset + n_h + h]
        rc, rs, pc, ps = (ACC_COS + h) * nm, (ACC_SIN + h) * nm, (ACC_PCOS + h) * nm, (ACC_PSIN + h) * nm
        for j in range(nm):
            xc, xs = x1[j] * c, x1[j] * s
            acc[rc + j] += w * (acc[pc + j] + xc)
            acc[rs + j] += w * (acc[ps + j] + xs)
            acc[pc + j] = xc
            acc[ps + j] = xs


@register_jitable
def _cycle_publish(span: float, acc: np.ndarray, out: np.ndarray, nm: int) -> None:
    for j in range(nm):
        o = j * OUT_COLUMNS
        out[o + OUT_MIN] = acc[ACC_MIN * nm + j]
        out[o + OUT_MAX] = acc[ACC_MAX * nm + j]
        out[o + OUT_MEAN] = acc[ACC_INT * nm + j] / span
        out[o + OUT_RMS] = math.sqrt(max(acc[ACC_INT2 * nm + j] / span, 0.0))
        out[o + OUT_POINCARE] = acc[ACC_START * nm + j]
        out[o + OUT_SEPARATED] = acc[ACC_SEP * nm + j] / span
        for h in range(CYCLE_HARMONICS):
            a = 2.0 * acc[(ACC_COS + h) * nm + j] / span
            b = 2.0 * acc[(ACC_SIN + h) * nm + j] / span
            out[o + OUT_A + h] = a
            out[o + OUT_B + h] = b
            out[o + OUT_AMP + h] = math.sqrt(a * a + b * b)


@register_jitable
def cycle_advance(
    phi1: float,
    t1: float,
    x: np.ndarray,
    d: KernelData,
    acc: np.ndarray,
    glob: np.ndarray,
    out: np.ndarray,
    scratch: np.ndarray,
) -> None:
    """Extend the current cycle to the next committed grid point (phase ``phi1``, time ``t1``,
    deflections ``x``), publishing into ``out`` every cycle that ends on the way. ``scratch``:
    BASIS_SIZE entries, then one per mesh."""
    phi0, t0 = glob[CG_PHI], glob[CG_TIME]
    nm = x.shape[0]
    nb = 2 * CYCLE_HARMONICS
    x_cut = scratch[BASIS_SIZE : BASIS_SIZE + nm]
    harmonic_basis(phi1, scratch, 0)
    while True:
        span = phi1 - phi0
        phi_end = 2.0 * math.pi * (glob[CG_INDEX] + 1.0)
        if span <= 0.0 or phi_end - phi1 > max(CYCLE_SNAP * span, PHASE_SNAP * abs(phi1)):
            break
        s = min(1.0, max(0.0, (phi_end - phi0) / span))
        phi_c = phi0 + s * span if s < 1.0 else phi1
        t_c = t0 + s * (t1 - t0)
        harmonic_basis(phi_c, scratch, nb)
        for j in range(nm):
            x0 = acc[ACC_PREV * nm + j]
            x_cut[j] = x0 + s * (x[j] - x0)
        _segments(phi_c - phi0, x_cut, d, scratch, nb, acc)
        _cycle_publish(phi_c - glob[CG_START_PHI], acc, out, nm)
        glob[CG_COUNT] += 1.0
        glob[CG_END_TIME] = t_c
        glob[CG_INDEX] += 1.0
        _start_cycle(acc, nm)
        glob[CG_START_PHI] = phi_c
        phi0, t0 = phi_c, t_c
    _segments(phi1 - phi0, x, d, scratch, 0, acc)
    glob[CG_PHI] = phi1
    glob[CG_TIME] = t1
