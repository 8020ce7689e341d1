"""Static equilibrium with backlash against a second method: the minimum of the potential
energy, found by a general-purpose minimiser, and the force balance evaluated here."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.optimize import minimize

import gearset

from ..support import reference

B_D = 50e-6


def _one_mesh_te(mesh: str, te_mean_bd: float):
    """The reference set with backlash b = 2 and a mean TE on ``mesh`` only (the others none)."""
    network = reference(backlash=2.0, stiffness_ratio=0.0, te_mean=0.0, te_amplitude=0.0).network()
    meshes = tuple(
        dataclasses.replace(m, te_mean=te_mean_bd * B_D) if m.name == mesh else m for m in network.meshes
    )
    return gearset.assemble(dataclasses.replace(network, meshes=meshes))


def _forces_out_of_balance(system, q: np.ndarray) -> np.ndarray:
    delta = system.mesh_matrix @ q - system.te_mean
    hb = system.half_backlash
    f = np.where(delta > hb, delta - hb, np.where(delta < -hb, delta + hb, 0.0))
    ks = system.support_stiffness * q
    return system.elastic_basis.T @ (
        system.torque_mean - system.mesh_matrix.T @ (system.mean_stiffness * f) - ks
    )


def _energy_minimum(system) -> np.ndarray:
    e, g, km, hb = system.elastic_basis, system.mesh_matrix, system.mean_stiffness, system.half_backlash
    scale = 1e-4  # rad: unknowns of order one for the minimiser

    def energy(x):
        q = e @ (scale * x)
        delta = g @ q - system.te_mean
        f = delta - np.clip(delta, -hb, hb)
        value = (
            0.5 * np.sum(km * f * f) + 0.5 * np.sum(system.support_stiffness * q * q) - system.torque_mean @ q
        )
        grad = scale * e.T @ (g.T @ (km * f) + system.support_stiffness * q - system.torque_mean)
        return value, grad

    x = minimize(energy, np.zeros(e.shape[1]), jac=True, method="BFGS", options={"gtol": 1e-10}).x
    return e @ (scale * x)


@pytest.mark.parametrize("mesh, te", [("s2b[1]", 0.4), ("s1a[2]", 0.4), ("ab[3]", -0.4)])
def test_backlash_with_a_mean_te_on_one_mesh_has_its_equilibrium(mesh, te):
    system = _one_mesh_te(mesh, te)
    q = gearset.static_equilibrium(system)
    assert np.abs(_forces_out_of_balance(system, q)).max() <= 1e-6 * np.abs(system.torque_mean).max()
    other = _energy_minimum(system)
    delta, delta_other = system.mesh_matrix @ q, system.mesh_matrix @ other
    assert np.abs(delta - delta_other).max() <= 1e-6 * B_D
