"""A simple planetary set: sun s, ring r, carrier c and N planets p_n (meshes sp[n], rp[n])."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..checks import Problems
from ..network import GearNetwork, Member
from .common import (
    MeshStudy,
    annulus_inertia,
    base_radius,
    disk_inertia,
    planet,
)

CENTRAL = ("s", "r", "c")


@dataclass(frozen=True)
class SimplePlanetaryDesign(MeshStudy):
    """A simple planetary set (SI units; angles in rad).

    n_planets: N. z_s, z_p, z_r: tooth counts (z_r = z_s + 2 z_p). module: m. pressure_angle: rad.
    face_width: m. ring_rim: ring rim thickness beyond its pitch circle, m.
    shaft_inertia_s, shaft_inertia_r: lumped on the sun and ring shafts, kg m^2.
    carrier_inertia: carrier without planets, kg m^2.
    k_sp, k_rp: mean sun-planet and ring-planet mesh stiffnesses, N/m.
    fixed, input_member, output_member: central members (s, r, c) with those roles.
    input_torque, output_torque: N m (output None: from the kinematics).
    """

    n_planets: int = 3
    z_s: int = 30
    z_p: int = 24
    z_r: int = 78
    module: float = 2.5e-3
    pressure_angle: float = math.radians(20.0)
    face_width: float = 0.02
    ring_rim: float = 0.008
    shaft_inertia_s: float = 0.0
    shaft_inertia_r: float = 0.0
    carrier_inertia: float = 0.01
    k_sp: float = 5.0e8
    k_rp: float = 5.0e8
    fixed: str = "r"
    input_member: str = "s"
    output_member: str = "c"
    input_torque: float = 100.0
    output_torque: float | None = None

    def problems(self) -> list[str]:
        p = Problems()
        p.integer_at_least("n_planets", self.n_planets, 1)
        for z in ("z_s", "z_p", "z_r"):
            p.integer_at_least(z, getattr(self, z), 6)
        for name in ("module", "face_width", "ring_rim", "k_sp", "k_rp", "carrier_inertia"):
            p.positive(name, getattr(self, name))
        for name in ("shaft_inertia_s", "shaft_inertia_r"):
            p.nonnegative(name, getattr(self, name))
        p.finite("pressure_angle", self.pressure_angle)
        self.load_problems(p, CENTRAL)
        self.study_problems(p)
        if not p.items:
            if self.z_r != self.z_s + 2 * self.z_p:
                p.add(f"z_r = {self.z_r}: must equal z_s + 2 z_p = {self.z_s + 2 * self.z_p}")
            if (self.z_s + self.z_r) % self.n_planets:
                p.add(
                    f"N = {self.n_planets} planets cannot be assembled evenly: z_s + z_r = "
                    f"{self.z_s + self.z_r} is not divisible by N"
                )
        return p.items

    def network(self) -> GearNetwork:
        self.raise_problems("simple planetary design")
        m, a = self.module, self.pressure_angle
        r = lambda z: 0.5 * m * z  # noqa: E731
        orbit = r(self.z_s + self.z_p)
        members = [
            Member(
                "s",
                disk_inertia(r(self.z_s), self.face_width) + self.shaft_inertia_s,
                base_radius(m, self.z_s, a),
                self.z_s,
            ),
            Member(
                "r",
                annulus_inertia(r(self.z_r), r(self.z_r) + self.ring_rim, self.face_width)
                + self.shaft_inertia_r,
                base_radius(m, self.z_r, a),
                self.z_r,
            ),
            Member("c", self.carrier_inertia),
        ]
        meshes = []
        for n in range(1, self.n_planets + 1):
            members.append(planet(f"p{n}", m, self.z_p, a, self.face_width, orbit))
            meshes += [
                self.mesh(f"sp[{n}]", "s", f"p{n}", self.k_sp),
                self.mesh(f"rp[{n}]", f"p{n}", "r", self.k_rp, internal=True),
            ]
        roles = (self.input_member, self.output_member)
        return self.loaded_network(
            "simple_planetary", tuple(members), tuple(meshes), "sp[1]", roles, (self.fixed,)
        )
