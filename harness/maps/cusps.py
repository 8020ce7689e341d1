"""Which turning points of a fold curve are cusps: checked by one-parameter runs on both sides.

A fold curve turns in p where two folds of the one-parameter response merge and end: a cusp.
It also seems to turn where it does not: at a bridge across a contact-switch band
(``harness.maps.reseed``: the chord's ends are separate continuations) or where it runs almost
along x and the localised turning point is noise. So a turning point counts as a cusp only when
the frequency response at fixed p a little on the curve's side of it has two folds more near its
Omega than the response a little beyond it (CUSP_DP, CUSP_WINDOW); both responses are continued
locally, across the window, from the fold curve's own state, so they follow its branch.
"""

from __future__ import annotations

import numpy as np

from harness.hbm.continuation import CLOSED, REACHED_END, Arclength
from harness.hbm.family import DesignFamily
from harness.hbm.options import ContinuationOptions

#: the lines checked lie this share of the box's p span on either side of the turning point
CUSP_DP = 0.02
#: Omega half width of the local responses
CUSP_WINDOW = 0.03
#: small Omega steps: the fold pair just inside a cusp is narrow (its width grows as dp^1.5)
LOCAL = ContinuationOptions(
    step=0.002, min_step=1e-6, max_step=0.5, max_parameter_step=5e-4, target_angle=0.05, max_points=600
)


def local_folds(family: DesignFamily, x: np.ndarray, omega: float, p: float) -> int | None:
    """Folds of the period-1 response at p over Omega +- CUSP_WINDOW: the most that a
    continuation from either edge of the window across it meets, each started from x (not at
    omega itself: next to a fold the corrector's Jacobian is singular); None when neither
    crosses the window."""
    from harness.maps.reseed import FrequencyAtP

    problem = FrequencyAtP(family, p)
    window = (omega - CUSP_WINDOW, omega + CUSP_WINDOW)
    counts = []
    for start, direction in ((window[0], 1), (window[1], -1)):
        cont = Arclength(problem, x, start, window, LOCAL, direction)
        dlam = np.array([direction * pt.tangent[-1] for pt in cont])
        if cont.status in (REACHED_END, CLOSED) and dlam.size:
            counts.append(int(np.sum(np.sign(dlam[1:]) != np.sign(dlam[:-1]))))
    return max(counts) if counts else None


def is_cusp(family: DesignFamily, x: np.ndarray, omega: float, p: float, side: float) -> bool:
    """Whether the fold curve's turning point (x, omega, p), the curve lying towards ``side``
    (+1: larger p), is a cusp: two folds more on the curve's side than beyond."""
    dp = CUSP_DP * family.axis.span
    inside, beyond = p + side * dp, p - side * dp
    if not (0.0 <= inside <= family.axis.span and 0.0 <= beyond <= family.axis.span):
        return False  # too near the box's edge to check
    n_in, n_out = local_folds(family, x, omega, inside), local_folds(family, x, omega, beyond)
    return n_in is not None and n_out is not None and n_in - n_out == 2
