"""The generic machinery (Newton, arclength continuation, Floquet stability, fold detection) on a
problem defined here: the hardening Duffing oscillator

    x'' + 2 zeta x' + x + gamma x^3 = F cos(Omega t)

whose single-harmonic frequency response is known in closed form: with amplitude A and
z = A^2, z [(1 - Omega^2 + 3/4 gamma z)^2 + (2 zeta Omega)^2] = F^2. HB with H = 1 (and
enough samples to integrate x^3 exactly) must reproduce it, including both folds; between
the folds the middle branch is the unstable one (e.g. Nayfeh & Mook, Nonlinear Oscillations)."""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from harness.hbm.continuation import MAX_ARCLENGTH, MIN_STEP, Arclength, correct
from harness.hbm.fourier import FourierBasis
from harness.hbm.options import ContinuationOptions
from harness.hbm.problem import Linearisation, Monodromy
from harness.hbm.stability import FOLD, detect, floquet

ZETA, GAMMA, FORCE = 0.05, 0.1, 0.5


class Duffing:
    """HB residual of the Duffing oscillator in the harness.hbm.fourier layout (AFT)."""

    def __init__(self, harmonics: int = 1, samples: int = 16) -> None:
        self.b = FourierBasis(harmonics, samples)
        self.load = np.zeros(self.b.size)
        self.load[1] = FORCE

    @property
    def size(self) -> int:
        return self.b.size

    def linearise(self, x: np.ndarray, lam: float) -> Linearisation:
        b, d = self.b, self.b.derivative
        xt = b.synthesis @ x
        lin = lam**2 * d @ d + 2 * ZETA * lam * d + np.eye(b.size)
        r = lin @ x + b.analysis @ (GAMMA * xt**3) - self.load
        jac = lin + b.analysis @ ((3 * GAMMA * xt**2)[:, None] * b.synthesis)
        return Linearisation(r, jac, (2 * lam * d @ d + 2 * ZETA * d) @ x)

    def residual(self, x: np.ndarray, lam: float) -> np.ndarray:
        return self.linearise(x, lam).residual

    def monodromy(self, x: np.ndarray, lam: float) -> Monodromy:
        """The variational equation y'' + 2 zeta y' + (1 + 3 gamma x(t)^2) y = 0 along the HB
        orbit, integrated over one period by scipy."""
        h = np.arange(1, self.b.harmonics + 1)

        def rhs(t: float, y: np.ndarray) -> np.ndarray:
            xt = x[0] + x[1::2] @ np.cos(h * lam * t) + x[2::2] @ np.sin(h * lam * t)
            p = y.reshape(2, 2)
            return np.array([p[1], -2 * ZETA * p[1] - (1 + 3 * GAMMA * xt**2) * p[0]]).ravel()

        period = 2 * np.pi / lam
        sol = solve_ivp(rhs, (0, period), np.eye(2).ravel(), rtol=1e-10, atol=1e-12)
        return Monodromy(sol.y[:, -1].reshape(2, 2), period)


def amplitudes_squared(omega: float) -> np.ndarray:
    """Positive real roots z = A^2 of the single-harmonic relation, ascending."""
    k = 1 - omega**2
    c = 0.75 * GAMMA
    coeffs = [c * c, 2 * k * c, k * k + (2 * ZETA * omega) ** 2, -(FORCE**2)]
    roots = np.roots(coeffs)
    return np.sort(roots[(np.abs(roots.imag) < 1e-9) & (roots.real > 0)].real)


def analytic_folds() -> list[float]:
    """Omegas where the number of real roots changes (bisection on a fine grid)."""
    grid = np.linspace(0.5, 2.5, 4001)
    count = np.array([len(amplitudes_squared(w)) for w in grid])
    folds = []
    for i in np.flatnonzero(np.diff(count)):
        lo, hi = grid[i], grid[i + 1]
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if len(amplitudes_squared(mid)) == count[i] else (lo, mid)
        folds.append(0.5 * (lo + hi))
    return folds


def test_duffing_frequency_response_folds_and_stability():
    problem = Duffing()
    cont = Arclength(problem, np.zeros(problem.size), 0.5, (0.5, 2.5), ContinuationOptions(step=0.05))
    points = list(cont)
    assert cont.status == "reached_end"
    assert points[-1].lam == 2.5
    amp = np.array([np.hypot(p.x[1], p.x[2]) for p in points])
    lam = np.array([p.lam for p in points])
    # every point satisfies the closed-form relation (relative to F^2)
    rel = amp**2 * ((1 - lam**2 + 0.75 * GAMMA * amp**2) ** 2 + (2 * ZETA * lam) ** 2) - FORCE**2
    assert np.abs(rel).max() <= 1e-8 * FORCE**2
    assert np.ptp(np.sign(np.diff(lam))) == 2  # the branch turned back and forth (multivalued)

    folds_ref = analytic_folds()
    assert len(folds_ref) == 2
    stab = [floquet(problem.monodromy(p.x, p.lam)) for p in points]
    found = detect(lam, [p.tangent for p in points], stab, [p.arclength for p in points])
    folds = sorted(b.lam for b in found if b.kind == FOLD)
    assert len(folds) == 2
    assert np.allclose(folds, folds_ref, atol=2e-3)

    checked = {"middle": 0, "outer": 0}
    for p, a, f in zip(points, amp, stab):
        roots = np.sqrt(amplitudes_squared(p.lam))
        if min(abs(p.lam - w) for w in folds_ref) < 0.01:
            continue  # the test function passes through zero at the folds
        which = int(np.argmin(np.abs(roots - a)))
        assert abs(roots[which] - a) <= 1e-6 * roots.max()
        if min(abs(p.lam - w) for w in folds_ref) < 0.03:
            # the exact monodromy of the H = 1 orbit loses stability about 0.025 from the H = 1
            # fold (its third harmonic is missing); the verdict is checked outside that window
            continue
        if len(roots) == 3 and which == 1:
            assert not f.stable, f"middle branch at Omega = {p.lam:.4f} should be unstable"
            checked["middle"] += 1
        else:
            assert f.stable, f"outer branch at Omega = {p.lam:.4f}, A = {a:.3f} should be stable"
            checked["outer"] += 1
    assert checked["middle"] >= 5 and checked["outer"] >= 20


def test_multi_harmonic_duffing_stays_close_to_single_harmonic():
    """H = 5 adds the small third harmonic; the first harmonic stays within 1% off the fold."""
    one, five = Duffing(1, 16), Duffing(5, 160)
    for omega in (0.8, 1.2, 2.3):
        a1 = correct(one, np.zeros(one.size), omega)
        x5 = np.zeros(five.size)
        x5[:3] = a1.x
        a5 = correct(five, x5, omega)
        assert a1.converged and a5.converged
        amp1, amp5 = np.hypot(*a1.x[1:3]), np.hypot(*a5.x[1:3])
        assert abs(amp5 - amp1) <= 0.01 * amp1
        assert np.abs(a5.x[5:7]).max() < 0.05 * amp5  # third harmonic small


class EndsAtFold:
    """R = x - sqrt(1/2 - lam): no solution beyond lam = 1/2, and none with x < 0."""

    size = 1

    def linearise(self, x: np.ndarray, lam: float) -> Linearisation:
        with np.errstate(invalid="ignore", divide="ignore"):
            root = np.sqrt(0.5 - lam)
            return Linearisation(np.array([x[0] - root]), np.eye(1), np.array([0.5 / root]))

    def residual(self, x: np.ndarray, lam: float) -> np.ndarray:
        return self.linearise(x, lam).residual


def test_branch_that_cannot_continue_ends_with_explicit_status():
    problem = EndsAtFold()
    cont = Arclength(problem, np.array([0.7]), 0.0, (0.0, 1.0), ContinuationOptions(step=0.05, min_step=1e-5))
    points = list(cont)
    assert cont.status == MIN_STEP and "minimum step" in cont.message
    assert points and all(p.converged for p in points)
    assert all(abs(problem.residual(p.x, p.lam)[0]) < 1e-8 for p in points)
    assert max(p.lam for p in points) <= 0.5


def test_an_arclength_budget_ends_the_branch_within_one_step_of_it():
    problem = Duffing()
    budget = 0.4
    cont = Arclength(
        problem, np.zeros(problem.size), 0.5, (0.5, 2.5), ContinuationOptions(step=0.05, max_arclength=budget)
    )
    points = list(cont)
    assert cont.status == MAX_ARCLENGTH and "arclength" in cont.message
    # the branch's chords in (x, lam) reach the budget, and it stopped within the last step
    z = np.array([np.append(p.x, p.lam) for p in points])
    chords = np.linalg.norm(np.diff(z, axis=0), axis=1)
    assert chords.sum() >= 0.9 * budget
    assert chords[:-1].sum() < 1.05 * budget
    assert points[-1].lam < 2.5
