"""Cusp marks on a map: a fold curve's turning point in p is a cusp only where two folds of the
one-parameter response meet and end. On the showcase set over C_k the fold curves turn in p at
the cusp of the low resonance's jump (C_k = 0.156) and also where a curve is bridged across
contact-switch bands or runs far along x, where no jump begins or ends.

Reference: at each turning point, ordinary frequency responses (``frequency_response`` from the
static state at the box's low Omega, not the map's local check) at p a little above and a
little below it, their folds counted near its Omega: a cusp when the counts differ by two."""

from __future__ import annotations

import numpy as np
import pytest

from harness.comparison.studies import study
from harness.hbm.options import ContinuationOptions
from harness.hbm.solve import ResponseOptions, frequency_response
from harness.hbm.stability import FOLD as FOLD_KIND
from harness.maps.boundaries import FOLD, trace_options
from harness.maps.plan import MapPlan
from harness.maps.run import compute_map

#: the reference lines' distance from a turning point (share of the box's p span; the map's
#: own check uses another) and the Omega half width in which their folds are counted
DP, WINDOW = 0.04, 0.03
#: turning points closer than this (plane units) are one place (a curve may wiggle through a cusp)
SAME_PLACE = 0.005


@pytest.fixture(scope="module")
def stiffness_map():
    plan = MapPlan(
        study("showcase").design(),
        "stiffness_ratio",
        0.12,
        0.22,
        0.2,
        0.6,
        harmonics=3,
        seeds=2,
        trace=trace_options(max_points=120),
        kinds=("fold",),
        max_boundaries=4,
    )
    return (plan, *compute_map(plan))


def folds_near(family, p: float, omega: float, omega_low: float) -> int:
    response = frequency_response(
        family.problem(p),
        ResponseOptions(
            omega_low,
            omega + WINDOW + 0.02,
            stability=False,
            continuation=ContinuationOptions(max_points=2000, max_parameter_step=0.001),
            max_branches=1,  # the branch from the static state (a second one may retrace it)
        ),
    )
    return sum(
        b.kind == FOLD_KIND and b.period == 1 and abs(b.lam - omega) < WINDOW for b in response.bifurcations
    )


def places(meetings) -> list[list]:
    groups: list[list] = []
    for m in meetings:
        for g in groups:
            if np.hypot(g[0].omega - m.omega, g[0].p - m.p) < SAME_PLACE:
                g.append(m)
                break
        else:
            groups.append([m])
    return groups


@pytest.mark.slow
def test_only_turning_points_where_two_folds_meet_and_end_are_cusps(stiffness_map):
    plan, family, result, _ = stiffness_map
    meetings = [m for b in result.boundaries if b.kind == FOLD for m in b.meetings]
    dp = DP * plan.axis.span
    verdicts = []
    for group in places(meetings):
        omega, p = float(np.mean([m.omega for m in group])), float(np.mean([m.p for m in group]))
        above = folds_near(family, p + dp, omega, plan.omega_low)
        below = folds_near(family, p - dp, omega, plan.omega_low)
        reference = abs(above - below) == 2
        marked = any(m.cusp for m in group)
        verdicts.append((round(omega, 4), round(plan.axis.physical(p), 4), above, below, marked))
        assert marked == reference, verdicts
    print("turning points (Omega, C_k, folds above, below, marked):", verdicts)
    assert any(v[-1] for v in verdicts) and not all(v[-1] for v in verdicts), verdicts
