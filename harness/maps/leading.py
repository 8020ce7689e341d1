"""Where a grazing curve is the region boundary: only while its mesh grazes first.

A grazing curve of mesh j is where min_t s delta_j reaches its gap edge. The impact regime of
the set is the most severe over the meshes, so the curve bounds a region only while no other
mesh has already passed the same edge there: beyond the point where another mesh's margin of
the same kind is negative, crossing the curve changes no regime. Per point of the curve,
``leading`` says whether its mesh is first (the other meshes' margins >= -LEAD_TOLERANCE).
"""

from __future__ import annotations

import numpy as np

from harness.hbm.augmented import DRIVE_FLANK_OPENS, deflection_minimum, flank_sign
from harness.hbm.family import DesignFamily
from harness.maps.boundaries import Boundary

#: a margin (b_d) below which another mesh has passed the edge first
LEAD_TOLERANCE = 1e-6


def other_margins(family: DesignFamily, boundary: Boundary) -> np.ndarray:
    """Per point (rows) and mesh (columns) the margin of the boundary's kind in b_d, the
    boundary's own mesh and meshes without backlash as +inf."""
    names = family.reference.system.mesh_names
    own = names.index(boundary.mesh)
    out = np.full((len(boundary.omega), len(names)), np.inf)
    for i, (y, p) in enumerate(zip(boundary.states, boundary.p)):
        x, omega = y[:-1], float(y[-1])
        hb = family.half_backlash(p)
        for j in range(len(names)):
            if j == own or hb[j] <= 0:
                continue
            sign = flank_sign(family, x, omega, p, j)
            level = hb[j] if boundary.grazing_kind == DRIVE_FLANK_OPENS else -hb[j]
            out[i, j] = (deflection_minimum(family, x, omega, p, j, sign).value - level) / family.length()
    return out


def leading(family: DesignFamily, boundary: Boundary) -> np.ndarray:
    """Per point: whether the boundary's mesh grazes first there (no other mesh past the edge)."""
    return other_margins(family, boundary).min(axis=1) >= -LEAD_TOLERANCE
