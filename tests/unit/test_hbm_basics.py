"""Harmonic-balance building blocks: Fourier operators, the linear limit against the model's
analytic response, analytic Jacobians against finite differences, option validation."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import gearset
from gearset.harmonics import Harmonic
from gearset.presets import preset, with_dimensionless
from harness.hbm.continuation import correct, iter_sweep
from harness.hbm.fourier import FourierBasis
from harness.hbm.gear_problem import GearHarmonicBalance
from harness.hbm.options import ContinuationOptions, HarmonicOptions, NewtonOptions
from harness.hbm.solve import ResponseOptions

from ..support import reference


def test_fourier_round_trip_and_derivative():
    b = FourierBasis(4, 64)
    rng = np.random.default_rng(1)
    c = rng.normal(size=(3, b.size))
    assert np.allclose(b.to_frequency(b.to_time(c)), c, atol=1e-13)
    # x = 2 + 3 cos(2 t) - sin(4 t) -> x' = -6 sin(2 t) - 4 cos(4 t)
    x = np.zeros(b.size)
    x[0], x[3], x[8] = 2.0, 3.0, -1.0
    th = b.phases
    assert np.allclose(b.synthesis @ x, 2 + 3 * np.cos(2 * th) - np.sin(4 * th))
    assert np.allclose(b.synthesis @ (b.derivative @ x), -6 * np.sin(2 * th) - 4 * np.cos(4 * th))


def _balanced_torque_harmonics(design, amplitude: float, phase: float):
    """Spur pair with torque harmonics in the ratio of the mean torques (no rigid-body drive)."""
    net = design.network()
    t1, t2 = net.torques
    ratio = t2.mean / t1.mean
    torques = (
        dataclasses.replace(t1, harmonics=(Harmonic(1, amplitude, phase),)),
        dataclasses.replace(t2, harmonics=(Harmonic(1, amplitude * ratio, phase),)),
    )
    return dataclasses.replace(net, torques=torques)


@pytest.mark.parametrize("case", ["ravigneaux_te", "spur_te_and_torque"])
def test_linear_limit_matches_forced_response(case):
    if case == "ravigneaux_te":
        design = reference(backlash=0.0, stiffness_ratio=0.0, te_mean=0.4, te_amplitude=0.2)
        system = gearset.assemble(design.network())
    else:
        design = with_dimensionless(preset("spur_pair"), backlash=0.0, te_amplitude=0.3)
        system = gearset.assemble(_balanced_torque_harmonics(design, 20.0, 0.7))
    problem = GearHarmonicBalance(system, HarmonicOptions(harmonics=3))
    q_static = gearset.static_equilibrium(system)
    for omega in (0.2, 0.389, 0.9, 1.287, 1.7):
        pt = correct(problem, problem.static_guess(), omega)
        assert pt.converged, pt.message
        q = problem.rotation_coefficients(pt.x)
        ref = gearset.forced_response(system, problem.mesh_frequency(omega))
        x = q[:, 1] - 1j * q[:, 2]  # x(t) = Re(X e^{iwt}) = a1 cos - Im(X) sin... b1 = -Im X
        assert np.abs(x - ref.rotation).max() <= 1e-8 * np.abs(ref.rotation).max()
        delta = problem.system.mesh_matrix @ q
        d1 = delta[:, 1] - 1j * delta[:, 2] - (system.te_cos[:, 0] - 1j * system.te_sin[:, 0])
        assert np.abs(d1 - ref.deflection).max() <= 1e-8 * np.abs(ref.deflection).max()
        assert np.abs(q[:, 0] - q_static).max() <= 1e-8 * np.abs(q_static).max()
        assert np.abs(q[:, 3:]).max() <= 1e-8 * np.abs(ref.rotation).max()  # no higher harmonics


def _jacobian_fd(problem, x, omega, eps=1e-6):
    jac = np.zeros((problem.size, problem.size))
    for j in range(problem.size):
        xp, xm = x.copy(), x.copy()
        xp[j] += eps
        xm[j] -= eps
        jac[:, j] = (problem.residual(xp, omega) - problem.residual(xm, omega)) / (2 * eps)
    dlam = (problem.residual(x, omega + eps) - problem.residual(x, omega - eps)) / (2 * eps)
    return jac, dlam


@pytest.mark.parametrize(
    "method,harmonics,damping", [("aft", 4, "viscous"), ("df", 1, "viscous"), ("aft", 4, "contact")]
)
def test_analytic_jacobian_matches_finite_differences(method, harmonics, damping):
    """Backlash, parametric stiffness, TE and torque harmonics together; a state with contact
    loss on both flanks so every branch of the dead zone (and of the contact damping model's
    limits) is exercised."""
    design = with_dimensionless(preset("spur_pair"), backlash=1.0, stiffness_ratio=0.2, te_amplitude=0.3)
    design = dataclasses.replace(design, damping_model=damping)
    system = gearset.assemble(_balanced_torque_harmonics(design, 15.0, 0.3))
    problem = GearHarmonicBalance(system, HarmonicOptions(method=method, harmonics=harmonics))
    _assert_jacobian_matches_differences(problem, seed=3, scale=0.6, lam=0.85)


def test_jacobian_on_the_reference_set():
    design = reference(backlash=2.0, stiffness_ratio=0.25, te_mean=0.4, te_amplitude=2.0)
    problem = GearHarmonicBalance(gearset.assemble(design.network()), HarmonicOptions(harmonics=2))
    _assert_jacobian_matches_differences(problem, seed=4, scale=0.5, lam=0.6)


def _assert_jacobian_matches_differences(problem, seed: int, scale: float, lam: float) -> None:
    """The analytic Jacobian and parameter derivative at a random point equal central differences."""
    x = problem.static_guess() + np.random.default_rng(seed).normal(scale=scale, size=problem.size)
    lin = problem.linearise(x, lam)
    jac, dlam = _jacobian_fd(problem, x, lam)
    assert np.abs(lin.jacobian - jac).max() <= 1e-6 * np.abs(jac).max()
    assert np.abs(lin.parameter_derivative - dlam).max() <= 1e-6 * np.abs(dlam).max()


@pytest.mark.parametrize(
    ("make", "problem"),
    [
        (lambda: HarmonicOptions(method="shooting"), "method = 'shooting'"),
        (lambda: HarmonicOptions(harmonics=0), "harmonics = 0"),
        (lambda: HarmonicOptions(harmonics=3, samples=6), "samples = 6: fewer than 2H + 1 = 7"),
        (lambda: HarmonicOptions(method="df", harmonics=3), "harmonics = 3: the describing-function"),
        (lambda: ResponseOptions(omega_min=1.0, omega_max=1.0), "parameter range [1.0, 1.0]"),
        (lambda: ResponseOptions(omega_min=1.5, omega_max=0.5), "parameter range [1.5, 0.5]"),
        (lambda: ResponseOptions(omega_min=-0.1, omega_max=0.5), "Omega_min = -0.1"),
        (lambda: ResponseOptions(mode="jump"), "mode = 'jump'"),
        (lambda: NewtonOptions(method="secant"), "corrector = 'secant'"),
        (lambda: ContinuationOptions(step=1.0, max_step=0.1), "step = 1.0, max_step = 0.1"),
        (lambda: ContinuationOptions(target_angle=0.0), "target_angle = 0.0"),
    ],
)
def test_invalid_options_name_the_option_and_its_value(make, problem):
    with pytest.raises(gearset.ParameterError) as info:
        make()
    assert any(problem in p for p in info.value.problems), info.value.problems


def test_every_problem_of_an_option_set_is_listed_at_once():
    with pytest.raises(gearset.ParameterError) as info:
        ResponseOptions(omega_min=2.0, omega_max=1.0, mode="jump", sweep_step=0.0, max_branches=0)
    assert len(info.value.problems) == 4, info.value.problems
    HarmonicOptions(harmonics=3, samples=7)  # N = 2H + 1 is the smallest allowed


def test_unbalanced_mean_torque_is_rejected():
    design = dataclasses.replace(preset("spur_pair"), output_torque=-50.0)
    with pytest.raises(gearset.ParameterError, match="equilibrium"):
        gearset.assemble(design.network())
    system = gearset.assemble(design.network(), require_equilibrium=False)
    with pytest.raises(ValueError, match="equilibrium"):
        GearHarmonicBalance(system)


def test_rolling_excitation_is_rejected():
    design = dataclasses.replace(preset("spur_pair"), excitation="rolling")
    with pytest.raises(ValueError, match="prescribed"):
        GearHarmonicBalance(gearset.assemble(design.network()))


def test_non_convergence_is_reported_per_point():
    design = with_dimensionless(preset("spur_pair"), backlash=1.0, te_amplitude=0.1)
    problem = GearHarmonicBalance(gearset.assemble(design.network()), HarmonicOptions(harmonics=5))
    pts = list(iter_sweep(problem, problem.static_guess(), [0.6, 0.7], NewtonOptions(max_iterations=1)))
    assert [p.converged for p in pts] == [False, False]
    assert all(p.status == "max_iterations" and "no convergence" in p.message for p in pts)


def test_weighted_harmonic_products_equal_the_direct_sum():
    """P diag(w) Gamma from the weights' Fourier sums equals the N-long product, for any N."""
    from harness.hbm.fourier import FourierBasis
    from harness.hbm.gear_problem import weighted_products

    rng = np.random.default_rng(1)
    for harmonics, samples in ((3, 7), (5, 160), (20, 640)):
        b = FourierBasis(harmonics, samples)
        w = rng.random((samples, 3))
        direct = (b.analysis[None] * w.T[:, None, :]) @ b.synthesis
        assert np.abs(weighted_products(w, harmonics) - direct).max() < 1e-13
