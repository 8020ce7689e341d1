"""Static equilibrium of the mean load: G^T k_m f(G q - e_m) + K_s q = T_m (no backlash-free
assumption: the dead zone is honoured). Solved in the elastic subspace, so rigid-body modes are
left at zero rotation. The computation is gearset.setup_numbers' (exact_linalg's linear algebra:
the same state on every machine), which the native FMU runs too.

The equilibrium minimises the potential energy V(q) = 1/2 sum k_m f(G q - e_m)^2 + 1/2 q^T K_s q
- T_m^T q, which is convex and piecewise quadratic (f is the dead zone). Newton's method from the
backlash-free guess usually finds it in a few steps. Where a mesh the guess put in contact is
really in its gap (or the reverse), Newton can stop with a residual: a member whose meshes are
all in their gaps has no stiffness, its Jacobian no row, and the step nothing to move it. Then a
regularised Newton step with a backtracking line search on V takes over, which decreases V at
every step and so ends at the minimum."""

from __future__ import annotations

import numpy as np

from .assembly import GearSystem
from .errors import SimulationError
from .setup_numbers import STATIC_TOLERANCE


def static_equilibrium(system: GearSystem) -> np.ndarray:
    """Rotations q (rad) in static equilibrium under the mean torques and mean TE."""
    *_, q, residual = system.numbers(statics=True)
    if residual > STATIC_TOLERANCE * max(1.0, float(np.abs(system.torque_mean).max())):
        raise SimulationError(STATIC_FAILURE.format(residual=residual))
    return q


STATIC_FAILURE = (
    "static equilibrium residual {residual:.3g} N m: the mean load has no static solution "
    "(check the torques against the kinematics)"
)
