"""Energy conservation without damping, and the energy balance with damping.

The energy is computed here from M, G and k_m directly, not by the kernel."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from scipy.integrate import simpson

from gearset import Simulator, StepPolicy, assemble, scales

from ..support import reference


def _energy(system, states: np.ndarray) -> np.ndarray:
    n = system.n_dof
    q, v = states[:, :n], states[:, n : 2 * n]
    kinetic = 0.5 * np.einsum("ti,ij,tj->t", v, system.mass, v)
    delta = q @ system.mesh_matrix.T - system.te_mean
    return kinetic + 0.5 * (delta**2 * system.mean_stiffness).sum(axis=1)


def _free_vibration(damping_ratio: float):
    design = dataclasses.replace(
        reference(backlash=0.0, stiffness_ratio=0.0, te_mean=0.4, te_amplitude=0.0),
        damping_ratio=damping_ratio,
        input_torque=0.0,
    )
    system = assemble(design.network())
    sim = Simulator(system)
    rng = np.random.default_rng(7)
    y0 = sim.static_state()
    n = system.n_dof
    y0[:n] += system.elastic_basis @ rng.normal(scale=1e-4, size=system.elastic_basis.shape[1])
    y0[n : 2 * n] = system.elastic_basis @ rng.normal(scale=1.0, size=system.elastic_basis.shape[1])
    return system, sim, y0


def test_energy_conserved_over_1000_mesh_periods():
    system, sim, y0 = _free_vibration(0.0)
    w = scales(system.network).frequency_from_dimensionless(1.0)
    traj = sim.run(1000 * 2 * math.pi / w, w, y0=y0, policy=StepPolicy(64, 256), record_every=500)
    energy = _energy(system, traj.states)
    assert energy[0] > 0
    assert np.max(np.abs(energy - energy[0])) / energy[0] < 1e-6


def test_dissipated_power_balances_energy_change():
    system, sim, y0 = _free_vibration(0.05)
    w = scales(system.network).frequency_from_dimensionless(1.0)
    traj = sim.run(20 * 2 * math.pi / w, w, y0=y0, policy=StepPolicy(64, 256))
    energy = _energy(system, traj.states)
    n = system.n_dof
    rate = traj.states[:, n : 2 * n] @ system.mesh_matrix.T
    power = (system.damping * rate**2).sum(axis=1)
    dissipated = simpson(power, x=traj.times)
    assert energy[-1] < 0.5 * energy[0]  # the check is not trivial: most energy is gone
    assert abs(energy[0] - energy[-1] - dissipated) / energy[0] < 1e-6
