"""Shared fixtures: the reference set and small helpers that do not touch the model's physics."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gearset import Simulator, assemble, scales
from gearset.presets import preset, with_dimensionless


def reference(**dimensionless) -> object:
    """The reference gear data with dimensionless study values (b, C_k, e_m, e_a) set."""
    base = dataclasses.replace(preset("ravigneaux"))
    return with_dimensionless(base, **dimensionless) if dimensionless else base


def fundamental(signal: np.ndarray, samples_per_period: int) -> np.ndarray:
    """Complex first-harmonic amplitude of ``signal`` (samples x channels) sampled uniformly over
    a whole number of periods: x(t) ~ Re(X exp(i w t))."""
    n = signal.shape[0]
    assert n % samples_per_period == 0
    k = n // samples_per_period
    spectrum = np.fft.rfft(signal, axis=0) / n
    return 2.0 * spectrum[k]


@pytest.fixture(scope="session")
def linear_reference():
    """Reference set, linear: no backlash, constant stiffness, in-phase TE of 0.2 b_d."""
    design = reference(backlash=0.0, stiffness_ratio=0.0, te_mean=0.4, te_amplitude=0.2)
    system = assemble(design.network())
    return design, system, Simulator(system), scales(system.network)


def _backlash_oscillator(backlash: float = 1.0, ripple: float = 1.5, damping_ratio: float = 0.03,
                         te_amplitude: float = 0.0, stiffness_ratio: float = 0.0):  # fmt: skip
    """The spur pair as a 1-DOF backlash oscillator (one elastic coordinate, the mesh deflection)
    driven by torque ripple at the mesh frequency: ``ripple`` times the mean input torque on g1,
    with the balancing ripple on g2, so the rigid-body mode stays at rest. Dimensionless b, e_a."""
    from gearset.harmonics import Harmonic
    from gearset.network import ExternalTorque

    design = with_dimensionless(dataclasses.replace(preset("spur_pair"), damping_ratio=damping_ratio),
                                backlash=backlash, te_amplitude=te_amplitude,
                                stiffness_ratio=stiffness_ratio)  # fmt: skip
    net = design.network()
    t1, t2 = net.torques
    amp = ripple * t1.mean
    torques = (ExternalTorque(t1.member, t1.mean, (Harmonic(1, amp),)),
               ExternalTorque(t2.member, t2.mean, (Harmonic(1, amp * t2.mean / t1.mean),)))  # fmt: skip
    return assemble(dataclasses.replace(net, torques=torques))


@pytest.fixture(scope="session")
def backlash_oscillator():
    """Builder of the 1-DOF backlash oscillator with torque ripple (see _backlash_oscillator)."""
    return _backlash_oscillator
