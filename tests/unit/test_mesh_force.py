"""The mesh force and the equation of motion of one spur mesh, against a hand computation.

The hand computation uses only the paper's formulas (eqs. 2-4) and the spur pair's data: base
radii r = m z cos(alpha) / 2, steel disks at the pitch radius, k(phi) = k_m (1 + C_k cos(phi +
psi_k)), e(phi) = e_m + e_a cos(phi + psi_e), delta = r1 q1 + r2 q2 - e, the dead zone, and
c = 2 xi sqrt(k_m / (1/M1 + 1/M2)) with M = I / r^2. Nothing here reads the assembled matrices.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gearset import Simulator, assemble
from gearset.integrator import workspace
from gearset.kernel import entry_point
from gearset.presets import preset

DESIGN = dataclasses.replace(
    preset("spur_pair"),
    backlash=40e-6,
    stiffness_ratio=0.3,
    stiffness_phase=0.4,
    te_mean=3e-6,
    te_amplitude=10e-6,
    te_phase=-0.7,
    damping_ratio=0.06,
)


def _hand(q: np.ndarray, v: np.ndarray, phi: float, omega: float) -> dict[str, float]:
    d = DESIGN
    r = [d.module * z * math.cos(d.pressure_angle) / 2 for z in (d.z_1, d.z_2)]
    inertia = [0.5 * 7850.0 * math.pi * d.face_width * (d.module * z / 2) ** 4 for z in (d.z_1, d.z_2)]
    k = d.stiffness * (1 + d.stiffness_ratio * math.cos(phi + d.stiffness_phase))
    e = d.te_mean + d.te_amplitude * math.cos(phi + d.te_phase)
    e_rate = -d.te_amplitude * omega * math.sin(phi + d.te_phase)
    delta = r[0] * q[0] + r[1] * q[1] - e
    delta_rate = r[0] * v[0] + r[1] * v[1] - e_rate
    h = d.backlash / 2
    elastic = delta - h if delta > h else (delta + h if delta < -h else 0.0)
    mass = [i / ri**2 for i, ri in zip(inertia, r)]
    c = 2 * d.damping_ratio * math.sqrt(d.stiffness / (1 / mass[0] + 1 / mass[1]))
    force = k * elastic + c * delta_rate
    # delta grows with both rotations, so the force opposes both; equilibrium: T2 / r2 = T1 / r1
    t_out = d.input_torque * r[1] / r[0]
    acc = [(d.input_torque - r[0] * force) / inertia[0], (t_out - r[1] * force) / inertia[1]]
    return {"delta": delta, "delta_rate": delta_rate, "k": k, "force": force, "acc1": acc[0], "acc2": acc[1]}


@pytest.mark.parametrize(
    "q_micro, contact",
    [((900.0, 100.0), "drive flank"), ((10.0, 5.0), "in the gap"), ((-900.0, -50.0), "back flank")],
)
def test_mesh_force_and_accelerations_equal_the_hand_computation(q_micro, contact):
    system = assemble(DESIGN.network())
    sim = Simulator(system)
    omega, phi = 2500.0, 1.1
    q = np.array(q_micro) * 1e-6  # rad
    v = np.array([0.02, -0.015])  # rad/s relative to the static state
    state = np.concatenate([q, v, [phi]])
    delta, delta_rate, k, force = (a[0, 0] for a in sim.mesh_history(state, omega))
    hand = _hand(q, v, phi, omega)
    h = DESIGN.backlash / 2
    expected_contact = (
        "drive flank" if hand["delta"] > h else ("back flank" if hand["delta"] < -h else "in the gap")
    )
    assert expected_contact == contact  # the chosen states exercise each branch of the dead zone
    assert delta == pytest.approx(hand["delta"], rel=1e-12)
    assert delta_rate == pytest.approx(hand["delta_rate"], rel=1e-12)
    assert k == pytest.approx(hand["k"], rel=1e-12)
    assert force == pytest.approx(hand["force"], rel=1e-10)
    out = np.zeros(5)
    rhs = entry_point("rhs", "python")
    rhs(0.0, state, omega, np.zeros(2), np.zeros(2), 0.0, sim.data, workspace(sim.data), out)
    assert out[2] == pytest.approx(hand["acc1"], rel=1e-9)
    assert out[3] == pytest.approx(hand["acc2"], rel=1e-9)
    assert out[4] == pytest.approx(omega)
