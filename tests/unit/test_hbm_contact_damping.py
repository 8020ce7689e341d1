"""The harmonic balance with the contact damping model (ElastoBacklash: no damping force in the
gap, the damping force limited by the elastic one), against the model's time integration.

Case: the spur pair with b = 1, e_a = 0.1 (dimensionless). Swept up from Omega = 0.64 the time
response stays in contact up to about 0.82 and then jumps onto the separating branch (single-sided
impacts); each harmonic-balance point is started from the simulated period it is compared with.
The viscous model's amplitudes differ by 2-3 % on most of that branch, so the comparison tells the two
models apart. Liouville's identity checks the monodromy, whose trace integral depends on when
the contact model's damping acts; the reference trace uses the tests' own ElastoBacklash law."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import gearset
from gearset.presets import preset, with_dimensionless
from gearset.regimes import NO_IMPACT, SINGLE_SIDED, impact_regime
from harness.hbm.continuation import correct
from harness.hbm.gear_problem import GearHarmonicBalance
from harness.hbm.options import HarmonicOptions
from harness.hbm.output import summarise
from harness.hbm.stability import floquet
from harness.sweeps.postprocess import poincare_spread

from ..support import elastobacklash

GRID = np.round(np.arange(0.64, 0.9001, 0.02), 10)
STEPS_PER_PERIOD = 128
SETTLE_PERIODS = 300


def system(model: str) -> gearset.GearSystem:
    design = with_dimensionless(preset("spur_pair"), backlash=1.0, te_amplitude=0.1)
    return gearset.assemble(dataclasses.replace(design, damping_model=model).network())


@pytest.fixture(scope="module")
def sweep_up():
    """Omega -> (last simulated period's states, deflections / b_d) of the contact model."""
    s = system("contact")
    sim, sc = gearset.Simulator(s), gearset.scales(s.network)
    y, out = sim.static_state(), {}
    for omega in GRID:
        w = sc.frequency_from_dimensionless(omega)
        dt = 2 * np.pi / w / STEPS_PER_PERIOD
        y[-1] = 0.0  # whole periods elapsed: the same excitation phase
        y, _ = sim.advance(y, 0.0, SETTLE_PERIODS * STEPS_PER_PERIOD, dt, w)
        y, rec = sim.advance(y, 0.0, 2 * STEPS_PER_PERIOD, dt, w, record_every=1)
        delta = sim.mesh_history(rec, w)[0][:, 0] / sc.length
        assert poincare_spread(delta[::STEPS_PER_PERIOD]) < 1e-6, omega  # period-1
        out[float(omega)] = (rec[-STEPS_PER_PERIOD - 1 : -1], delta[-STEPS_PER_PERIOD - 1 :])
    return out


def test_contact_damped_hbm_matches_time_integration_with_contact_loss(sweep_up):
    problems = {
        m: GearHarmonicBalance(system(m), HarmonicOptions(harmonics=10)) for m in ("contact", "viscous")
    }
    hb = problems["contact"].system.half_backlash[0] / problems["contact"].scales.length
    regimes, worst, viscous_off = [], 0.0, []
    for omega, (states, delta) in sweep_up.items():
        amp_ti = 0.5 * np.ptp(delta)
        amps = {}
        for model, problem in problems.items():
            x0 = problem.from_time_signal(states[:, : problem.system.n_dof])
            pt = correct(problem, x0, omega)
            assert pt.converged, (model, omega, pt.message)
            m = summarise(problem, pt.x, omega)
            amps[model] = m.amplitude[0] / problem.scales.length
            if model == "contact":
                assert floquet(problem.monodromy(pt.x, omega)).stable, omega  # it was simulated
                assert m.regime[0] == impact_regime(delta.min(), delta.max(), hb), omega
                regimes.append(m.regime[0])
        worst = max(worst, abs(amps["contact"] - amp_ti) / amp_ti)
        assert abs(amps["contact"] - amp_ti) <= 0.01 * amp_ti, (omega, amps, amp_ti)
        if regimes[-1] == SINGLE_SIDED:
            viscous_off.append(abs(amps["viscous"] - amp_ti) / amp_ti)
    assert regimes.count(NO_IMPACT) >= 4 and regimes.count(SINGLE_SIDED) >= 4, regimes
    # the viscous model does not pass this test: it misses 1 % at most separating points
    assert sum(off > 0.01 for off in viscous_off) >= 0.75 * len(viscous_off), viscous_off
    print(f"contact damping: worst relative amplitude difference {worst:.2e} over {len(regimes)} points")


def test_liouville_identity_with_contact_only_damping(sweep_up):
    """det(monodromy) = exp(integral of tr A), tr A = -sum_m dF_m/d delta' |g_m|^2_{M^-1} - tr(M^-1 C_s):
    with contact damping dF/d delta' is c only while the damper neither pulls nor exceeds the
    elastic force. The reference takes it from central differences of the ElastoBacklash law
    on 2^16 samples of the orbit, so the integral is good to ~1e-5."""
    problem = GearHarmonicBalance(system("contact"), HarmonicOptions(harmonics=10))
    s, e = problem.system, problem.elastic_basis
    omega = max(sweep_up)
    states, _ = sweep_up[omega]
    pt = correct(problem, problem.from_time_signal(states[:, : s.n_dof]), omega)
    w = problem.mesh_frequency(omega)
    fine = problem.states_at(problem.coefficients(pt.x), w, 2 * np.pi * np.arange(2**16) / 2**16)
    delta, rate, k, _ = problem.simulator.mesh_history(fine, w)
    hb, c = s.half_backlash, s.damping
    eps = 1e-9 * np.abs(rate).max()
    d_rate = (elastobacklash(delta, rate + eps, k, c, hb) - elastobacklash(delta, rate - eps, k, c, hb)) / (
        2 * eps
    )
    active = d_rate.mean(axis=0)  # time-averaged dF/d delta', N s/m
    assert 0.05 < float(active[0] / c[0]) < 0.95  # the damping is off for part of the period
    me = e.T @ s.mass @ e
    ge = s.mesh_matrix @ e
    mesh_term = np.einsum("m,mi,ij,mj->", active, ge, np.linalg.inv(me), ge)
    support = np.trace(np.linalg.solve(me, e.T @ np.diag(s.support_damping) @ e))
    expected = math.exp(-(mesh_term + support) * problem.period_seconds(omega))
    got = np.prod(floquet(problem.monodromy(pt.x, omega)).multipliers).real
    viscous = math.exp(
        -(np.einsum("m,mi,ij,mj->", c, ge, np.linalg.inv(me), ge) + support) * problem.period_seconds(omega)
    )
    assert abs(got / expected - 1) < 1e-4, (got, expected)
    assert abs(viscous / expected - 1) > 0.1  # the contact model's trace differs from the viscous one
    print(f"Liouville, contact damping: det {got:.8f}, exp(int tr) {expected:.8f}, viscous {viscous:.5f}")
