"""Kinematic ratios against Willis' formulas, null-space sizes and static torque equilibrium."""

from __future__ import annotations

import dataclasses

import pytest

from gearset import ParameterError, assemble, kinematic_speeds
from gearset.presets import RavigneauxDesign, SimplePlanetaryDesign, SpurPairDesign

D = RavigneauxDesign()


def ravigneaux_willis(fixed: str, d: RavigneauxDesign = D) -> dict[str, float]:
    """Speeds relative to the carrier from the two Willis equations of a Ravigneaux set,
    (w_s2 - w_c) = -(z_r/z_s2) (w_r - w_c) and (w_s1 - w_c) = +(z_r/z_s1) (w_r - w_c),
    solved for the member ``fixed`` at rest. Returns absolute speeds with w_r - w_c = 1."""
    rel = {"r": 1.0, "s2": -d.z_r / d.z_s2, "s1": d.z_r / d.z_s1, "c": 0.0}
    w_c = -rel[fixed]  # absolute = rel + w_c, and the fixed one must be 0
    speeds = {k: v + w_c for k, v in rel.items()}
    # planets relative to the carrier: z_b w_b = z_r (w_r - w_c); z_a w_a = -z_b w_b
    speeds["b"] = d.z_r / d.z_b * 1.0
    speeds["a"] = -d.z_b * speeds["b"] / d.z_a
    return speeds


POWER_FLOWS = [("r", "s1", "s2"), ("r", "s1", "c"), ("s2", "s1", "r"), ("c", "s1", "r"), ("s1", "s2", "c")]


@pytest.mark.parametrize(("fixed", "inp", "out"), POWER_FLOWS)
def test_ravigneaux_speed_ratios_match_willis(fixed, inp, out):
    design = dataclasses.replace(D, fixed=fixed, input_member=inp, output_member=out)
    system = assemble(design.network())
    model = kinematic_speeds(system, inp)
    willis = ravigneaux_willis(fixed)
    scale = 1.0 / willis[inp]
    for member in ("s1", "s2", "r", "c"):
        if member != fixed:
            assert model[member] == pytest.approx(willis[member] * scale, rel=1e-12, abs=1e-12)
    for n in range(1, D.n_planets + 1):
        assert model[f"a{n}"] == pytest.approx(willis["a"] * scale, rel=1e-12)
        assert model[f"b{n}"] == pytest.approx(willis["b"] * scale, rel=1e-12)


def test_paper_case_ratios_in_closed_form():
    system = assemble(D.network())
    speeds = kinematic_speeds(system, "c")
    assert speeds["s1"] == pytest.approx(1 - D.z_r / D.z_s1, rel=1e-12)
    assert speeds["s2"] == pytest.approx(1 + D.z_r / D.z_s2, rel=1e-12)


@pytest.mark.parametrize(("fixed", "inp", "out"), POWER_FLOWS)
def test_output_torque_from_power_balance(fixed, inp, out):
    design = dataclasses.replace(D, fixed=fixed, input_member=inp, output_member=out)
    torques = {t.member: t.mean for t in design.network().torques}
    willis = ravigneaux_willis(fixed)
    expected = -design.input_torque * willis[inp] / willis[out]
    assert torques[out] == pytest.approx(expected, rel=1e-10)


def test_paper_ring_fixed_torque_ratio():
    torques = {t.member: t.mean for t in D.network().torques}
    ratio = (D.z_r / D.z_s1 - 1) / (1 + D.z_r / D.z_s2)
    assert torques["s2"] == pytest.approx(150.0 * ratio, rel=1e-12)


def test_paper_392_Nm_is_rejected_with_the_required_value():
    design = dataclasses.replace(D, output_torque=392.0)
    required = 150.0 * (D.z_r / D.z_s1 - 1) / (1 + D.z_r / D.z_s2)
    network = design.network()
    with pytest.raises(ParameterError) as info:
        assemble(network)
    message = str(info.value)
    assert "392" in message and f"{required:.6g}" in message


def test_null_space_sizes():
    ring_fixed = assemble(D.network())
    assert ring_fixed.rigid_modes.shape[1] == 1
    free = dataclasses.replace(D.network(), fixed=(), torques=())
    assert assemble(free, require_equilibrium=False).rigid_modes.shape[1] == 2
    # and the 12 x 10 mesh map has rank 8 (the 12 deflections are not independent)
    import numpy as np

    assert np.linalg.matrix_rank(assemble(free, require_equilibrium=False).mesh_matrix) == 8


def test_simple_planetary_and_spur_pair():
    sp = SimplePlanetaryDesign()
    speeds = kinematic_speeds(assemble(sp.network()), "c")
    assert speeds["s"] == pytest.approx(1 + sp.z_r / sp.z_s, rel=1e-12)
    torques = {t.member: t.mean for t in sp.network().torques}
    assert torques["c"] == pytest.approx(-sp.input_torque * (1 + sp.z_r / sp.z_s), rel=1e-12)
    pair = SpurPairDesign()
    speeds = kinematic_speeds(assemble(pair.network()), "g1")
    assert speeds["g2"] == pytest.approx(-pair.z_1 / pair.z_2, rel=1e-12)
