"""The map's region raster against its seed lines: on the raster row of each seed line, every
cell where the one-parameter response is single-valued and no boundary passes nearby carries
the impact regime of that response there.

Reference: the seed line's harmonic-balance solutions, their regime from each point's mesh
extremes against the half backlash of the design at that seed line (``impact_regime``), not
the region classifier. The case varies the backlash of the 1-DOF spur pair (b = 0.5 to 4 b_d,
e_a = 0.2 b_d): the drive flank opens around the resonance at every b, and the mean deflection
moves with b/2, so a regime judged against another b/2 than the seed line's is wrong."""

from __future__ import annotations

import numpy as np
import pytest

from gearset.presets import preset, with_dimensionless
from gearset.regimes import REGIME_CODES, impact_regime
from harness.maps.boundaries import trace_options
from harness.maps.plan import MapPlan
from harness.maps.regions import REGION_CODES, _walls
from harness.maps.run import compute_map

B_D = 50e-6
#: cells this close (raster cells) to a boundary are left out: the raster resolves a curve to one cell
CLEAR = 2


@pytest.fixture(scope="module")
def backlash_map():
    design = with_dimensionless(preset("spur_pair"), backlash=1.0, te_amplitude=0.2)
    trace = trace_options(max_points=40, step=0.02, max_step=0.5, max_parameter_step=0.2)
    plan = MapPlan(design, "backlash", 0.5 * B_D, 4 * B_D, 0.55, 1.45, harmonics=3, seeds=2, trace=trace)
    return (plan, *compute_map(plan))


def seed_regimes(family, line, omega: np.ndarray) -> np.ndarray:
    """Per cell: the regime code of the one solution there, -1 where there is none or several."""
    half = family.problem(line.p).system.half_backlash  # the seed line's own design
    out = np.full(omega.size, -1)
    covered = np.zeros(omega.size, int)
    for br in line.response.branches:
        recs = [line.response.points[i] for i in br.records if line.response.points[i].converged]
        for a, b in zip(recs[:-1], recs[1:]):
            lo, hi = sorted((a.omega, b.omega))
            inside = (omega >= lo) & (omega < hi)
            covered += inside
            near = a if a.omega == lo else b
            m = near.meshes
            code = max(
                REGIME_CODES[impact_regime(lo_, hi_, h) if s >= 0 else impact_regime(-hi_, -lo_, h)]
                for lo_, hi_, h, s in zip(m.minimum, m.maximum, half, m.mean)
            )
            out[inside] = code
    out[covered != 1] = -1
    return out


def test_the_raster_carries_each_seed_line_s_own_impact_regime(backlash_map):
    plan, family, result, raster = backlash_map
    walls = _walls(list(result.boundaries), raster.omega, raster.p)
    near_wall = np.zeros_like(walls)
    for shift in range(-CLEAR, CLEAR + 1):
        near_wall |= np.roll(walls, shift, axis=1)
    checked, wrong, impacting = 0, [], 0
    for line in result.seeds:
        i = int(np.argmin(np.abs(raster.p - line.p)))
        expected = seed_regimes(family, line, raster.omega)
        for j in np.flatnonzero((expected >= 0) & ~near_wall[i]):
            checked += 1
            impacting += int(expected[j] > 0)
            if raster.codes[i, j] != expected[j]:
                wrong.append((round(plan.axis.physical(line.p) / B_D, 3), round(raster.omega[j], 4)))
    print(f"seed-row cells checked {checked}, impacting {impacting}, wrong {len(wrong)}")
    assert checked > 100 and impacting > 10  # the contact-loss tongue is on the seed rows
    assert not wrong, wrong
    assert REGION_CODES["single_sided_impact"] in raster.codes
