"""The kernel's data: a GearSystem packed into few contiguous arrays, and the excitation read
from them at a mesh phase.

numba unboxes every array argument on each call, so the compiled code takes this handful of
arrays as a plain tuple. The state is y = [q (n), q' (n), phi (1)]: rotations in rad, speeds in
rad/s and the global mesh phase in rad (2*pi per tooth).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .assembly import GearSystem
from .jit import register_jitable
from .trig import sin_cos

STATUS_OK = 0
STATUS_NONFINITE = 1


class KernelData(NamedTuple):
    """Arrays the kernel reads (SI units; see GearSystem for their meaning).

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
def phase_basis(phi: float, cos_b: np.ndarray, sin_b: np.ndarray) -> None:
    """cos and sin of (h + 1) phi, h = 0..H-1 (gearset.trig: the same bits on every machine)."""
    for h in range(cos_b.shape[0]):
        sin_b[h], cos_b[h] = sin_cos((h + 1) * phi)


@register_jitable
def phase_rate(v: np.ndarray, omega: float, d: KernelData) -> float:
    """d phi / dt: the prescribed mesh frequency plus, in rolling mode, z * relative speed."""
    rate = omega
    col = d[D_DOF].shape[1] - 1
    for j in range(v.shape[0]):
        rate += d[D_DOF][j, col] * v[j]
    return rate


@register_jitable
def static_te(row: np.ndarray, cos_b: np.ndarray, sin_b: np.ndarray) -> float:
    """e(phi) = e_m + sum_h EC_h cos(h phi) + ES_h sin(h phi) of one KernelData.mesh row, m."""
    n_h = cos_b.shape[0]
    ec, es = MESH_HARMONICS + 2 * n_h, MESH_HARMONICS + 3 * n_h
    e = row[MESH_EM]
    for h in range(n_h):
        e += row[ec + h] * cos_b[h] + row[es + h] * sin_b[h]
    return e


@register_jitable
def mesh_stiffness(row: np.ndarray, cos_b: np.ndarray, sin_b: np.ndarray) -> float:
    """k(phi) = k_m + sum_h KC_h cos(h phi) + KS_h sin(h phi) of one KernelData.mesh row, N/m."""
    n_h = cos_b.shape[0]
    km = row[MESH_KM]
    for h in range(n_h):
        km += row[MESH_HARMONICS + h] * cos_b[h] + row[MESH_HARMONICS + n_h + h] * sin_b[h]
    return km
