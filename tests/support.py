"""Helpers shared by the tests (plain functions and constants; the fixtures are in conftest.py)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from gearset import assemble
from gearset.presets import preset, with_dimensionless

ROOT = Path(__file__).resolve().parents[1]
#: a 2 x 1 grid on three Omega values, short enough for the default suite
SMALL_GRID = (
    "grid --b 1 2 --ck 0.25 --omega-min 0.9 --omega-max 1.0 --omega-step 0.05 --mesh s2b[1] "
    "--min-periods 10 --max-periods 40"
).split()


def assert_problems_listed(call, *fragments: str) -> None:
    """``call()`` raises one ParameterError whose problems name every fragment together."""
    import pytest

    from gearset.errors import ParameterError

    with pytest.raises(ParameterError) as info:
        call()
    text = "\n".join(info.value.problems)
    missing = [f for f in fragments if f not in text]
    assert not missing, (missing, text)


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


def backlash_oscillator_system(
    backlash: float = 1.0,
    ripple: float = 1.5,
    damping_ratio: float = 0.03,
    te_amplitude: float = 0.0,
    stiffness_ratio: float = 0.0,
):
    """The spur pair as a 1-DOF backlash oscillator (one elastic coordinate, the mesh deflection)
    driven by torque ripple at the mesh frequency: ``ripple`` times the mean input torque on g1,
    with the balancing ripple on g2, so the rigid-body mode stays at rest. Dimensionless b, e_a."""
    from gearset.harmonics import Harmonic
    from gearset.network import ExternalTorque

    design = with_dimensionless(
        dataclasses.replace(preset("spur_pair"), damping_ratio=damping_ratio),
        backlash=backlash,
        te_amplitude=te_amplitude,
        stiffness_ratio=stiffness_ratio,
    )
    net = design.network()
    t1, t2 = net.torques
    amp = ripple * t1.mean
    torques = (
        ExternalTorque(t1.member, t1.mean, (Harmonic(1, amp),)),
        ExternalTorque(t2.member, t2.mean, (Harmonic(1, amp * t2.mean / t1.mean),)),
    )
    return assemble(dataclasses.replace(net, torques=torques))


def elastobacklash(delta, rate, k, c, hb):
    """Modelica.Mechanics.Rotational.Components.ElastoBacklash's torque law, for arrays: the
    tests' own statement of the contact damping model (N, from m, m/s, N/m, N s/m, m)."""
    tau_c = k * (delta - np.clip(delta, -hb, hb))
    tau_d = c * rate
    pos = np.where(tau_c + tau_d <= 0, 0.0, tau_c + np.minimum(tau_c, tau_d))
    neg = np.where(tau_c + tau_d >= 0, 0.0, tau_c + np.maximum(tau_c, tau_d))
    return np.where(delta > hb, pos, np.where(delta < -hb, neg, 0.0))


def mesh_period(instance) -> float:
    return 2 * math.pi / instance.get(["mesh_frequency"])[0]


OUTPUTS = (
    "s1.phi s1.w s1.a s2.w c.w s2b[1].delta s2b[1].force s1a[2].delta ab[3].force "
    "rb[1].delta_bar mesh_phase mesh_rate"
).split()

RATTLING = {
    "mesh.backlash": 2 * 50e-6,
    "mesh.te_amplitude": 2 * 50e-6,
    "mesh.stiffness_ratio": 0.25,
    "mesh.te_mean": 0.4 * 50e-6,
}


def relative_difference(a: np.ndarray, b: np.ndarray) -> float:
    scale = np.maximum(np.abs(a).max(axis=0), 1e-300)
    return float(np.max(np.abs(a - b) / scale))


def jump_design():
    """The reference set with a strong TE and no stiffness ripple: a softening jump near 0.33."""
    d = with_dimensionless(preset("ravigneaux_reference"), te_amplitude=0.8, stiffness_ratio=0.0)
    return dataclasses.replace(d, input_torque=1500.0)
