"""A grazing curve bounds the regime region only while its mesh grazes first: on the Ravigneaux
reference set the contact-loss curve of ab[3] runs on where another mesh has already lost
contact. The stretch is marked (``leading``) and is no wall of the regime layer.

Reference: each point's mesh margins recomputed from the harmonic-balance solution's
reconstruction on a fine time grid (``harness.hbm.output.summarise``, another path than the
augmented system's refined minimum)."""

from __future__ import annotations

import numpy as np
import pytest

from harness.hbm.output import summarise
from harness.maps.boundaries import GRAZING
from harness.maps.plan import reference_te_plan
from harness.maps.run import compute_map

#: margins (b_d) clear of the cut point: where the reference must agree with the mark
CLEAR = 0.01


@pytest.fixture(scope="module")
def grazing_map():
    plan = reference_te_plan((0.95, 1.2), (0.01e-6, 6e-6), kinds=("grazing",))
    return (plan, *compute_map(plan))


def reference_margins(family, boundary, i: int) -> np.ndarray:
    """Per mesh: min_t s delta - b/2 in b_d from the solution's fine reconstruction."""
    p, y = boundary.p[i], boundary.states[i]
    problem = family.problem(p)
    m = summarise(problem, family.to_local(y[:-1], p), float(y[-1]))
    low = np.where(m.mean >= 0, m.minimum, -m.maximum)
    return (low - problem.system.half_backlash) / family.length()


@pytest.mark.slow
def test_a_grazing_curve_is_marked_where_another_mesh_grazes_first(grazing_map):
    plan, family, result, raster = grazing_map
    names = family.reference.system.mesh_names
    cut = [b for b in result.boundaries if b.kind == GRAZING and not b.leading.all()]
    assert cut, [(b.label, int(b.leading.sum())) for b in result.boundaries]
    checked = 0
    for b in cut:
        own = names.index(b.mesh)
        for i in range(len(b.omega)):
            ref = reference_margins(family, b, i)
            others = np.delete(ref, own)
            assert abs(ref[own]) < 2e-3, (b.label, i, ref[own])  # the curve: its own mesh grazes
            if others.min() < -CLEAR:
                assert not b.leading[i], (b.label, i, others.min())
                checked += 1
            elif others.min() > CLEAR:
                assert b.leading[i], (b.label, i, others.min())
                checked += 1
    assert checked >= 20
    # the marked stretch is no wall: cells just left and right of it share the regime
    b = cut[0]
    inner = [
        i
        for i in range(len(b.omega))
        if not b.leading[i] and 0.1 * plan.axis.span < b.p[i] < 0.9 * plan.axis.span
    ]
    d_om = raster.omega[1] - raster.omega[0]
    same = [
        raster.label_at(b.omega[i] - 2 * d_om, b.p[i]) == raster.label_at(b.omega[i] + 2 * d_om, b.p[i])
        for i in inner
    ]
    assert inner and np.mean(same) >= 0.9, (len(inner), np.mean(same))
