"""The Ravigneaux compound planetary set: suns s1 and s2, ring r, carrier c, and N pairs of short
planets a_n and long planets b_n, with the 4N meshes s1-a_n, s2-b_n, r-b_n and a_n-b_n.

Deflections follow the paper's eq. 2 (base radii r, rotations in rad, planets relative to c):
    delta_s1a = r_s1 (th_s1 - th_c) + r_a th_a      (external)
    delta_s2b = r_s2 (th_s2 - th_c) + r_b th_b      (external)
    delta_rb  = r_b th_b - r_r (th_r - th_c)        (internal)
    delta_ab  = r_a th_a + r_b th_b                 (external)
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from .. import problems, setup_vector
from ..jit import register_jitable
from ..network import GearNetwork, Member
from .common import (
    STEEL_DENSITY,
    MeshStudy,
    annulus_inertia,
    base_radius,
    disk_inertia,
    planet_values,
)

CENTRAL = ("s1", "s2", "r", "c")
MESH_KINDS = ("s1a", "s2b", "rb", "ab")
#: central members, ahead of the planets in the member order
N_CENTRAL = len(CENTRAL)


@dataclass(frozen=True)
class RavigneauxDesign(MeshStudy):
    """A Ravigneaux set described by its gear data (SI units; angles in rad).

    n_planets: planet pairs N, -.
    z_s1, z_s2, z_r, z_a, z_b: tooth counts of small sun, large sun, ring, short and long planet.
    module: normal module of all gears, m. pressure_angle: rad.
    face_width_short: width of the s1 / short-planet plane, m.
    face_width_long: width of the s2 / ring plane, m (the long planet spans both planes).
    ring_rim: radial rim thickness of the ring beyond its pitch circle, m.
    density: gear steel density, kg/m^3.
    shaft_inertia_s1, _s2, _r: inertia lumped on each central shaft besides the gear body, kg m^2.
    carrier_inertia: carrier (plates, pins, shaft) without planets, kg m^2.
    k_s1a, k_s2b, k_rb, k_ab: mean mesh stiffnesses, N/m.
    fixed, input_member, output_member: central members (s1, s2, r, c) with those roles.
    input_torque: N m on the input member. output_torque: N m, or None to take it from the
        kinematics (a given value is checked against them).
    mesh_phasing: "in_phase" (all planets alike, as in the paper) or "sequential" (planet n of
        angle psi_n = 2 pi n / N sees sun meshes z_s psi_n and ring meshes -z_r psi_n).
    """

    n_planets: int = 3
    z_s1: int = 18
    z_s2: int = 45
    z_r: int = 75
    z_a: int = 25
    z_b: int = 15
    module: float = 2.5e-3
    pressure_angle: float = math.radians(20.0)
    face_width_short: float = 0.045
    face_width_long: float = 0.015
    ring_rim: float = 0.008
    density: float = STEEL_DENSITY
    shaft_inertia_s1: float = 9.793e-4  # calibrated, see reference.py
    shaft_inertia_s2: float = 0.05
    shaft_inertia_r: float = 0.0
    carrier_inertia: float = 0.013565  # calibrated, see reference.py
    k_s1a: float = 5.028e8
    k_s2b: float = 4.809e8
    k_rb: float = 2.529e8
    k_ab: float = 4.015e8
    fixed: str = "r"
    input_member: str = "s1"
    output_member: str = "s2"
    input_torque: float = 150.0
    output_torque: float | None = None
    mesh_phasing: str = "in_phase"

    # --- geometry -------------------------------------------------------------------------
    def pitch_radius(self, teeth: int) -> float:
        return 0.5 * self.module * teeth

    @property
    def centre_distance_s1a(self) -> float:
        return self.pitch_radius(self.z_s1 + self.z_a)

    @property
    def centre_distance_s2b(self) -> float:
        return self.pitch_radius(self.z_s2 + self.z_b)

    @property
    def centre_distance_ab(self) -> float:
        return self.pitch_radius(self.z_a + self.z_b)

    @property
    def pair_angle(self) -> float:
        """Angle about the set's axis between a_n and b_n, rad (law of cosines)."""
        ra, rb, d = self.centre_distance_s1a, self.centre_distance_s2b, self.centre_distance_ab
        cos = (ra**2 + rb**2 - d**2) / (2 * ra * rb)
        return math.acos(max(-1.0, min(1.0, cos)))

    def problems(self) -> list[str]:
        """Every problem of the design, in words (gearset.problems: the checks the native FMU
        runs too)."""
        values = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        return problems.render(problems.records(setup_vector.pack(values, complete=False), "design"), values)

    # --- the network --------------------------------------------------------------------------
    def members(self) -> tuple[Member, ...]:
        inertia, radius, teeth, _, orbit = ravigneaux_member_values(
            self.n_planets, self.z_s1, self.z_s2, self.z_r, self.z_a, self.z_b, self.module,
            self.pressure_angle, self.face_width_short, self.face_width_long, self.ring_rim,
            self.density, self.shaft_inertia_s1, self.shaft_inertia_s2, self.shaft_inertia_r,
            self.carrier_inertia,
        )  # fmt: skip
        names = member_names(self.n_planets)
        return tuple(
            Member(name, float(inertia[i]), float(radius[i]), int(teeth[i]))
            if i < len(CENTRAL)
            else Member(name, float(inertia[i]), float(radius[i]), int(teeth[i]), "c", float(orbit[i]))
            for i, name in enumerate(names)
        )

    def meshes(self):
        gear, mate, internal, stiffness, phase = ravigneaux_mesh_values(
            self.n_planets, self.mesh_phasing == "sequential", self.z_s1, self.z_s2, self.z_r,
            self.k_s1a, self.k_s2b, self.k_rb, self.k_ab,
        )  # fmt: skip
        names = member_names(self.n_planets)
        return tuple(
            self.mesh(
                name, names[gear[k]], names[mate[k]], float(stiffness[k]), bool(internal[k]), float(phase[k])
            )
            for k, name in enumerate(mesh_names(self.n_planets))
        )

    def network(self) -> GearNetwork:
        """Validate the design and build its gear network, with the load case applied."""
        self.raise_problems("Ravigneaux design")
        roles, fixed = (self.input_member, self.output_member), (self.fixed,)
        return self.loaded_network("ravigneaux", self.members(), self.meshes(), "s1a[1]", roles, fixed)


def member_names(n_planets: int) -> tuple[str, ...]:
    """The members in coordinate order: s1, s2, r, c, then a_n, b_n for each planet pair."""
    return CENTRAL + tuple(f"{kind}{n}" for n in range(1, n_planets + 1) for kind in ("a", "b"))


def mesh_names(n_planets: int) -> tuple[str, ...]:
    """The meshes in order: s1a[n], s2b[n], rb[n], ab[n] for each planet pair."""
    return tuple(f"{kind}[{n}]" for n in range(1, n_planets + 1) for kind in MESH_KINDS)


@register_jitable
def ravigneaux_member_values(
    n_planets, z_s1, z_s2, z_r, z_a, z_b, module, pressure_angle, face_width_short,
    face_width_long, ring_rim, density, shaft_inertia_s1, shaft_inertia_s2, shaft_inertia_r,
    carrier_inertia,
):  # fmt: skip
    """Per member (``member_names`` order): inertia kg m^2, base radius m, teeth, carrier index
    (-1 for a central member) and orbit inertia kg m^2 (see RavigneauxDesign for the fields)."""
    count = N_CENTRAL + 2 * n_planets
    inertia, radius, orbit = np.zeros(count), np.zeros(count), np.zeros(count)
    teeth = np.zeros(count, dtype=np.int64)
    carrier = np.full(count, -1, dtype=np.int64)
    wide = face_width_short + face_width_long
    r_s1, r_s2, r_r = 0.5 * module * z_s1, 0.5 * module * z_s2, 0.5 * module * z_r
    inertia[0] = disk_inertia(r_s1, face_width_short, density) + shaft_inertia_s1
    inertia[1] = disk_inertia(r_s2, face_width_long, density) + shaft_inertia_s2
    inertia[2] = annulus_inertia(r_r, r_r + ring_rim, face_width_long, density) + shaft_inertia_r
    inertia[3] = carrier_inertia
    teeth[0], teeth[1], teeth[2] = z_s1, z_s2, z_r
    for i in range(3):
        radius[i] = base_radius(module, teeth[i], pressure_angle)
    orbit_a, orbit_b = 0.5 * module * (z_s1 + z_a), 0.5 * module * (z_s2 + z_b)
    for n in range(n_planets):
        for j in range(2):  # a_n, then b_n (the long planet spans both planes)
            i = N_CENTRAL + 2 * n + j
            z = z_a if j == 0 else z_b
            width, at = (face_width_short, orbit_a) if j == 0 else (wide, orbit_b)
            inertia[i], radius[i], orbit[i] = planet_values(module, z, pressure_angle, width, at, density)
            teeth[i] = z
            carrier[i] = 3
    return inertia, radius, teeth, carrier, orbit


@register_jitable
def ravigneaux_mesh_values(n_planets, sequential, z_s1, z_s2, z_r, k_s1a, k_s2b, k_rb, k_ab):
    """Per mesh (``mesh_names`` order): gear and mate (member indices), internal (1: the mate is
    the ring), mean stiffness N/m and phase offset rad. Sequential phasing: planet n at
    psi_n = 2 pi (n - 1) / N sees sun meshes z_s psi_n and ring meshes -z_r psi_n."""
    count = 4 * n_planets
    gear, mate = np.zeros(count, dtype=np.int64), np.zeros(count, dtype=np.int64)
    internal = np.zeros(count, dtype=np.int64)
    stiffness, phase = np.zeros(count), np.zeros(count)
    for n in range(n_planets):
        a, b, k = N_CENTRAL + 2 * n, N_CENTRAL + 2 * n + 1, 4 * n
        gear[k], mate[k], stiffness[k] = 0, a, k_s1a
        gear[k + 1], mate[k + 1], stiffness[k + 1] = 1, b, k_s2b
        gear[k + 2], mate[k + 2], stiffness[k + 2], internal[k + 2] = b, 2, k_rb, 1
        gear[k + 3], mate[k + 3], stiffness[k + 3] = a, b, k_ab
        if sequential:
            psi = 2 * math.pi * n / n_planets
            phase[k], phase[k + 1], phase[k + 2] = z_s1 * psi, z_s2 * psi, -z_r * psi
    return gear, mate, internal, stiffness, phase
