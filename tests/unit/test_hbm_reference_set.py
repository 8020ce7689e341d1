"""HBM on the reference set (12 meshes, 8 elastic coordinates) against the model's own time
integration, at small TE (e_a = 0.2; b = 2, C_k = 0.25, e_m = 0.4) where the motion is period-1
over part of the range. Each time run is checked to be period-1 (Poincare spread) in the test;
the HBM solution is reached by hopping from that run's harmonics, so both describe the same
branch, and must be stable (Floquet multipliers inside the unit circle)."""

from __future__ import annotations

import numpy as np
import pytest

import gearset
from gearset.presets import preset, with_dimensionless
from harness.hbm.continuation import correct
from harness.hbm.gear_problem import GearHarmonicBalance
from harness.hbm.options import HarmonicOptions
from harness.hbm.output import summarise
from harness.hbm.stability import floquet
from harness.sweeps.postprocess import poincare_spread

GRID = np.round(np.arange(0.2, 0.7601, 0.035), 10)
SETTLE_PERIODS = 400
RECORD_PERIODS = 8
PERIOD_1 = 1e-6  # Poincare spread / b_d below which a run counts as period-1


@pytest.mark.slow
def test_reference_set_amplitudes_match_time_integration():
    design = with_dimensionless(preset("ravigneaux_reference"), te_amplitude=0.2)
    system = gearset.assemble(design.network())
    sim = gearset.Simulator(system)
    problem = GearHarmonicBalance(system, HarmonicOptions(harmonics=8))
    length = problem.scales.length
    y = sim.static_state()
    compared, worst = [], 0.0
    for omega in GRID:
        w = problem.mesh_frequency(float(omega))
        per_period = max(128, int(np.ceil(2 * np.pi / w / sim.max_step(w))))
        dt = 2 * np.pi / w / per_period
        y[-1] = 0.0
        y, _ = sim.advance(y, 0.0, SETTLE_PERIODS * per_period, dt, w)
        y[-1] = 0.0
        y, rec = sim.advance(y, 0.0, RECORD_PERIODS * per_period, dt, w, record_every=1)
        delta = sim.mesh_history(rec, w)[0] / length
        spread = max(poincare_spread(delta[::per_period, m]) for m in range(system.n_mesh))
        if spread > PERIOD_1:
            continue  # not period-1 here: nothing for a period-1 HBM to compare with
        last = delta[-per_period - 1 :]
        amp_ti = 0.5 * np.ptp(last, axis=0)
        x0 = problem.from_time_signal(rec[-per_period - 1 : -1, : system.n_dof])
        pt = correct(problem, x0, float(omega))
        assert pt.converged, (omega, pt.message)
        assert floquet(problem.monodromy(pt.x, pt.lam)).stable, omega
        amp = summarise(problem, pt.x, pt.lam).amplitude / length
        err = float(np.max(np.abs(amp - amp_ti) / amp_ti))
        assert err <= 0.01, (omega, amp, amp_ti)
        worst = max(worst, err)
        compared.append(float(omega))
    assert len(compared) >= 10, compared
    print(f"H = 8: worst relative amplitude difference {worst:.2e} at {len(compared)} frequencies {compared}")
