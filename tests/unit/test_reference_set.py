"""The reconstructed reference set: geometry, calibration, JSON and the params command."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from gearset import assemble, forced_response, scales
from gearset.linear import in_phase_te_response
from gearset.params_io import apply_overrides, load_design, save_design
from gearset.presets import preset
from gearset.presets.reference import (
    PAPER_RESONANCES,
    calibrate_lumped_inertias,
    dominant_resonances,
)

REF = preset("ravigneaux_reference")


def test_geometry_closes():
    d = REF
    assert d.z_r == d.z_s2 + 2 * d.z_b
    r_a, r_b = d.module * (d.z_s1 + d.z_a) / 2, d.module * (d.z_s2 + d.z_b) / 2
    a_ab = d.module * (d.z_a + d.z_b) / 2
    assert abs(r_a - r_b) < a_ab < r_a + r_b
    # equally spaced planets assemble when both sun-ring tooth sums divide by the planet count
    assert (d.z_r + d.z_s2) % d.n_planets == 0 and (d.z_r - d.z_s1) % d.n_planets == 0
    assert not d.problems()


def test_assembled_equations_carry_the_papers_base_study():
    """Table 2's stiffnesses and the base study (b = 2, C_k = 0.25, e_m = 0.4, e_a = 2 with b_d =
    50 um, T_s1 = 150 N m) reach every mesh of the assembled equations the kernel integrates."""
    system = assemble(REF.network())
    paper_k = {"s1a": 5.028e8, "s2b": 4.809e8, "ab": 4.015e8, "rb": 2.529e8}
    kinds = [name.split("[")[0] for name in system.mesh_names]
    assert sorted(set(kinds)) == sorted(paper_k) and len(kinds) == 4 * 3
    b_d = 50e-6
    for m, kind in enumerate(kinds):
        assert system.mean_stiffness[m] == pytest.approx(paper_k[kind], rel=1e-12)
        assert system.half_backlash[m] == pytest.approx(2 * b_d / 2, rel=1e-12)
        assert system.te_mean[m] == pytest.approx(0.4 * b_d, rel=1e-12)
        assert np.hypot(system.te_cos[m, 0], system.te_sin[m, 0]) == pytest.approx(2 * b_d, rel=1e-12)
        k_first = np.hypot(system.stiffness_cos[m, 0], system.stiffness_sin[m, 0])
        assert k_first == pytest.approx(0.25 * paper_k[kind], rel=1e-12)
    assert system.torque_mean[system.index("s1")] == pytest.approx(150.0)
    assert scales(system.network).length == b_d


def _peaks_of_response_curve(design) -> list[tuple[float, float]]:
    """Local maxima of max_k |delta_k| under in-phase TE on a fine grid (independent of the
    modal code path the calibration uses)."""
    system = assemble(design.network())
    w_d = scales(system.network).frequency
    grid = np.linspace(0.02, 2.0, 4000)
    amp = np.array([np.abs(in_phase_te_response(system, o * w_d).deflection).max() for o in grid])
    inner = (amp[1:-1] > amp[:-2]) & (amp[1:-1] > amp[2:])
    return sorted(zip(amp[1:-1][inner], grid[1:-1][inner]), reverse=True)


def test_two_dominant_in_phase_resonances_at_paper_values():
    strongest = sorted(omega for _, omega in _peaks_of_response_curve(REF)[:2])
    for found, target in zip(strongest, PAPER_RESONANCES):
        assert found == pytest.approx(target, rel=0.01)
    assert dominant_resonances(REF) == pytest.approx(PAPER_RESONANCES, rel=1e-3)


def test_calibration_reproduces_the_stored_inertias():
    start = dataclasses.replace(REF, shaft_inertia_s1=2e-3, carrier_inertia=0.03)
    fitted = calibrate_lumped_inertias(start)
    assert fitted.shaft_inertia_s1 == pytest.approx(REF.shaft_inertia_s1, rel=1e-3)
    assert fitted.carrier_inertia == pytest.approx(REF.carrier_inertia, rel=1e-3)


def test_linear_response_uses_the_te_of_the_design():
    system = assemble(dataclasses.replace(REF, backlash=0.0, stiffness_ratio=0.0).network())
    w = scales(system.network).frequency_from_dimensionless(0.389)
    unit = in_phase_te_response(system, w).deflection
    design = forced_response(system, w).deflection
    assert np.allclose(design, unit * REF.te_amplitude, rtol=1e-10, atol=0)


def test_json_round_trip(tmp_path):
    path = tmp_path / "set.json"
    changed = apply_overrides(REF, ["damping_ratio=0.07", "output_torque=none", "n_planets=4"])
    save_design(changed, path)
    assert load_design(path) == changed
    assert json.loads(path.read_text())["units"] == "SI"


def test_params_command_prints_derived_quantities():
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "harness",
            "params",
            "--preset",
            "ravigneaux_reference",
            "--set",
            "damping_ratio=0.06",
            "--json",
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    report = json.loads(out.stdout)
    d = report["derived"]
    assert report["parameters"]["damping_ratio"] == 0.06
    for key in (
        "mass_matrix_kg_m2",
        "mesh_matrix_m_per_rad",
        "mean_stiffness_N_per_m",
        "damping_N_s_per_m",
        "backlash_m",
        "te_mean_m",
        "torques_N_m",
        "w_d_rad_per_s",
        "b_d_m",
        "natural_frequencies_dimensionless",
        "in_phase_excited",
    ):
        assert key in d
    assert len(d["mesh_matrix_m_per_rad"]) == 12 and len(d["mass_matrix_kg_m2"]) == 9
    w_d = math.sqrt(
        5.028e8
        * (
            d["members"]["a1"]["base_radius_m"] ** 2 / d["members"]["a1"]["inertia_kg_m2"]
            + d["members"]["s1"]["base_radius_m"] ** 2 / d["members"]["s1"]["inertia_kg_m2"]
        )
    )
    assert d["w_d_rad_per_s"] == pytest.approx(w_d, rel=1e-12)
