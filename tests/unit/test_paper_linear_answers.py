"""Each method's own answer on the paper's linear set (no backlash, constant stiffness), against
the analytic linear response: the describing function's and the multi-harmonic HBM's Newton
solutions at the paper's resonances are computed apart, and must meet the closed form."""

from __future__ import annotations

import pytest

from harness.paper import methods
from harness.paper.figure_options import LINEAR_MESHES, linear_design

OMEGAS = (0.389, 1.287)


@pytest.mark.parametrize(("method", "harmonics"), [("df", 1), ("aft", 4)])
def test_each_harmonic_balance_meets_the_analytic_linear_response(method, harmonics):
    design = linear_design()
    analytic = methods.linear_mesh_amplitudes(design, OMEGAS, LINEAR_MESHES)
    own = methods.harmonic_mesh_amplitudes(design, OMEGAS, LINEAR_MESHES, method, harmonics)
    assert set(own) == set(OMEGAS)
    for w in OMEGAS:
        for m in LINEAR_MESHES:
            assert own[w][m] == pytest.approx(analytic[w][m], rel=2e-4), (method, w, m)
    # a different frequency must give a different answer (the check can fail)
    off = methods.harmonic_mesh_amplitudes(design, (0.7,), LINEAR_MESHES, method, harmonics)
    assert off[0.7]["rb[1]"] != pytest.approx(analytic[0.389]["rb[1]"], rel=0.05)
