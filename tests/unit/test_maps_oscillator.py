"""Rattle-map boundaries of the 1-DOF backlash oscillator (spur pair, b = 1 b_d, TE-driven,
damping ratio 0.05) in the plane (Omega, e_a), against independent references:

- the grazing curve of the linear branch in closed form: in contact the deflection obeys
  m delta'' + c delta' + k delta = F + k b/2 + m w^2 e_a cos(w t), so its mean is F/k + b/2 and
  its amplitude e_a Omega^2 / sqrt((1 - Omega^2)^2 + (2 zeta Omega)^2) (Omega = w / w_n, and
  w_d = w_n for one mesh); contact is lost where mean - amplitude = b/2;
- fold curves against the folds one-parameter continuation finds at fixed e_a;
- the cusp where two fold curves meet and end, against one-parameter runs on both sides."""

from __future__ import annotations

import math

import numpy as np
import pytest

import gearset
from gearset.presets import preset, with_dimensionless
from harness.hbm.augmented import DRIVE_FLANK_OPENS
from harness.hbm.options import ContinuationOptions
from harness.hbm.solve import ResponseOptions, frequency_response
from harness.hbm.stability import FOLD as FOLD_KIND
from harness.maps.boundaries import FOLD, GRAZING, omega_at, trace_options
from harness.maps.build import system_of
from harness.maps.plan import MapPlan
from harness.maps.regions import DOUBLE_VALUED
from harness.maps.run import compute_map

B_D = 50e-6
OMEGA = (0.55, 1.45)
EA = (0.001 * B_D, 0.25 * B_D)


def design():
    return with_dimensionless(preset("spur_pair"), backlash=1.0)


TRACE = trace_options(max_points=80, step=0.02, max_step=0.1, max_parameter_step=0.05, target_angle=0.15)


@pytest.fixture(scope="module")
def grazing_map():
    plan = MapPlan(
        design(), "te_amplitude", *EA, *OMEGA, harmonics=5, seeds=1, trace=TRACE, kinds=("grazing",)
    )
    return (plan, *compute_map(plan))


@pytest.fixture(scope="module")
def oscillator_map():
    trace = trace_options(max_points=80, step=0.02, max_step=0.1, max_parameter_step=0.05, target_angle=0.15)
    plan = MapPlan(design(), "te_amplitude", *EA, *OMEGA, harmonics=5, seeds=1, trace=trace)
    family, result, raster = compute_map(plan)
    return plan, family, result, raster


def closed_form_grazing(omega: np.ndarray) -> np.ndarray:
    """e_a (m) at which the linear branch loses contact, from the design's numbers alone."""
    d = design()
    r_b1 = 0.5 * d.module * d.z_1 * math.cos(d.pressure_angle)
    mean_minus_gap = d.input_torque / r_b1 / d.stiffness  # F / k
    z = d.damping_ratio
    return mean_minus_gap * np.sqrt((1 - omega**2) ** 2 + (2 * z * omega) ** 2) / omega**2


def test_grazing_boundary_matches_the_closed_form(grazing_map):
    plan, family, result, _ = grazing_map
    onset = [b for b in result.boundaries if b.kind == GRAZING and b.grazing_kind == DRIVE_FLANK_OPENS]
    assert len(onset) == 1, [b.label for b in result.boundaries]
    b = onset[0]
    assert b.status == "left_box" and len(b.omega) > 20
    assert b.omega.min() < 0.9 and b.omega.max() > 1.3  # both arms of the V around the resonance
    value = np.array([plan.axis.physical(p) for p in b.p])
    error = np.abs(value - closed_form_grazing(b.omega)) / B_D
    print(f"grazing: {len(b.omega)} points, largest error {error.max():.2e} b_d")
    assert error.max() <= 1e-3


@pytest.mark.slow
def test_fold_curves_match_one_parameter_folds(oscillator_map):
    plan, family, result, _ = oscillator_map
    folds = [b for b in result.boundaries if b.kind == FOLD]
    assert folds
    worst, compared = 0.0, 0
    for ea in np.linspace(0.06, 0.22, 5) * B_D:
        p = plan.axis.scaled(ea)
        on_map = sorted(w for b in folds for w in omega_at(system_of(family, b), b, p))
        system = gearset.assemble(with_dimensionless(design(), te_amplitude=ea / B_D).network())
        from harness.hbm.gear_problem import GearHarmonicBalance
        from harness.hbm.options import HarmonicOptions

        response = frequency_response(
            GearHarmonicBalance(system, HarmonicOptions(harmonics=5)),
            ResponseOptions(*OMEGA, stability=False, continuation=ContinuationOptions(max_points=800)),
        )
        reference = sorted(bif.lam for bif in response.bifurcations if bif.kind == FOLD_KIND)
        assert len(reference) >= 2 and len(on_map) == len(reference), (ea / B_D, on_map, reference)
        worst = max(worst, float(np.abs(np.subtract(on_map, reference)).max()))
        compared += len(reference)
    print(f"folds: {compared} compared at 5 e_a values, largest difference {worst:.2e} in Omega")
    assert worst <= 1e-3


@pytest.mark.slow
def test_cusp_where_two_fold_curves_meet_and_end(oscillator_map):
    plan, family, result, raster = oscillator_map
    cusps = [(m, b) for b in result.boundaries if b.kind == FOLD for m in b.meetings if m.cusp]
    assert cusps, [b.meetings for b in result.boundaries]
    m, _ = min(cusps, key=lambda c: c[0].p)  # the lowest: the jump of the softening resonance
    ea = plan.axis.physical(m.p)
    counts = []
    for factor in (0.8, 1.2):  # one-parameter runs below and above the cusp
        system = gearset.assemble(with_dimensionless(design(), te_amplitude=factor * ea / B_D).network())
        from harness.hbm.gear_problem import GearHarmonicBalance
        from harness.hbm.options import HarmonicOptions

        response = frequency_response(
            GearHarmonicBalance(system, HarmonicOptions(harmonics=5)),
            ResponseOptions(m.omega - 0.15, m.omega + 0.15, stability=False),
        )
        counts.append(sum(bif.kind == FOLD_KIND for bif in response.bifurcations))
    assert counts == [0, 2], (ea / B_D, m.omega, counts)
    # the map: two fold curves above the cusp, bounding a double-valued region; none below
    folds = [b for b in result.boundaries if b.kind == FOLD]
    near = []
    for factor in (0.8, 1.2):
        p = plan.axis.scaled(factor * ea)
        crossings = [
            w for b in folds for w in omega_at(system_of(family, b), b, p) if abs(w - m.omega) < 0.15
        ]
        near.append(sorted(crossings))
    assert len(near[0]) == 0 and len(near[1]) == 2, near
    # the region between them, where the wedge is wider than a few raster cells, is double-valued
    cell = raster.omega[1] - raster.omega[0]
    for factor in (1.5, 2.0, 3.0, 4.0):
        p = plan.axis.scaled(factor * ea)
        pair = sorted(
            w for b in folds for w in omega_at(system_of(family, b), b, p) if abs(w - m.omega) < 0.3
        )
        if len(pair) == 2 and pair[1] - pair[0] > 6 * cell:
            break
    assert raster.label_at(0.5 * sum(pair), p) == DOUBLE_VALUED, (factor, pair)
    assert raster.label_at(m.omega, plan.axis.scaled(0.8 * ea)) != DOUBLE_VALUED
    print(f"cusp at Omega = {m.omega:.4f}, e_a = {ea / B_D:.4f} b_d; folds below/above: {counts}")
