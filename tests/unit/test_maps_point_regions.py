"""The map's region at an FMU grid point, against the curves rather than the raster's cells, and
the check's distances when a boundary passes a hundredth of a grid step from a grid point.

Synthetic cases (no continuation): a straight grazing curve through a raster cell, a fold
wedge narrower than a cell, two fold crossings inside one grid interval. The expected labels
follow from the curves' positions alone. A slow case compares the reference map's labels with
one-parameter responses at a higher H (``frequency_response``), an independent reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearset.regimes import NO_IMPACT, SINGLE_SIDED
from harness.hbm.augmented import DRIVE_FLANK_OPENS
from harness.maps.boundaries import FOLD, GRAZING, LEFT_BOX, Boundary
from harness.maps.point_regions import region_row
from harness.maps.regions import DOUBLE_VALUED, REGION_CODES, RegionRaster
from harness.maps.verify import GridPoint, boundary_distance, compare

N_OM, N_P = 20, 4
#: the map's boundaries at H = CHECK_HARMONICS lie within 4e-6 in Omega of H = 16's on the
#: reference rows (measured at the folds); the reference's labels change between points 1e-5 apart
REFERENCE_MARGIN = 2e-5
OMEGA = 0.5 + 0.005 * (np.arange(N_OM) + 0.5)  # cell centres of a 0.5..0.6 box, 0.005 wide
P = 0.1 * (np.arange(N_P) + 0.5) / N_P


def vertical(kind: str, omega: float, **extra) -> Boundary:
    ps = np.array([0.0, 0.1])
    return Boundary(kind, np.array([omega, omega]), ps, ps, LEFT_BOX, (), (0.0, omega), **extra)


def grazing(omega: float) -> Boundary:
    return vertical(GRAZING, omega, grazing_kind=DRIVE_FLANK_OPENS, mesh="m")


def wedge(lo: float, hi: float) -> Boundary:
    """One fold curve with both arms: up at ``lo``, across the top, down at ``hi``."""
    om, ps = np.array([lo, lo, hi, hi]), np.array([0.0, 0.1, 0.1, 0.0])
    return Boundary(FOLD, om, ps, ps, LEFT_BOX, (), (0.0, lo), sides=np.array([1, 1, -1, -1]))


def raster_split_at(omega: float) -> RegionRaster:
    """The raster a label pass leaves for one grazing curve at ``omega``: no impact below, single
    sided above, the cells the curve passes through walls labelled from the single-sided side
    (as the nearest-cell fill may)."""
    wall = np.abs(OMEGA - omega) <= 0.0025
    regime = np.where(OMEGA < omega, REGION_CODES[NO_IMPACT], REGION_CODES[SINGLE_SIDED])
    regime = np.where(wall, REGION_CODES[SINGLE_SIDED], regime)
    regime = np.tile(regime, (N_P, 1))
    return RegionRaster(OMEGA, P, regime.copy(), regime, np.tile(wall, (N_P, 1)))


def test_a_point_beside_a_curve_takes_the_label_of_its_own_side():
    """The curve runs through the cell centred at 0.5425 at 0.5426: a point at 0.5424 lies in
    that cell (labelled single-sided) but below the curve. Mutation: label every point by its
    nearest cell (``j = raster.cell(om, p)[1]``) and it comes out single-sided."""
    curve = 0.5426
    raster = raster_split_at(curve)
    points = np.array([0.5424, 0.5428, 0.53, 0.56])
    labels = region_row(raster, [grazing(curve)], points, 0.05)
    assert raster.label_at(0.5424, 0.05) == SINGLE_SIDED  # the raster's cell says the other side
    assert labels == [NO_IMPACT, SINGLE_SIDED, NO_IMPACT, SINGLE_SIDED]


def test_a_wedge_narrower_than_a_cell_is_double_valued_between_its_folds():
    """Two folds 1e-4 apart (a cell is 5e-3): the point between them has three solutions, the
    points beside them one. Mutation: drop the row count in ``region_row`` (label from the
    raster's cells) and the wedge is lost."""
    raster = raster_split_at(0.59)
    labels = region_row(raster, [wedge(0.54600, 0.54610)], np.array([0.54595, 0.54605, 0.54615]), 0.05)
    assert labels == [NO_IMPACT, DOUBLE_VALUED, NO_IMPACT]


def grid_row(
    omegas: np.ndarray, hysteretic: set[int], value: float = 0.0, unsettled: frozenset[int] = frozenset()
) -> list[GridPoint]:
    """A grid row whose up and down sweeps differ (amplitude 1 against 2) at the ``hysteretic``
    indices and never settle at the ``unsettled`` ones, in contact everywhere (minimum 2 b_d
    above a half backlash of 1)."""
    row = []
    for k, om in enumerate(omegas):
        up = {"m": (3.0, 2.0, 4.0, 1.0)}
        down = {"m": (3.0, 2.0, 6.0, 2.0)} if k in hysteretic else up
        order = 0 if k in unsettled else 1
        row.append(GridPoint(float(om), value, {"up": order, "down": 1}, {"up": up, "down": down}))
    return row


def test_an_fmu_change_next_to_two_crossings_in_one_interval_is_one_step_off():
    """A wedge between 0.54290 and 0.54397 holds no grid point (step 0.002); the FMU sees the
    point at 0.544 double-valued, its fold just past 0.544. Both of the FMU's changes lie
    within one interval of the wedge's. Mutation: measure FMU changes only against intervals
    an odd number of crossings fall in (the wedge's cancel) and the distance is inf."""
    omegas = np.round(0.5 + 0.002 * np.arange(51), 9)
    rows = {0.0: grid_row(omegas, {22})}
    found = boundary_distance(wedge(0.54290, 0.54397), rows, lambda v: 0.05, lambda v: 1.0)
    assert found["distance_steps"] == 1.0 and found["expected"] == 0 and found["changes"] == 2, found
    # a wedge two and three intervals away does not explain them
    far = boundary_distance(wedge(0.54890, 0.54997), rows, lambda v: 0.05, lambda v: 1.0)
    assert far["distance_steps"] == 3.0, far


def test_a_disagreeing_cell_far_from_every_boundary_fails_the_check():
    """Boundaries in place, but the FMU's sweep does not settle at one point 22 steps from any
    curve (no class change of the fold's kind): the check fails, with that cell listed beyond
    one step. Mutation: pass on the boundary distances alone and it passes."""
    omegas = np.round(0.5 + 0.002 * np.arange(51), 9)
    raster = raster_split_at(0.7)  # no impact anywhere in the box
    curves = [wedge(0.54290, 0.54397)]
    near = grid_row(omegas, {22}, 0.05)
    found = compare(curves, raster, near, lambda v: v, lambda v: 1.0)
    assert found["passes"] and found["disagreeing_cells"] == 1, found["disagreements"]
    assert math.isclose(found["disagreements"][0]["steps_to_boundary"], (0.544 - 0.54397) / 0.002)
    far = grid_row(omegas, {22}, 0.05, frozenset({44}))
    found = compare(curves, raster, far, lambda v: v, lambda v: 1.0)
    assert found["max_boundary_distance_steps"] == 1.0
    assert not found["passes"]
    assert found["disagreeing_cells_beyond_one_step"] == 1
    assert math.isclose(found["disagreements"][-1]["steps_to_boundary"], (0.588 - 0.54397) / 0.002)


def reference_crossings(line, family) -> tuple[list[tuple[float, float]], list[tuple[float, int]]]:
    """From a one-parameter response: its fold pairs (Omega in order) and its drive-flank
    grazing crossings outside them, each with the side (+1: larger Omega) where contact is lost
    (the smallest margin interpolated linearly between the response's points)."""
    from harness.maps.seeds import branch_pairs, margins

    folds = sorted(om for om, _ in line.folds())
    pairs = list(zip(folds[0::2], folds[1::2]))
    hb = family.half_backlash(line.p)
    out = []
    for a, b in branch_pairs(line):
        ma, mb = (float(margins(r, hb, family.length())[0][hb > 0].min()) for r in (a, b))
        if ma * mb < 0:
            at = a.omega + ma / (ma - mb) * (b.omega - a.omega)
            if not any(lo - REFERENCE_MARGIN <= at <= hi + REFERENCE_MARGIN for lo, hi in pairs):
                out.append((at, int(np.sign((a.omega if ma < 0 else b.omega) - at))))
    return pairs, out


@pytest.mark.slow
def test_reference_map_regions_agree_with_one_parameter_responses_at_higher_h():
    """The check's map on rows between its seed lines, against the one-parameter response at
    H = 16 on the same row (the independent reference), at REFERENCE_MARGIN either side of each
    of its folds and grazing crossings and in the middle of each fold pair: double-valued
    inside the pair only, contact lost on the reference's side of each grazing crossing only.
    The wedge at 2.056 um is 1.1e-4 wide, a fifth of a raster cell. Mutation: label the points
    from the raster (``raster.label_at``) and the wedge and the points beside the curves are
    lost."""
    from harness.hbm.family import DesignFamily
    from harness.hbm.options import HarmonicOptions
    from harness.maps.run import compute_map
    from harness.maps.seeds import seed_line
    from harness.maps.verify import reference_check_plan

    plan = reference_check_plan()
    family, result, raster = compute_map(plan)
    fine = DesignFamily(plan.design, plan.axis, HarmonicOptions(harmonics=16))
    d = REFERENCE_MARGIN
    for te in (2.056e-6, 2.41e-6, 2.764e-6):
        p = plan.axis.scaled(te)
        line = seed_line(fine, p, (plan.omega_low, plan.omega_high), False, 800)
        pairs, grazings = reference_crossings(line, fine)
        assert len(pairs) == 1 and len(grazings) >= 1, (te, pairs, grazings)
        want = {}
        for lo, hi in pairs:
            want |= {lo - d: "single", 0.5 * (lo + hi): DOUBLE_VALUED, hi + d: "single"}
        for at, side in grazings:
            want |= {at + side * d: SINGLE_SIDED, at - side * d: NO_IMPACT}
        omegas = np.array(sorted(want))
        got = dict(zip(omegas, region_row(raster, list(result.boundaries), omegas, p)))
        for om, label in want.items():
            ok = got[om] != DOUBLE_VALUED if label == "single" else got[om] == label
            assert ok, (te, om, label, got[om], pairs, grazings)
