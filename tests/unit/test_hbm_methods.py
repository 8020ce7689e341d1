"""Convergence in the number of harmonics, and the describing-function (paper) mode against
the single-harmonic AFT solution it must reproduce."""

from __future__ import annotations

import numpy as np
import pytest

import gearset
from gearset.presets import preset, with_dimensionless
from harness.hbm.continuation import Arclength, correct, iter_sweep
from harness.hbm.fourier import resize
from harness.hbm.gear_problem import GearHarmonicBalance
from harness.hbm.options import ContinuationOptions, HarmonicOptions, NewtonOptions
from harness.hbm.output import summarise
from harness.hbm.stability import floquet


def spur(backlash: float, te: float, ck: float = 0.0):
    d = with_dimensionless(preset("spur_pair"), backlash=backlash, te_amplitude=te, stiffness_ratio=ck)
    return gearset.assemble(d.network())


@pytest.mark.parametrize("te", [0.1, 0.3])  # single-sided / double-sided impacts near resonance
def test_amplitudes_converge_in_harmonics(te):
    system = spur(1.0, te)
    h10 = GearHarmonicBalance(system, HarmonicOptions(harmonics=10))
    h20 = GearHarmonicBalance(system, HarmonicOptions(harmonics=20))
    cont = Arclength(h10, h10.static_guess(), 0.5, (0.5, 1.2), ContinuationOptions(step=0.05))
    worst, compared = 0.0, 0
    for pt in cont:
        if not floquet(h10.monodromy(pt.x, pt.lam)).stable:
            continue
        if abs(pt.tangent[-1]) < 0.02:
            # at a fold: the H = 20 fold lies a little elsewhere, so a fixed-Omega solve there
            # may have no solution at all; the comparison is only meaningful off the fold
            continue
        guess = h20.pack(resize(h10.coefficients(pt.x), 20))
        fine = correct(h20, guess, pt.lam)
        assert fine.converged, fine.message
        a10 = summarise(h10, pt.x, pt.lam).amplitude[0]
        a20 = summarise(h20, fine.x, pt.lam).amplitude[0]
        worst = max(worst, abs(a10 - a20) / a20)
        compared += 1
    assert cont.status == "reached_end"
    assert compared >= 20
    assert worst <= 2e-3, worst
    print(f"e_a = {te}: max |A10 - A20| / A20 = {worst:.2e} over {compared} stable points")


def test_describing_function_reproduces_single_harmonic_aft():
    """Constant stiffness: the DF is the exact first-harmonic Galerkin projection of the dead
    zone, so DF and AFT at H = 1 solve the same equations; AFT differs only by its sampled
    quadrature of the kink (O(1/N^2)). Tolerances with N = 8192: residuals at the same point
    agree to 1e-6 (scaled units); solutions to 1e-5 of their size where the Jacobian is well
    conditioned (cond < 1e3; near a fold the quadrature error is amplified)."""
    system = spur(1.0, 0.3)
    df = GearHarmonicBalance(system, HarmonicOptions(method="df", harmonics=1))
    aft = GearHarmonicBalance(system, HarmonicOptions(harmonics=1, samples=8192))
    cont = Arclength(df, df.static_guess(), 0.5, (0.5, 1.5), ContinuationOptions(step=0.05))
    points = list(cont)
    assert cont.status == "reached_end" and len(points) > 20
    regimes = set()
    solved = 0
    for pt in points:
        assert np.abs(aft.residual(pt.x, pt.lam) - df.residual(pt.x, pt.lam)).max() <= 1e-6
        if np.linalg.cond(df.linearise(pt.x, pt.lam).jacobian) < 1e3:
            other = correct(aft, pt.x, pt.lam)
            assert other.converged
            assert np.abs(other.x - pt.x).max() <= 1e-5 * np.abs(pt.x).max()
            solved += 1
        regimes.add(summarise(df, pt.x, pt.lam).regime[0])
    assert len(regimes) == 3  # no-impact, single- and double-sided points all checked
    assert solved >= 10


def test_broyden_sweep_finds_the_newton_solutions():
    """The paper's solver: warm-started inverse-Broyden sweep, parametric stiffness included."""
    system = spur(1.0, 0.1, ck=0.2)
    df = GearHarmonicBalance(system, HarmonicOptions(method="df", harmonics=1))
    grid = np.arange(0.5, 1.5, 0.02)
    newton = list(iter_sweep(df, df.static_guess(), grid))
    broyden = list(
        iter_sweep(df, df.static_guess(), grid, NewtonOptions(method="broyden", max_iterations=100))
    )
    both = [(n, b) for n, b in zip(newton, broyden) if n.converged and b.converged]
    assert len(both) >= 0.9 * len(grid)
    for n, b in both:
        assert np.abs(n.x - b.x).max() <= 1e-6 * np.abs(n.x).max()
