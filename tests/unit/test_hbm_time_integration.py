"""HBM against the model's own time integration (RK4 kernel) run to steady state.

Case: the spur pair (one mesh, a single elastic DOF: the Kahraman & Singh backlash oscillator)
with b = 1, e_a = 0.1 (dimensionless), mean load keeping the mesh in contact off resonance.
Near resonance the mesh separates (single-sided impacts) and the curve softens, with two
coexisting stable branches between the folds. Time integration sweeps up and down, each run
warm-started from the previous steady state; every compared run is checked to be period-1
(Poincare spread) in the test itself."""

from __future__ import annotations

import numpy as np
import pytest

import gearset
from gearset.presets import preset, with_dimensionless
from harness.hbm.continuation import iter_sweep
from harness.hbm.gear_problem import GearHarmonicBalance
from harness.hbm.options import ContinuationOptions, HarmonicOptions
from harness.hbm.output import summarise
from harness.hbm.solve import ResponseOptions, frequency_response
from harness.hbm.stability import FOLD, floquet
from harness.sweeps.postprocess import impact_regime, poincare_spread

GRID = np.round(np.arange(0.64, 0.8801, 0.01), 10)
STEPS_PER_PERIOD = 128
SETTLE_PERIODS = 250
RECORD_PERIODS = 10


def design():
    return with_dimensionless(preset("spur_pair"), backlash=1.0, te_amplitude=0.1)


@pytest.fixture(scope="module")
def time_sweeps():
    """Per direction: Omega -> (half peak-to-peak / b_d, min, max, Poincare spread / b_d)."""
    system = gearset.assemble(design().network())
    sim = gearset.Simulator(system)
    sc = gearset.scales(system.network)
    out = {}
    y = sim.static_state()
    for name, grid in (("up", GRID), ("down", GRID[::-1])):  # down starts where up ended
        res = {}
        for omega in grid:
            w = sc.frequency_from_dimensionless(omega)
            dt = 2 * np.pi / w / STEPS_PER_PERIOD
            y[-1] = 0.0  # whole periods elapsed: reset the phase to 0 (same excitation)
            y, _ = sim.advance(y, 0.0, SETTLE_PERIODS * STEPS_PER_PERIOD, dt, w)
            y, rec = sim.advance(y, 0.0, RECORD_PERIODS * STEPS_PER_PERIOD, dt, w, record_every=1)
            delta = sim.mesh_history(rec, w)[0][:, 0] / sc.length
            last = delta[-STEPS_PER_PERIOD - 1 :]
            res[float(omega)] = (
                0.5 * np.ptp(last),
                last.min(),
                last.max(),
                poincare_spread(delta[::STEPS_PER_PERIOD]),
            )
        out[name] = res
    return out


@pytest.mark.parametrize("harmonics", [5, 10])
def test_amplitudes_match_time_integration_both_directions(time_sweeps, harmonics):
    system = gearset.assemble(design().network())
    problem = GearHarmonicBalance(system, HarmonicOptions(harmonics=harmonics))
    hb = system.half_backlash[0] / problem.scales.length
    compared = {"up": 0, "down": 0}
    worst = 0.0
    x = problem.static_guess()
    stable = lambda x, lam: floquet(problem.monodromy(x, lam)).stable  # noqa: E731
    for name, grid in (("up", GRID), ("down", GRID[::-1])):
        points = list(iter_sweep(problem, x, grid, jump=ContinuationOptions(), accept=stable))
        x = points[-1].x
        for pt in points:
            amp_ti, lo, hi, spread = time_sweeps[name][float(pt.lam)]
            assert spread < 1e-6, f"time response at Omega = {pt.lam} is not period-1"
            assert pt.converged, pt.message
            if not floquet(problem.monodromy(pt.x, pt.lam)).stable:
                continue
            m = summarise(problem, pt.x, pt.lam)
            amp = m.amplitude[0] / problem.scales.length
            worst = max(worst, abs(amp - amp_ti) / amp_ti)
            assert abs(amp - amp_ti) <= 0.01 * amp_ti, (name, pt.lam, amp, amp_ti)
            assert m.regime[0] == impact_regime(lo, hi, hb)
            compared[name] += 1
    assert min(compared.values()) >= 10
    print(f"H = {harmonics}: worst relative amplitude difference {worst:.2e} over {compared}")


def test_folds_are_bracketed_by_the_time_integration_jumps(time_sweeps):
    problem = GearHarmonicBalance(gearset.assemble(design().network()), HarmonicOptions(harmonics=10))
    result = frequency_response(problem, ResponseOptions(omega_min=0.6, omega_max=0.95))
    assert result.status == "reached_end"
    folds = sorted(b.lam for b in result.bifurcations if b.kind == FOLD)
    assert len(folds) == 2
    jumps = []
    for name in ("up", "down"):
        om = np.array(sorted(time_sweeps[name]))
        amp = np.array([time_sweeps[name][w][0] for w in om])
        for i in np.flatnonzero(np.abs(np.diff(amp)) > 0.3 * amp[:-1]):
            jumps.append((om[i], om[i + 1]))
    assert len(jumps) == 2
    for fold in folds:
        assert any(lo <= fold <= hi for lo, hi in jumps), (fold, jumps)
    # unstable points exist and lie between the folds
    unstable = [p.omega for p in result.converged() if not p.stability.stable]
    assert unstable and folds[0] - 1e-3 <= min(unstable) and max(unstable) <= folds[1] + 1e-3
    print(f"folds {folds}, time-integration jumps {jumps}")


def test_branch_hopping_from_a_time_simulation():
    """Harmonics extracted from one simulated period start Newton on that branch, and the
    response is traced from there in both directions."""
    system = gearset.assemble(design().network())
    sim = gearset.Simulator(system)
    problem = GearHarmonicBalance(system, HarmonicOptions(harmonics=10))
    omega = 0.75
    w = problem.mesh_frequency(omega)
    dt = 2 * np.pi / w / STEPS_PER_PERIOD
    y = sim.static_state()
    y[system.n_dof] = 0.0
    # a large initial speed difference puts the run on the resonant (upper) branch
    y[system.n_dof : 2 * system.n_dof] = w * problem.x_scale * problem.elastic_basis[:, 0]
    y, _ = sim.advance(y, 0.0, SETTLE_PERIODS * STEPS_PER_PERIOD, dt, w)
    y[-1] = 0.0
    _, rec = sim.advance(y, 0.0, STEPS_PER_PERIOD, dt, w, record_every=1)
    amp_ti = 0.5 * np.ptp(sim.mesh_history(rec, w)[0][:, 0])
    x0 = problem.from_time_signal(rec[:-1, : system.n_dof])
    result = frequency_response(problem, ResponseOptions(omega_min=0.6, omega_max=0.95), x0, omega)
    first = result.points[0]
    assert first.converged and first.omega == omega
    assert abs(first.meshes.amplitude[0] - amp_ti) <= 0.01 * amp_ti
    assert {p.branch for p in result.points} == {0}  # one branch, traced both ways
    assert result.status == "reached_end"
    assert min(p.omega for p in result.points) == 0.6 and max(p.omega for p in result.points) == 0.95
