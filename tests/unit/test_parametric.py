"""The in-contact system's Floquet multipliers against Mathieu's equation, and what they predict
for the whole gear set: the growth rate of a motion with (almost) no gap, and escape without
bound of a large motion with the gap, inside a tongue."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq

import gearset
from gearset.parametric import GROWTH_MARGIN, contact_monodromy, contact_stability
from gearset.presets import preset
from gearset.simulate import Simulator
from harness.paper.designs import PaperDesign


def _spur(stiffness_ratio: float, damping_ratio: float):
    d = dataclasses.replace(
        preset("spur_pair"), stiffness_ratio=stiffness_ratio, damping_ratio=damping_ratio, backlash=1e-4
    )
    system = gearset.assemble(d.network())
    return system, float(gearset.modes(system).frequencies[0])


def _largest(sim: Simulator, w: float) -> float:
    return float(np.abs(np.linalg.eigvals(contact_monodromy(sim, w, 256))).max())


def _mathieu_boundary(eps: float, side: int) -> float:
    """Omega / w_n on the first tongue's boundary of x'' + w_n^2 (1 + eps cos(Omega t)) x = 0, to
    second order: y'' + (a - 2 q cos 2s) y = 0 with a = 4 w_n^2 / Omega^2, q = a eps / 2 has the
    transition curves a = 1 -+ q - q^2 / 8 (the next term, q^3 / 64, is 2e-8 here)."""
    a = brentq(lambda a: a * (1 + side * eps / 2) + (a * eps) ** 2 / 32 - 1, 0.5, 1.5)
    return 2.0 / math.sqrt(a)


def test_the_undamped_spur_pair_has_mathieus_first_tongue():
    eps = 0.02
    system, wn = _spur(eps, 0.0)
    sim = Simulator(system)

    def excess(omega: float) -> float:
        return _largest(sim, omega * wn) - 1.0 - 10 * GROWTH_MARGIN

    lower = brentq(excess, 1.97, 2.0, xtol=1e-11)
    upper = brentq(excess, 2.0, 2.03, xtol=1e-11)
    # the first-order curves (2 sqrt(1 -+ eps/2)) lie 1.3e-5 away: the tolerance tells them apart
    assert lower == pytest.approx(_mathieu_boundary(eps, -1), abs=2e-7)
    assert upper == pytest.approx(_mathieu_boundary(eps, +1), abs=2e-7)
    outside = contact_stability(system, np.array([1.9, 2.1]) * wn)
    assert not outside.unstable.any()  # neutral: |mu| = 1 to round-off off the tongue
    assert np.abs(outside.largest - 1.0).max() < GROWTH_MARGIN


def test_damping_lowers_the_growth_at_the_tongue_centre_as_averaging_says():
    # at Omega = 2 w_n the averaged growth rate is (eps / 4 - zeta) w_n, over a mesh period pi / w_n
    for eps, zeta in ((0.04, 0.005), (0.04, 0.0)):
        system, wn = _spur(eps, zeta)
        got = math.log(_largest(Simulator(system), 2.0 * wn))
        assert got == pytest.approx(math.pi * (eps / 4 - zeta), rel=1e-3), (eps, zeta)


def _near_the_first_tongue(point: PaperDesign):
    """The design's system, simulator and scales, and w = 0.77 w_d: near twice the first
    in-phase mode, inside its parametric tongue."""
    net = point.design().network()
    sc = gearset.scales(net)
    system = gearset.assemble(net)
    return system, Simulator(system), sc, 0.77 * sc.frequency


def test_a_motion_without_gap_grows_by_the_largest_multiplier_per_mesh_period():
    system, sim, sc, w = _near_the_first_tongue(PaperDesign(0.001, 0.25, 2.0))
    mu = _largest(sim, w)
    assert mu > 1.1  # inside the tongue near twice the first in-phase mode
    period = 2 * math.pi / w
    y = sim.static_state()
    y[: system.n_dof] += sc.length * system.elastic_basis[:, 0]
    peaks = []
    for block in range(3):
        run = sim.run(40 * period, w, y0=y, t0=40 * block * period)
        peaks.append(np.abs(sim.mesh_history(run.states, w)[0]).max())
        y = run.states[-1]
    assert (peaks[2] / peaks[1]) ** (1 / 40) == pytest.approx(mu, rel=2e-3)


def test_inside_a_tongue_the_gap_holds_a_motion_from_rest_but_not_a_large_one():
    system, sim, sc, w = _near_the_first_tongue(PaperDesign(2.0, 0.5, 2.0))
    assert _largest(sim, w) > 1.3
    period = 2 * math.pi / w
    shape = system.elastic_basis[:, 0]
    unit = shape / np.abs(system.mesh_matrix @ shape).max()  # 1 m of largest mesh deflection
    for start, bounded in ((0.0, True), (20.0, False)):
        y = sim.static_state()
        y[: system.n_dof] += start * sc.length * unit
        run = sim.run(80 * period, w, y0=y)
        late = np.abs(sim.mesh_history(run.states[-200:], w)[0]).max() / sc.length
        assert (late < 20) == bounded, (start, late)
