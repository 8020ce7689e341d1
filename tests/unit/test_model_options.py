"""Model options: torque ripple validation, contact-only mesh damping, the fixed member's mass in
eq. 3b, and what the mean transmission error does. References are written here: ElastoBacklash's
force law, an energy balance and a complex linear solve."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import simpson

from gearset import Simulator, StepPolicy, assemble, scales
from gearset.element import mesh_force
from gearset.errors import ParameterError
from gearset.params_io import apply_overrides
from gearset.presets import SpurPairDesign, ravigneaux_reference, with_dimensionless
from gearset_fmu.interface import design_field_names

from ..support import assert_problems_listed, elastobacklash, reference


# --------------------------------------------------------------------------- torque ripple
def test_ripple_fields_validate_all_at_once():
    bad = dict(
        input_ripple_amplitude_1=math.nan,
        output_ripple_phase_2=math.inf,
        damping_model="coulomb",
        fixed_member_damping="heavy",
    )
    assert_problems_listed(
        lambda: SpurPairDesign(**bad).network(),
        "input_ripple_amplitude_1 = nan",
        "output_ripple_phase_2 = inf",
        "damping_model = 'coulomb'",
        "fixed_member_damping = 'heavy'",
    )


# --------------------------------------------------------------------------- contact-only damping
def _rattling_spur_pair(model: str):
    """A spur pair with backlash in free vibration: it leaves contact and hits both flanks."""
    d = SpurPairDesign(backlash=1e-4, damping_ratio=0.05, damping_model=model, input_torque=0.0)
    system = assemble(d.network())
    sim = Simulator(system)
    y0 = sim.static_state()
    n = system.n_dof
    g = system.mesh_matrix[0]
    y0[n : 2 * n] = 2.0 * g / (g @ g)  # delta' = 2 m/s, rigid-body speed zero
    w = scales(system.network).frequency
    traj = sim.run(40 * 2 * math.pi / w, w, y0=y0, policy=StepPolicy(64, 400))
    return system, traj


def test_contact_damping_is_elastobacklash_and_zero_in_the_gap():
    system, traj = _rattling_spur_pair("contact")
    delta, rate, force = traj.deflection[:, 0], traj.deflection_rate[:, 0], traj.force[:, 0]
    hb = system.half_backlash[0]
    k, c = system.mean_stiffness[0], system.damping[0]
    state = traj.contact_state[:, 0]
    assert {-1, 0, 1} <= set(state.tolist())  # both flanks and the gap are visited
    np.testing.assert_allclose(
        force, elastobacklash(delta, rate, k, c, hb), rtol=0, atol=1e-9 * np.abs(force).max()
    )
    assert np.all(force[state == 0] == 0.0)  # no damping force while separated
    elastic = k * (delta - np.clip(delta, -hb, hb))
    assert np.all(np.abs(force) <= 2 * np.abs(elastic))  # so no jump where the contact starts
    assert np.all(force * state >= 0)  # and it never pulls
    # the check says no to the paper's viscous model, whose damping acts in the gap
    _, viscous = _rattling_spur_pair("viscous")
    gap = viscous.contact_state[:, 0] == 0
    assert np.abs(viscous.force[gap, 0]).max() > 1e-3 * np.abs(viscous.force[:, 0]).max()


def test_contact_force_is_continuous_at_the_contact_point():
    k, c, hb = 3e8, 2e3, 5e-5
    for rate in (-3.0, -0.1, 0.1, 3.0):  # approaching or leaving, at any speed
        for sign in (1, -1):
            inside, outside = sign * (hb - 1e-12), sign * (hb + 1e-12)
            assert mesh_force(inside, rate, k, c, hb, 1.0) == 0.0
            assert abs(mesh_force(outside, rate, k, c, hb, 1.0)) <= 2.001 * k * 1e-12  # <= 6e-4 N
            assert abs(mesh_force(outside, rate, k, c, hb, 0.0)) > 0.9 * c * abs(rate)  # viscous jumps


def test_energy_balance_with_contact_damping():
    """Dissipated work (damping part of the force times delta') equals the loss of kinetic plus
    elastic energy, computed here from M, G and k (no external work: zero torque, no TE)."""
    system, traj = _rattling_spur_pair("contact")
    n = system.n_dof
    v = traj.states[:, n : 2 * n]
    delta, rate = traj.deflection[:, 0], traj.deflection_rate[:, 0]
    hb, k, c = system.half_backlash[0], system.mean_stiffness[0], system.damping[0]
    f = delta - np.clip(delta, -hb, hb)
    energy = 0.5 * np.einsum("ti,ij,tj->t", v, system.mass, v) + 0.5 * k * f**2
    damping_force = elastobacklash(delta, rate, k, c, hb) - k * f
    dissipated = simpson(damping_force * rate, x=traj.times)
    assert energy[-1] < 0.5 * energy[0]  # most of the energy is gone: the balance is not trivial
    assert abs(energy[0] - energy[-1] - dissipated) / energy[0] < 1e-4
    # the viscous dissipation c delta'^2 over the same motion would not balance
    assert abs(energy[0] - energy[-1] - simpson(c * rate**2, x=traj.times)) / energy[0] > 1e-2


def test_describing_functions_refuse_contact_damping_with_every_mesh_named():
    from harness.hbm.gear_problem import GearHarmonicBalance
    from harness.hbm.options import HarmonicOptions

    design = dataclasses.replace(reference(backlash=2.0), damping_model="contact")
    system = assemble(design.network())
    with pytest.raises(ParameterError) as info:
        GearHarmonicBalance(system, HarmonicOptions(method="df", harmonics=1))
    assert len(info.value.problems) == system.n_mesh
    assert "mesh rb[3].damping_model = 'contact'" in info.value.problems[system.mesh_index("rb[3]")]
    GearHarmonicBalance(system)  # the AFT method follows the contact model


# --------------------------------------------------------------------------- fixed member in eq. 3b
def test_rigid_fixed_member_damping_by_hand():
    """c = 2 xi sqrt(k / sum r_b^2 / I): the rigid ring drops its term from the sum."""
    base = ravigneaux_reference()
    own = assemble(base.network())
    rigid = assemble(dataclasses.replace(base, fixed_member_damping="rigid").network())
    members = {m.name: m for m in base.members()}
    inv = {name: members[name].base_radius ** 2 / members[name].inertia for name in ("b1", "r")}
    k = own.mesh_index("rb[1]")
    xi, k_rb = base.damping_ratio, base.k_rb
    assert own.damping[k] == pytest.approx(2 * xi * math.sqrt(k_rb / (inv["b1"] + inv["r"])), rel=1e-12)
    assert rigid.damping[k] == pytest.approx(2 * xi * math.sqrt(k_rb / inv["b1"]), rel=1e-12)
    ratio = rigid.damping[k] / own.damping[k]
    assert ratio == pytest.approx(1.189, abs=5e-4)  # 18.9 % more damping on the r-b meshes
    ring_meshes = [i for i, name in enumerate(own.mesh_names) if name.startswith("rb")]
    others = [i for i in range(own.n_mesh) if i not in ring_meshes]
    np.testing.assert_array_equal(rigid.damping[others], own.damping[others])
    assert np.all(rigid.damping[ring_meshes] > own.damping[ring_meshes])


def _linear_amplitude(system, w: float, mesh: int) -> float:
    """Complex amplitude of a mesh deflection under the first TE harmonic, by a direct solve of
    (K - w^2 M + i w C) Q = G^T (k + i w c) E (in-phase TE, E the per-mesh complex amplitude)."""
    g = system.mesh_matrix
    big_k = g.T @ (system.mean_stiffness[:, None] * g)
    big_c = g.T @ (system.damping[:, None] * g)
    e = system.te_cos[:, 0] - 1j * system.te_sin[:, 0]
    rhs = g.T @ ((system.mean_stiffness + 1j * w * system.damping) * e)
    q = np.linalg.solve(big_k - w**2 * system.mass + 1j * w * big_c, rhs)
    return complex(g[mesh] @ q - e[mesh])


@pytest.mark.parametrize("convention", ["own_inertia", "rigid"])
def test_both_conventions_reach_the_dynamics(convention):
    """Linear set (no backlash, constant stiffness), TE excitation at Omega 0.6: the time
    integration's s2-b1 amplitude equals the complex linear solve with that convention's c."""
    design = dataclasses.replace(reference(te_amplitude=2.0, te_mean=0.4), fixed_member_damping=convention)
    system = assemble(design.network())
    sc = scales(system.network)
    w = sc.frequency_from_dimensionless(0.6)
    period = 2 * math.pi / w
    traj = Simulator(system).run(300 * period, w, policy=StepPolicy(64, 16), dt=period / 64)
    k = system.mesh_index("s2b[1]")
    last = traj.deflection[-640:, k]
    amplitude = abs(_linear_amplitude(system, w, k))
    assert 0.5 * np.ptp(last) == pytest.approx(amplitude, rel=2e-3)


def test_rigid_convention_changes_the_s2b1_response_at_omega_06():
    design = reference(te_amplitude=2.0, te_mean=0.4)
    w = scales(design.network()).frequency_from_dimensionless(0.6)
    amp = {}
    for convention in ("own_inertia", "rigid"):
        system = assemble(dataclasses.replace(design, fixed_member_damping=convention).network())
        amp[convention] = abs(_linear_amplitude(system, w, system.mesh_index("s2b[1]")))
    change = amp["rigid"] / amp["own_inertia"] - 1
    assert change > 0.1  # it matters: measured +27.0 % in this linear set (README, eq. 3b)


# --------------------------------------------------------------------------- mean TE
def _deflection(network, omega: float = 0.6, periods: int = 20):
    system = assemble(network)
    sc = scales(network)
    w = sc.frequency_from_dimensionless(omega)
    period = 2 * math.pi / w
    return Simulator(system).run(periods * period, w, policy=StepPolicy(64, 16), dt=period / 64).deflection


@pytest.mark.parametrize("phasing", ["in_phase", "sequential"])
def test_identical_mean_te_is_absorbed_by_a_rotation(phasing):
    """G q0 = e_m 1 has a solution (the ones vector lies in the range of G), so q -> q + q0 maps
    every motion without mean TE onto one with it: the deflection G q - e does not change, with
    either phasing, through backlash and stiffness fluctuation alike."""
    base = dataclasses.replace(
        reference(backlash=2.0, stiffness_ratio=0.25, te_amplitude=2.0), mesh_phasing=phasing
    )
    without = _deflection(base.network())
    with_em = _deflection(with_dimensionless(base, te_mean=0.4).network())
    # rounding only: ~1e-20 m at the start, grown to ~1e-15 m by 20 periods of rattling
    assert np.abs(with_em - without).max() < 1e-12
    assert np.ptp(without[:, 1]) > 2 * 50e-6  # the motion is not trivial: it rattles


def test_mean_te_on_one_mesh_changes_the_response():
    """A mean TE that differs between meshes is not a rotation: it loads the meshes statically
    (here 0.4 b_d on s2-b1 only; without backlash, whose static solver start would need it)."""
    base = reference(stiffness_ratio=0.25, te_amplitude=2.0)
    net = base.network()
    meshes = tuple(
        dataclasses.replace(m, te_mean=0.4 * 50e-6) if m.name == "s2b[1]" else m for m in net.meshes
    )
    without = _deflection(net)
    with_em = _deflection(dataclasses.replace(net, meshes=meshes))
    assert np.abs(with_em - without).max() > 0.1 * 50e-6


def test_overrides_accept_the_new_fmu_names():
    d = apply_overrides(
        ravigneaux_reference(),
        ["mesh.fixed_member_damping=rigid", "load.input_ripple_phase[2]=0.5"],
        design_field_names(),
    )
    assert (d.fixed_member_damping, d.input_ripple_phase_2) == ("rigid", 0.5)
