"""The map's boundaries against an FMU grid of stepped sweeps (the FMU models the Ravigneaux set
only; this is its reference set, Omega 0.5..0.6 around the contact-loss tongue at 0.555, TE
amplitude 0.001..0.06 b_d): every boundary within one grid step of the grid's own class changes.
The same check must fail for the map drawn for a shifted parameter."""

from __future__ import annotations

import dataclasses

import pytest

from harness.maps.point_regions import seed_multiplicity
from harness.maps.run import compute_map
from harness.maps.verify import compare, fmu_check, grid_half_backlash, reference_check_plan

N = 6


@pytest.mark.slow
def test_map_boundaries_within_one_grid_step_of_the_fmu_grid(tmp_path):
    plan = reference_check_plan()
    family, result, raster = compute_map(plan)
    found, points = fmu_check(plan, family, result, raster, N, N, tmp_path)
    print({k: found[k] for k in ("disagreeing_cells", "max_boundary_distance_steps", "boundaries")})
    assert any(b["expected"] > 0 for b in found["boundaries"])  # the grid resolves a boundary
    assert found["passes"], found["boundaries"]
    assert found["disagreeing_cells"] <= 2, found["disagreements"]
    # the same map for a TE amplitude 0.25 box widths higher: its boundaries miss the grid's
    shift = 0.25 * plan.axis.span
    shifted = [dataclasses.replace(b, p=b.p + shift) for b in result.boundaries]
    hb = grid_half_backlash(plan, family)

    def seed_counts(p, omegas):
        return seed_multiplicity(result.seeds, p, omegas, family.half_backlash)

    wrong = compare(shifted, raster, points, plan.axis.scaled, hb, seed_counts)
    print("shifted:", wrong["max_boundary_distance_steps"])
    assert not wrong["passes"], wrong["boundaries"]
