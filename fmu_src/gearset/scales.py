"""The paper's nondimensionalisation (eq. 7) as explicit conversions in both directions.

b_d (m) is the characteristic length; w_d = sqrt(k_m (r_i^2/I_i + r_j^2/I_j)) (rad/s) is the
characteristic frequency of the reference mesh (s1-a in the Ravigneaux set). Omega = w / w_d
with w the mesh frequency in rad/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .network import GearNetwork


@dataclass(frozen=True)
class Scales:
    """length: b_d, m. frequency: w_d, rad/s."""

    length: float
    frequency: float

    # lengths: delta_bar = delta / b_d (eq. 7a)
    def length_to_dimensionless(self, metres: float) -> float:
        return metres / self.length

    def length_from_dimensionless(self, value: float) -> float:
        return value * self.length

    # frequencies: Omega = w / w_d
    def frequency_to_dimensionless(self, rad_per_s: float) -> float:
        return rad_per_s / self.frequency

    def frequency_from_dimensionless(self, omega_bar: float) -> float:
        return omega_bar * self.frequency


def characteristic_frequency(network: GearNetwork) -> float:
    """w_d of eq. 7 for the network's reference mesh, rad/s."""
    mesh = network.reference
    gear, mate = network.member(mesh.gear), network.member(mesh.mate)
    return math.sqrt(
        mesh.stiffness * (gear.base_radius**2 / gear.inertia + mate.base_radius**2 / mate.inertia)
    )


def scales(network: GearNetwork) -> Scales:
    """The (b_d, w_d) pair of a network."""
    return Scales(network.length_scale, characteristic_frequency(network))
