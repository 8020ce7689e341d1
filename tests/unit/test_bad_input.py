"""Every kind of bad input gets one clear error naming each problem and its value."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gearset import (
    GearNetwork,
    Harmonic,
    Member,
    Mesh,
    ParameterError,
    SimulationError,
    Simulator,
    assemble,
    scales,
)
from gearset.params_io import apply_overrides
from gearset.presets import RavigneauxDesign

from ..support import assert_problems_listed


def _problems(design) -> list[str]:
    with pytest.raises(ParameterError) as info:
        design.network()
    return info.value.problems


def test_all_problems_reported_at_once():
    bad = dataclasses.replace(
        RavigneauxDesign(),
        carrier_inertia=-1.0,
        k_s1a=0.0,
        backlash=-1e-6,
        stiffness_ratio=1.2,
        n_planets=0,
        damping_ratio=math.nan,
        input_torque=math.inf,
    )
    problems = _problems(bad)
    text = "\n".join(problems)
    for fragment in (
        "carrier_inertia = -1.0",
        "k_s1a = 0.0",
        "backlash = -1e-06",
        "stiffness_ratio = 1.2",
        "n_planets = 0",
        "damping_ratio = nan",
        "input_torque = inf",
    ):
        assert fragment in text
    assert len(problems) >= 7


def test_inconsistent_tooth_counts():
    text = "\n".join(_problems(dataclasses.replace(RavigneauxDesign(), z_r=80)))
    assert "z_r = 80" in text and "z_s2 + 2 z_b = 75" in text
    text = "\n".join(_problems(dataclasses.replace(RavigneauxDesign(), z_s1=19)))
    assert "cannot be assembled" in text and "z_r - z_s1 = 56" in text


def test_generic_network_checks():
    members = (Member("g1", -1.0, 0.03, 20), Member("g2", 1e-3, 0.0, 30))
    mesh = Mesh(
        "m",
        "g1",
        "g2",
        stiffness=-5.0,
        backlash=-1.0,
        stiffness_harmonics=(Harmonic(1, 1.1), Harmonic(2, 0.3, math.pi)),
    )
    net = GearNetwork("bad", members, (mesh,), torques=())
    assert_problems_listed(
        lambda: assemble(net),
        "g1.inertia = -1.0",
        "mesh m.stiffness = -5.0",
        "mesh m.backlash = -1.0",
        "base_radius = 0.0",
        "k(t)/k_m reaches",
    )


def test_bad_overrides_listed_together():
    with pytest.raises(ParameterError) as info:
        apply_overrides(RavigneauxDesign(), ["nonsense=1", "z_s1=abc", "backlash"])
    assert len(info.value.problems) == 3


def test_blow_up_stops_with_time_and_place():
    system = assemble(RavigneauxDesign().network())
    sim = Simulator(system)
    w = scales(system.network).frequency_from_dimensionless(1.0)
    y0 = sim.static_state()
    too_large = 50 * sim.max_step(w)  # far past RK4's stability limit
    with pytest.raises(SimulationError) as info:
        sim.advance(y0, 0.0, 10_000, too_large, w)
    assert info.value.time is not None and info.value.time > 0
    assert "non-finite at t =" in str(info.value) and "largest component" in str(info.value)


def test_non_finite_initial_state_is_rejected():
    system = assemble(RavigneauxDesign().network())
    sim = Simulator(system)
    y0 = sim.static_state()
    y0[3] = np.nan
    with pytest.raises(SimulationError, match="non-finite state"):
        sim.advance(y0, 0.0, 10, 1e-6, 1000.0)
