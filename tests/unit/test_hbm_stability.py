"""Floquet stability from the monodromy matrix, period doubling and period-n branches, checked
against independent references: Liouville's identity, a monodromy found by scipy from the
model's own right-hand side, the damped Mathieu equation's first instability tongue, and time
integration of the model.

Main case: the 1-DOF backlash oscillator (spur pair, b = 1) driven by torque ripple of 1.5 times
the mean load, damping ratio 0.03. Over Omega 0.8..1.6 its period-1 branch loses stability at a
period doubling near 1.26; the period-2 branch born there is stable down to about 1.0, where it
doubles again."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import gearset
from gearset.integrator import workspace
from gearset.kernel import entry_point
from gearset.presets import preset, with_dimensionless
from harness.hbm.branching import simulate_steady_state, start_from_simulation
from harness.hbm.continuation import CLOSED, Arclength, correct
from harness.hbm.gear_problem import GearHarmonicBalance
from harness.hbm.options import ContinuationOptions, HarmonicOptions
from harness.hbm.output import summarise
from harness.hbm.problem import Linearisation
from harness.hbm.solve import ResponseOptions, frequency_response
from harness.hbm.stability import FOLD, NEIMARK_SACKER, PERIOD_DOUBLING, floquet

RANGE = (0.8, 1.6)


@pytest.fixture(scope="module")
def oscillator(backlash_oscillator):
    system = backlash_oscillator()
    problem = GearHarmonicBalance(system, HarmonicOptions(harmonics=20))
    result = frequency_response(
        problem, ResponseOptions(*RANGE, doublings=1, continuation=ContinuationOptions(max_points=1500))
    )
    return system, problem, result


def liouville_product(problem: GearHarmonicBalance, omega: float) -> float:
    """exp(integral of tr A over one period): tr A = -tr(M_e^-1 C_e) for viscous damping,
    from the system matrices alone."""
    e = problem.elastic_basis
    s = problem.system
    me, ce = e.T @ s.mass @ e, e.T @ s.damping_matrix() @ e
    return math.exp(-np.trace(np.linalg.solve(me, ce)) * problem.period_seconds(omega))


class ScipyFlow:
    """One period of the model's right-hand side (the compiled kernel ``rhs``) integrated by
    scipy's DOP853, from the harmonic-balance state at phase 0 with its elastic part replaced:
    z = [a, a'] (elastic coordinates, M-orthogonal projection) -> z after one period."""

    def __init__(self, problem: GearHarmonicBalance, x: np.ndarray, omega: float, rtol: float) -> None:
        sim, s = problem.simulator, problem.system
        self.w, self.period, self.rtol = problem.mesh_frequency(omega), problem.period_seconds(omega), rtol
        self.rhs, self.work, self.args = entry_point("rhs"), workspace(sim.data), sim.args
        self.zeros, self.out = np.zeros(s.n_dof), np.zeros(2 * s.n_dof + 1)
        self.y0 = problem.states_at(problem.coefficients(x), self.w, np.zeros(1))[0]
        self.e, self.n = problem.elastic_basis, s.n_dof
        self.project = np.linalg.solve(self.e.T @ s.mass @ self.e, self.e.T @ s.mass)
        ne = self.e.shape[1]
        self.scale = np.concatenate([np.full(ne, problem.x_scale), np.full(ne, problem.x_scale * self.w)])
        self.start = np.concatenate(
            [self.project @ self.y0[: self.n], self.project @ self.y0[self.n : 2 * self.n]]
        )

    def _f(self, t: float, y: np.ndarray) -> np.ndarray:
        self.rhs(
            t, np.ascontiguousarray(y), self.w, self.zeros, self.zeros, 0.0, self.args, self.work, self.out
        )
        return self.out.copy()

    def __call__(self, z: np.ndarray) -> np.ndarray:
        n, ne = self.n, self.e.shape[1]
        y = self.y0.copy()
        y[:n] += self.e @ (z[:ne] - self.start[:ne])
        y[n : 2 * n] += self.e @ (z[ne:] - self.start[ne:])
        sol = solve_ivp(self._f, (0.0, self.period), y, method="DOP853", rtol=self.rtol, atol=1e-30)
        yt = sol.y[:, -1]
        return np.concatenate([self.project @ yt[:n], self.project @ yt[n : 2 * n]])

    def monodromy(self, z: np.ndarray) -> np.ndarray:
        """By central differences of relative size 1e-5."""
        phi = np.zeros((z.size, z.size))
        for j in range(z.size):
            dz = np.zeros(z.size)
            dz[j] = 1e-5 * self.scale[j]
            phi[:, j] = (self(z + dz) - self(z - dz)) / (2 * dz[j])
        return phi


def scipy_monodromy(problem: GearHarmonicBalance, x: np.ndarray, omega: float) -> np.ndarray:
    """Monodromy in elastic coordinates by central differences of the scipy flow from the
    harmonic-balance state."""
    flow = ScipyFlow(problem, x, omega, rtol=1e-11)
    return flow.monodromy(flow.start)


def shooting_multipliers(problem: GearHarmonicBalance, x: np.ndarray, omega: float) -> np.ndarray:
    """Floquet multipliers of the time integration's own periodic orbit: Newton on z(T) = z
    with the finite-difference monodromy (started from the harmonic-balance state), then the
    monodromy there. At rtol 1e-12 they agree to 1e-6 with a run that stops at every contact
    switch, so they are known to far better than 1e-4."""
    flow = ScipyFlow(problem, x, omega, rtol=1e-12)
    z = flow.start
    for _ in range(6):
        phi = flow.monodromy(z)
        step = np.linalg.solve(phi - np.eye(z.size), z - flow(z))
        z = z + step
        if np.all(np.abs(step) < 1e-10 * flow.scale):
            break
    return np.linalg.eigvals(flow.monodromy(z))


def test_liouville_identity_on_the_oscillator(oscillator):
    _, problem, result = oscillator
    periods = {r.period for r in result.converged()}
    assert periods == {1, 2}
    worst = 0.0
    for rec in result.converged():
        expected = liouville_product(problem.with_period(rec.period), rec.omega)
        got = np.prod(rec.stability.multipliers).real
        worst = max(worst, abs(got / expected - 1))
    assert worst < 1e-6, worst
    print(f"Liouville, 1-DOF: worst relative error {worst:.2e} over {len(result.converged())} points")


def test_liouville_identity_on_the_reference_set():
    design = with_dimensionless(
        preset("ravigneaux_reference"), backlash=2.0, stiffness_ratio=0.25, te_mean=0.4, te_amplitude=0.2
    )
    problem = GearHarmonicBalance(gearset.assemble(design.network()), HarmonicOptions(harmonics=8))
    result = frequency_response(
        problem, ResponseOptions(0.45, 0.7, continuation=ContinuationOptions(max_points=40))
    )
    worst = 0.0
    for rec in result.converged():
        got = np.prod(rec.stability.multipliers).real
        worst = max(worst, abs(got / liouville_product(problem, rec.omega) - 1))
    assert len(result.converged()) >= 10
    # RK4 of the variational equation at 96 steps per period of the highest natural frequency
    assert worst < 1e-4, worst
    print(f"Liouville, reference set: worst relative error {worst:.2e}")


def test_monodromy_converges_under_step_refinement(oscillator, monkeypatch):
    """Halving the variational step shrinks the multiplier error about 16-fold (RK4 with every
    contact switch on the grid): the integration, not a modelling error, sets the accuracy."""
    import harness.hbm.gear_problem as gp

    _, problem, result = oscillator
    rec = next(r for r in result.converged() if r.period == 1 and r.omega > 1.3)
    x = problem.pack(np.linalg.lstsq(problem.elastic_basis, rec.rotation, rcond=None)[0])
    mus = []
    for per_mesh in (16, 32, 64, 512):
        monkeypatch.setattr(gp, "VARIATIONAL_STEPS", gearset.StepPolicy(per_mesh, 8))
        mus.append(np.sort_complex(floquet(problem.monodromy(x, rec.omega)).multipliers))
    e1, e2, e3 = (np.abs(m - mus[-1]).max() for m in mus[:3])
    assert e2 < e1 / 10 and e3 < e2 / 10, (e1, e2, e3)


def test_labels_agree_with_a_scipy_monodromy(oscillator):
    _, problem, result = oscillator
    points = result.converged()[::3]
    compared = agree = 0
    worst = 0.0
    for rec in points:
        prob = problem.with_period(rec.period)
        x = prob.pack(np.linalg.lstsq(prob.elastic_basis, rec.rotation, rcond=None)[0])
        reference = np.linalg.eigvals(scipy_monodromy(prob, x, rec.omega))
        if abs(np.abs(reference).max() - 1.0) < 0.03:
            continue
        compared += 1
        agree += rec.stability.stable == bool(np.abs(reference).max() < 1.0)
        # the two runs follow slightly different orbits (H = 20 truncation moves the contact
        # switches), so the multipliers agree to that order (1e-4 typically, 1e-2 at the
        # hardest impacts), not to the integration error; a wrong selection is off by O(1)
        mu = np.sort_complex(rec.stability.multipliers)
        worst = max(worst, float(np.abs(mu - np.sort_complex(reference)).max()))
    assert compared >= 30
    assert agree >= 0.99 * compared, (agree, compared)
    assert worst < 1.5e-2, worst
    print(f"labels: {agree} of {compared} agree with the scipy monodromy; multipliers within {worst:.2e}")


def test_labels_across_the_period_doubling_window(oscillator):
    """Within 0.3 % of Omega around the period-1 branch's period doubling the largest |mu| is
    0.99..1.012: the points the label agreement above leaves out. Their multipliers match the
    time integration's own periodic orbit (shooting) to 2e-4 (the H = 20 truncation; the
    reference itself is good to ~1e-6), so the labels are decided, the weakly unstable ones too."""
    _, problem, result = oscillator
    pd = max(b.lam for b in result.bifurcations if b.kind == PERIOD_DOUBLING and b.period == 1)
    start = min((r for r in result.converged() if r.period == 1), key=lambda r: abs(r.omega - pd))
    x = problem.pack(np.linalg.lstsq(problem.elastic_basis, start.rotation, rcond=None)[0])
    labels = []
    for omega in (pd - 0.003, pd - 0.001, pd + 0.002):
        pt = correct(problem, x, omega)
        assert pt.converged, pt.message
        got = floquet(problem.monodromy(pt.x, omega))
        reference = shooting_multipliers(problem, pt.x, omega)
        mu, mu_ref = got.multipliers, reference[np.argmax(np.abs(reference))]
        assert abs(got.max_modulus - abs(mu_ref)) < 2e-4, (omega, mu, reference)
        assert mu[np.argmax(np.abs(mu))].real < 0 and mu_ref.real < 0  # the window of the doubling
        assert got.stable == (abs(mu_ref) < 1.0), (omega, got.max_modulus, abs(mu_ref))
        labels.append((got.label, abs(mu_ref)))
    assert [label for label, _ in labels] == ["unstable", "unstable", "stable"], labels
    assert all(1.003 < m < 1.02 for _, m in labels[:2])  # weakly unstable
    print(f"period doubling at {pd:.5f}: labels and reference |mu| {labels}")


def test_a_one_dof_system_reports_no_neimark_sacker_point(oscillator):
    _, _, result = oscillator
    kinds = {b.kind for b in result.bifurcations}
    assert PERIOD_DOUBLING in kinds and FOLD in kinds
    assert NEIMARK_SACKER not in kinds
    for rec in result.converged():
        mu = rec.stability.multipliers
        assert not np.any((np.abs(mu.imag) > 0) & (np.abs(mu) > 1.0)), (rec.omega, mu)


def test_period_doubling_unstable_points_leave_period_one(oscillator):
    """Integrated from the harmonic-balance state, a period-1 solution labelled unstable through
    -1 does not repeat after one mesh period but settles into a period-2 motion."""
    system, problem, result = oscillator
    pd = max(b.lam for b in result.bifurcations if b.kind == PERIOD_DOUBLING and b.period == 1)
    cases = [
        r
        for r in result.converged()
        if r.period == 1 and not r.stability.stable and pd - 0.1 < r.omega < pd - 0.02
    ]
    assert cases
    for rec in cases[:: max(1, len(cases) // 3)]:
        mu = rec.stability.multipliers
        assert mu[np.argmax(np.abs(mu))].real < -1.0  # unstable through -1, not through +1
        x = problem.pack(np.linalg.lstsq(problem.elastic_basis, rec.rotation, rcond=None)[0])
        y0 = problem.states_at(problem.coefficients(x), problem.mesh_frequency(rec.omega), np.zeros(1))[0]
        ti = simulate_steady_state(problem, rec.omega, 1, settle_periods=300, y0=y0)
        assert ti.spread > 1e-2, (rec.omega, ti.spread)
        ti2 = simulate_steady_state(problem, rec.omega, 2, settle_periods=0, y0=ti.state)
        assert ti2.spread < 1e-6, (rec.omega, ti2.spread)


def test_period_two_branch_matches_time_integration(oscillator):
    _, problem, result = oscillator
    doubled = problem.with_period(2)
    stable = [r for r in result.converged() if r.period == 2 and r.stability.stable]
    assert len(stable) >= 10
    for rec in stable[:: max(1, len(stable) // 5)]:
        x = doubled.pack(np.linalg.lstsq(doubled.elastic_basis, rec.rotation, rcond=None)[0])
        y0 = doubled.states_at(doubled.coefficients(x), doubled.mesh_frequency(rec.omega), np.zeros(1))[0]
        ti = simulate_steady_state(doubled, rec.omega, 2, settle_periods=600, y0=y0)
        assert ti.spread < 1e-6
        amp_ti = 0.5 * np.ptp(ti.deflection[:, 0])
        assert abs(rec.meshes.amplitude[0] - amp_ti) <= 0.01 * amp_ti, (
            rec.omega,
            rec.meshes.amplitude[0],
            amp_ti,
        )


def test_period_two_at_omega_1_6_on_the_paper_base_study():
    """The paper's base study (b = 2, C_k = 0.25, e_a = 2) is period-2 at Omega = 1.6 in time
    integration. The period-2 harmonic balance started from it matches its amplitude within 1 %;
    the period-1 solution there does not."""
    design = with_dimensionless(
        preset("ravigneaux_reference"), backlash=2.0, stiffness_ratio=0.25, te_mean=0.4, te_amplitude=2.0
    )
    problem = GearHarmonicBalance(gearset.assemble(design.network()), HarmonicOptions(harmonics=10))
    start, ti = start_from_simulation(problem, 1.6, 2, settle_periods=1000)
    assert ti.spread < 1e-6  # period-2 (an aperiodic motion spreads by O(1))
    pt = correct(start.problem, start.x, 1.6)
    assert pt.converged, pt.message
    k = problem.system.mesh_index("s2b[1]")
    amp_ti = 0.5 * np.ptp(ti.deflection[:, k])
    amp2 = summarise(start.problem, pt.x, 1.6).amplitude[k]
    assert abs(amp2 - amp_ti) <= 0.01 * amp_ti, (amp2, amp_ti)
    sub = start.problem.subharmonic_mask()
    assert np.abs(pt.x[sub]).max() > 1e-2 * np.abs(pt.x).max()  # really period-2
    # once per mesh period the motion alternates between two states; the period-2 balance has
    # both (a period-1 solution has one value there and cannot match both)
    half = len(ti.rotations) // 2
    poincare_ti = ti.deflection[[0, half], k]
    assert abs(poincare_ti[1] - poincare_ti[0]) > 0.05 * amp_ti
    poincare_hbm = start.problem.deflection_at(pt.x, 1.6, np.array([0.0, np.pi]))[:, k]
    assert np.abs(poincare_hbm - poincare_ti).max() <= 0.01 * amp_ti, (poincare_hbm, poincare_ti)
    print(f"Omega 1.6: amplitude time integration {amp_ti / 50e-6:.4f} b_d, period-2 HBM {amp2 / 50e-6:.4f}")


def mathieu_boundaries(epsilon: float, zeta: float) -> tuple[float, float]:
    """First-order boundaries of the principal (period-doubling) tongue of
    x'' + 2 zeta x' + (1 + epsilon cos(Omega t)) x = 0: Omega^2 / 4 = 1 -+ sqrt(epsilon^2/4 - 4 zeta^2)."""
    r = math.sqrt(epsilon**2 / 4 - 4 * zeta**2)
    return 2 * math.sqrt(1 - r), 2 * math.sqrt(1 + r)


def test_mathieu_tongue_of_a_spur_pair_without_backlash(backlash_oscillator):
    epsilon, zeta = 0.1, 0.01
    system = backlash_oscillator(
        backlash=0.0, ripple=0.0, damping_ratio=zeta, te_amplitude=0.1, stiffness_ratio=epsilon
    )
    problem = GearHarmonicBalance(system, HarmonicOptions(harmonics=6))
    result = frequency_response(problem, ResponseOptions(1.8, 2.2))
    doublings = sorted(b.lam for b in result.bifurcations if b.kind == PERIOD_DOUBLING)
    lo, hi = mathieu_boundaries(epsilon, zeta)
    assert len(doublings) == 2, doublings
    assert abs(doublings[0] - lo) <= 0.01 * lo and abs(doublings[1] - hi) <= 0.01 * hi, (doublings, lo, hi)
    inside = [r for r in result.converged() if lo + 0.01 < r.omega < hi - 0.01]
    assert inside and not any(r.stability.stable for r in inside)
    print(f"Mathieu tongue: found {doublings}, first-order theory {lo:.5f}, {hi:.5f}")


def test_fold_set_does_not_depend_on_the_sample_count():
    design = with_dimensionless(preset("spur_pair"), backlash=1.0, te_amplitude=0.1)
    system = gearset.assemble(design.network())
    folds = []
    for samples in (320, 1280):
        problem = GearHarmonicBalance(system, HarmonicOptions(harmonics=10, samples=samples))
        result = frequency_response(problem, ResponseOptions(0.5, 1.0, stability=False))
        folds.append(sorted(b.lam for b in result.bifurcations if b.kind == FOLD))
    assert len(folds[0]) == len(folds[1]) == 2
    assert np.abs(np.subtract(*folds)).max() <= 1e-4, folds


class Circle:
    """R = x^2 + (lam - 1)^2 - 1/4: a closed solution curve (an isola) in (x, lam)."""

    size = 1

    def linearise(self, x: np.ndarray, lam: float) -> Linearisation:
        return Linearisation(
            np.array([x[0] ** 2 + (lam - 1) ** 2 - 0.25]), np.array([[2 * x[0]]]), np.array([2 * (lam - 1)])
        )

    def residual(self, x: np.ndarray, lam: float) -> np.ndarray:
        return self.linearise(x, lam).residual


def test_a_closed_branch_ends_with_status_closed():
    cont = Arclength(
        Circle(), np.array([0.5]), 1.0, (0.0, 2.0), ContinuationOptions(step=0.05, max_step=0.05)
    )
    points = list(cont)
    assert cont.status == CLOSED
    assert abs(points[-1].arclength - math.pi) < 0.1  # once round (2 pi r), not twice
    assert min(p.lam for p in points) < 0.52 and max(p.lam for p in points) > 1.48


def test_no_cluster_of_spurious_folds_on_the_reference_set():
    """On the paper's base study at H = 5 and N = 160 the plain AFT rule put six folds within
    0.0004 of Omega = 0.121 (sample points crossing the dead zone's kink); the corrected rule
    finds one there, as N = 640 does, and no fold is recorded twice."""
    design = with_dimensionless(
        preset("ravigneaux_reference"), backlash=2.0, stiffness_ratio=0.25, te_mean=0.4, te_amplitude=2.0
    )
    system = gearset.assemble(design.network())
    found = []
    for samples in (160, 640):
        problem = GearHarmonicBalance(system, HarmonicOptions(harmonics=5, samples=samples))
        options = ResponseOptions(
            0.1, 0.2, stability=False, max_branches=1, continuation=ContinuationOptions(max_points=250)
        )
        folds = [b.lam for b in frequency_response(problem, options).bifurcations if b.kind == FOLD]
        assert len(folds) == len(set(np.round(folds, 9)))
        found.append(sorted(f for f in folds if abs(f - 0.1206) < 0.001))
    assert len(found[0]) == len(found[1]) == 1, found
    assert abs(found[0][0] - found[1][0]) < 1e-4
