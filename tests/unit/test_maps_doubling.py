"""Period-doubling curves of a map against the damped Mathieu equation: a spur pair without
backlash whose stiffness ripple C_k = epsilon drives the principal parametric tongue, in the
plane (Omega, C_k). First-order theory: Omega^2 / 4 = 1 -+ sqrt(epsilon^2 / 4 - 4 zeta^2)."""

from __future__ import annotations

import math

import numpy as np

from gearset.presets import preset, with_dimensionless
from harness.maps.boundaries import PERIOD_DOUBLING
from harness.maps.plan import MapPlan
from harness.maps.regions import PERIOD_2
from harness.maps.run import compute_map

ZETA = 0.01


def tongue(epsilon: float) -> tuple[float, float]:
    r = math.sqrt(epsilon**2 / 4 - 4 * ZETA**2)
    return 2 * math.sqrt(1 - r), 2 * math.sqrt(1 + r)


def test_period_doubling_curves_bound_the_mathieu_tongue():
    import dataclasses

    design = dataclasses.replace(
        with_dimensionless(preset("spur_pair"), backlash=0.0, te_amplitude=0.1), damping_ratio=ZETA
    )
    plan = MapPlan(design, "stiffness_ratio", 0.06, 0.14, 1.85, 2.15, harmonics=6, seeds=3, doublings=True)
    family, result, raster = compute_map(plan)
    curves = [b for b in result.boundaries if b.kind == PERIOD_DOUBLING]
    assert len(curves) == 2, [(b.omega, b.p) for b in curves]
    lower, upper = sorted(curves, key=lambda b: b.omega.mean())
    for curve, side in ((lower, 0), (upper, 1)):
        assert len(curve.omega) == plan.seeds
        for omega, p in zip(curve.omega, curve.p):
            reference = tongue(plan.axis.physical(p))[side]
            assert abs(omega - reference) <= 0.01 * reference, (omega, reference)
    # inside the tongue the map says period-2, outside it does not
    eps = 0.12
    lo, hi = tongue(eps)
    p = plan.axis.scaled(eps)
    assert raster.label_at(0.5 * (lo + hi), p) == PERIOD_2
    assert raster.label_at(lo - 0.03, p) != PERIOD_2 and raster.label_at(hi + 0.03, p) != PERIOD_2
    print("doubling curves:", np.round(lower.omega, 4), np.round(upper.omega, 4))
