"""The mesh element: the one definition of the dynamic mesh force and its derivatives.

A mesh of stiffness k (N/m), damping c (N s/m) and half backlash b/2 (m) carries, at the
deflection delta (m) and its rate delta' (m/s), the elastic force F_k = k f(delta) with the
dead zone f of eq. 4 and the damping force F_c = c delta'. Two damping models:

- viscous (the paper's): F = F_k + F_c, the damping acting in the gap too;
- contact (Modelica's ElastoBacklash): zero in the gap; in contact F = F_k + min(F_k, F_c) on
  the positive flank (max on the negative one), and zero where F_k + F_c would pull. The damping
  part never exceeds |F_k|, so the force is continuous at the contact (F_k = 0 there) and never
  changes sign within a contact.

Without backlash the mesh is bilateral and both models are the viscous one, as in ElastoBacklash.
``mesh_element`` is the compiled scalar form the time-domain kernel calls; ``mesh_element_array``
is its vectorised twin (numpy broadcasting) for the frequency-domain and static solvers.
"""

from __future__ import annotations

import numpy as np

from .jit import register_jitable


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
def contact_flank(delta: float, half_gap: float) -> float:
    """+1.0 contact on the positive flank, 0.0 separated, -1.0 contact on the negative flank
    (``contact_state`` is the vectorised twin)."""
    if delta > half_gap:
        return 1.0
    if delta < -half_gap:
        return -1.0
    return 0.0


@register_jitable
def mesh_element(
    delta: float, rate: float, k: float, c: float, half_gap: float, contact_only: float
) -> tuple[float, float, float]:
    """(F N, dF/d delta N/m, dF/d delta' N s/m) of one mesh; contact_only = 1.0 selects the
    contact damping model, 0.0 the viscous one."""
    elastic = k * dead_zone(delta, half_gap)
    slope = k * dead_zone_slope(delta, half_gap)
    damper = c * rate
    if contact_only == 0.0 or half_gap <= 0.0:
        return elastic + damper, slope, c
    flank = 1.0 if delta > half_gap else (-1.0 if delta < -half_gap else 0.0)
    if flank == 0.0 or flank * (elastic + damper) <= 0.0:
        return 0.0, 0.0, 0.0  # in the gap, or the damper would make the contact pull
    if flank * damper < flank * elastic:
        return elastic + damper, k, c
    return elastic + elastic, 2.0 * k, 0.0  # damping limited to the elastic force


@register_jitable
def mesh_force(delta: float, rate: float, k: float, c: float, half_gap: float, contact_only: float) -> float:
    """The dynamic mesh force (N) of ``mesh_element``."""
    return mesh_element(delta, rate, k, c, half_gap, contact_only)[0]


def dead_zone_array(delta: np.ndarray, half_backlash: np.ndarray) -> np.ndarray:
    """Vectorised dead_zone: delta minus its clip to the gap [-b/2, b/2] (broadcasts)."""
    return delta - np.clip(delta, -half_backlash, half_backlash)


def contact_slope(delta: np.ndarray, half_backlash: np.ndarray) -> np.ndarray:
    """Vectorised dead_zone_slope: 1.0 where the mesh is in contact, 0.0 in the gap."""
    return (np.abs(delta) > half_backlash).astype(np.float64)


def contact_state(delta: np.ndarray, half_backlash: np.ndarray) -> np.ndarray:
    """+1 contact on the positive flank, 0 separated, -1 contact on the negative flank."""
    return (np.sign(delta) * (np.abs(delta) > half_backlash)).astype(np.int8)


def mesh_element_array(
    delta: np.ndarray,
    rate: np.ndarray,
    k: np.ndarray,
    c: np.ndarray,
    half_backlash: np.ndarray,
    contact_only: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Vectorised mesh_element: (F N, dF/d delta N/m, dF/d delta' N s/m), broadcast over the
    arguments (per mesh parameters in the last axis, samples in the first, say)."""
    delta, rate, k, c, hb, contact = np.broadcast_arrays(
        *(np.asarray(a, dtype=np.float64) for a in (delta, rate, k, c, half_backlash, contact_only))
    )
    flank = contact_state(delta, hb).astype(np.float64)
    elastic = k * dead_zone_array(delta, hb)
    damper = c * rate
    force, d_delta, d_rate = elastic + damper, k * np.abs(flank), c.copy()
    model = (contact != 0.0) & (hb > 0.0)
    pushing = flank * (elastic + damper) > 0.0
    limited = model & pushing & ~(flank * damper < flank * elastic)
    off = model & ~pushing
    force = np.where(limited, elastic + elastic, np.where(off, 0.0, force))
    d_delta = np.where(limited, 2.0 * k, np.where(off, 0.0, d_delta))
    d_rate = np.where(limited | off, 0.0, d_rate)
    return force, d_delta, d_rate
