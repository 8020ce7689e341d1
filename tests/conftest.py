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
