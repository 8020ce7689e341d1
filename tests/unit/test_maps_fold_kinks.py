"""Fold curves of the Ravigneaux reference set continued past contact switches: the map's
double-valued region against the folds of independent one-parameter frequency responses at
second-parameter values between the seed lines.

Reference: each one-parameter response is the ordinary harmonic-balance continuation in Omega
at fixed TE amplitude (``frequency_response``), which crosses a contact switch without
trouble; its folds are where the number of period-1 solutions changes. The map's fold curves
stall at such switches unless re-seeded (``harness.maps.reseed``)."""

from __future__ import annotations

import numpy as np
import pytest

from harness.hbm.options import ContinuationOptions
from harness.hbm.solve import ResponseOptions, frequency_response
from harness.hbm.stability import FOLD as FOLD_KIND
from harness.maps.boundaries import FOLD, STALLED
from harness.maps.plan import reference_te_plan
from harness.maps.regions import DOUBLE_VALUED, REGION_CODES, fold_steps, multiplicity
from harness.maps.run import compute_map

OMEGA = (0.38, 0.58)
TE = (1.5e-6, 6e-6)
#: Omega (map units) within which a one-parameter fold must have a fold-curve crossing: the
#: bridges across contact-switch bands are chords over 1 % of the box in p
FOLD_TOLERANCE = 5e-3
#: folds this close to the Omega box's edge are left out: the seed line starts on the edge, so a
#: fold curve that only touches the box there has no start on it
EDGE = 0.01


@pytest.fixture(scope="module")
def kink_map():
    plan = reference_te_plan(OMEGA, TE, kinds=("fold",))
    return (plan, *compute_map(plan))


@pytest.mark.slow
def test_fold_curves_cross_contact_switches_and_bound_the_double_valued_region(kink_map):
    plan, family, result, raster = kink_map
    folds = [b for b in result.boundaries if b.kind == FOLD]
    assert folds and sum(b.bridges for b in folds) >= 1, [(b.status, b.bridges) for b in folds]
    assert not any(b.status == STALLED for b in folds), [b.ends for b in folds]
    worst, compared, cells, agree = 0.0, 0, 0, 0
    for te in (2.2e-6, 3.0e-6, 4.0e-6, 5.0e-6):
        p = plan.axis.scaled(te)
        response = frequency_response(
            family.problem(p),
            ResponseOptions(*OMEGA, stability=False, continuation=ContinuationOptions(max_points=800)),
        )
        reference = sorted(
            b.lam
            for b in response.bifurcations
            if b.kind == FOLD_KIND and b.period == 1 and OMEGA[0] + EDGE < b.lam < OMEGA[1] - EDGE
        )
        crossings = sorted(w for w, _, _ in fold_steps(folds, p))
        assert reference, te
        for w in reference:
            worst = max(worst, min(abs(w - c) for c in crossings))
        compared += len(reference)
        # the double-valued cells of the map's row against the reference's solution count
        row = int(np.argmin(np.abs(raster.p - p)))
        count = np.zeros(raster.omega.size, int)
        for br in response.branches:
            om = [response.points[i].omega for i in br.records if response.points[i].converged]
            for a, b in zip(om[:-1], om[1:]):
                lo, hi = sorted((a, b))
                count[(raster.omega >= lo) & (raster.omega < hi)] += 1
        expected = count >= 3
        mapped = raster.codes[row] == REGION_CODES[DOUBLE_VALUED]
        cells += raster.omega.size
        agree += int(np.sum(expected == mapped))
        assert expected.any(), te
        assert multiplicity(fold_steps(folds, p), raster.omega).max() >= 3
    print(f"fold kinks: {compared} one-parameter folds, largest distance {worst:.2e}; cells {agree}/{cells}")
    assert worst <= FOLD_TOLERANCE
    assert agree >= 0.97 * cells
