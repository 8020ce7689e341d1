"""Where a grazing curve is the region boundary: only while its mesh grazes first.

A grazing curve of mesh j is where min_t s delta_j reaches its gap edge. The impact regime of
the set is the most severe over the meshes, so the curve bounds a region only while no other
mesh has already passed the same edge there: beyond the point where another mesh's margin of
the same kind is negative, crossing the curve changes no regime. Per point of the curve,
``leading`` says whether its mesh is first (the other meshes' margins >= -LEAD_TOLERANCE).
"""

from __future__ import annotations

import numpy as np

from harness.hbm.augmented import DRIVE_FLANK_OPENS, deflection_minimum
from harness.hbm.family import DesignFamily
from harness.maps.boundaries import Boundary

#: a margin (b_d) below which another mesh has passed the edge first
LEAD_TOLERANCE = 1e-6
#: sampled margins (b_d) below which the minimum is refined between the samples
REFINE = 0.05


def other_margins(family: DesignFamily, boundary: Boundary) -> np.ndarray:
    """Per point (rows) and mesh (columns) the margin of the boundary's kind in b_d, the
    boundary's own mesh and meshes without backlash as +inf. The margins come from the time
    samples; those within REFINE of the edge are refined as the augmented system's are (a
    sampled minimum lies above the true one, by far less than REFINE)."""
    names = family.reference.system.mesh_names
    own = names.index(boundary.mesh)
    phases = family.reference.basis.phases
    out = np.full((len(boundary.omega), len(names)), np.inf)
    for i, (y, p) in enumerate(zip(boundary.states, boundary.p)):
        x, omega = y[:-1], float(y[-1])
        hb = family.half_backlash(p)
        delta = family.deflection(x, omega, p, phases)
        signs = np.where(delta.mean(axis=0) >= 0.0, 1.0, -1.0)
        levels = hb if boundary.grazing_kind == DRIVE_FLANK_OPENS else -hb
        sampled = ((signs * delta).min(axis=0) - levels) / family.length()
        for j in range(len(names)):
            if j == own or hb[j] <= 0:
                continue
            out[i, j] = sampled[j]
            if -LEAD_TOLERANCE <= sampled[j] < REFINE:
                m = deflection_minimum(family, x, omega, p, j, signs[j])
                out[i, j] = (m.value - levels[j]) / family.length()
    return out


def leading(family: DesignFamily, boundary: Boundary) -> np.ndarray:
    """Per point: whether the boundary's mesh grazes first there (no other mesh past the edge)."""
    return other_margins(family, boundary).min(axis=1) >= -LEAD_TOLERANCE
