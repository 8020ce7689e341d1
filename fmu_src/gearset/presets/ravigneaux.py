"""The Ravigneaux compound planetary set: suns s1 and s2, ring r, carrier c, and N pairs of short
planets a_n and long planets b_n, with the 4N meshes s1-a_n, s2-b_n, r-b_n and a_n-b_n.

Deflections follow the paper's eq. 2 (base radii r, rotations in rad, planets relative to c):
    delta_s1a = r_s1 (th_s1 - th_c) + r_a th_a      (external)
    delta_s2b = r_s2 (th_s2 - th_c) + r_b th_b      (external)
    delta_rb  = r_b th_b - r_r (th_r - th_c)        (internal)
    delta_ab  = r_a th_a + r_b th_b                 (external)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..checks import Problems
from ..network import GearNetwork, Member
from .common import (
    STEEL_DENSITY,
    MeshStudy,
    annulus_inertia,
    base_radius,
    disk_inertia,
    planet,
)

CENTRAL = ("s1", "s2", "r", "c")
MESH_KINDS = ("s1a", "s2b", "rb", "ab")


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

    def geometry_problems(self, p: Problems) -> None:
        n, m = self.n_planets, self.module
        if self.z_r != self.z_s2 + 2 * self.z_b:
            p.add(
                f"z_r = {self.z_r}: the long planet meshes with s2 and r on one centre distance, so "
                f"z_r must equal z_s2 + 2 z_b = {self.z_s2 + 2 * self.z_b}"
            )
        ra, rb, d = self.centre_distance_s1a, self.centre_distance_s2b, self.centre_distance_ab
        if not (abs(ra - rb) < d < ra + rb):
            p.add(
                f"centre distances s1-a = {ra:.6g} m, s2-b = {rb:.6g} m, a-b = {d:.6g} m do not "
                "close a triangle (|R_a - R_b| < a_ab < R_a + R_b)"
            )
            return
        if (self.z_r + self.z_s2) % n:
            p.add(
                f"N = {n} planets cannot be assembled evenly: z_r + z_s2 = "
                f"{self.z_r + self.z_s2} is not divisible by N"
            )
        if (self.z_r - self.z_s1) % n:
            p.add(
                f"N = {n} planets cannot be assembled evenly: z_r - z_s1 = "
                f"{self.z_r - self.z_s1} is not divisible by N"
            )
        tip = {k: self.pitch_radius(getattr(self, f"z_{k}")) + m for k in ("s1", "a", "b")}
        ring_tip = self.pitch_radius(self.z_r) - m
        if rb - tip["b"] <= tip["s1"]:
            p.add(
                f"long planet (tip radius {tip['b']:.6g} m at {rb:.6g} m) collides with sun s1 "
                f"(tip radius {tip['s1']:.6g} m)"
            )
        if ra + tip["a"] >= ring_tip:
            p.add(
                f"short planet reaches radius {ra + tip['a']:.6g} m, beyond the ring's tip "
                f"circle {ring_tip:.6g} m"
            )
        gap = 2 * math.pi / n - self.pair_angle
        neighbour = math.sqrt(ra**2 + rb**2 - 2 * ra * rb * math.cos(gap))
        if n > 1 and neighbour <= tip["a"] + tip["b"]:
            p.add(
                f"short planet a_n and long planet b_(n+1) overlap ({neighbour:.6g} m apart, "
                f"tips {tip['a'] + tip['b']:.6g} m)"
            )
        for name, radius in (("a", ra), ("b", rb)):
            if n > 1 and 2 * radius * math.sin(math.pi / n) <= 2 * tip[name]:
                p.add(f"adjacent {name} planets overlap at N = {n}")

    def problems(self) -> list[str]:
        p = Problems()
        p.integer_at_least("n_planets", self.n_planets, 1)
        for z in ("z_s1", "z_s2", "z_r", "z_a", "z_b"):
            p.integer_at_least(z, getattr(self, z), 6)
        p.positive("module", self.module)
        geometry_inputs_ok = not p.items
        for name in (
            "face_width_short",
            "face_width_long",
            "ring_rim",
            "density",
            "k_s1a",
            "k_s2b",
            "k_rb",
            "k_ab",
            "carrier_inertia",
        ):
            p.positive(name, getattr(self, name))
        for name in ("shaft_inertia_s1", "shaft_inertia_s2", "shaft_inertia_r"):
            p.nonnegative(name, getattr(self, name))
        if p.finite("pressure_angle", self.pressure_angle) and not (0 < self.pressure_angle < math.pi / 2):
            p.add(f"pressure_angle = {self.pressure_angle!r} rad: must lie in (0, pi/2)")
        self.load_problems(p, CENTRAL)
        p.one_of("mesh_phasing", self.mesh_phasing, ("in_phase", "sequential"))
        self.study_problems(p)
        if geometry_inputs_ok:  # tooth counts and module are sound: check how they fit together
            self.geometry_problems(p)
        return p.items

    # --- the network --------------------------------------------------------------------------
    def members(self) -> tuple[Member, ...]:
        rb_ = lambda z: base_radius(self.module, z, self.pressure_angle)  # noqa: E731
        r = self.pitch_radius
        wide = self.face_width_short + self.face_width_long
        rho = self.density
        body = {
            "s1": disk_inertia(r(self.z_s1), self.face_width_short, rho),
            "s2": disk_inertia(r(self.z_s2), self.face_width_long, rho),
            "r": annulus_inertia(r(self.z_r), r(self.z_r) + self.ring_rim, self.face_width_long, rho),
        }
        central = (
            Member("s1", body["s1"] + self.shaft_inertia_s1, rb_(self.z_s1), self.z_s1),
            Member("s2", body["s2"] + self.shaft_inertia_s2, rb_(self.z_s2), self.z_s2),
            Member("r", body["r"] + self.shaft_inertia_r, rb_(self.z_r), self.z_r),
            Member("c", self.carrier_inertia),
        )
        planets = tuple(
            planet(f"{kind}{n}", self.module, z, self.pressure_angle, width, orbit, rho)
            for n in range(1, self.n_planets + 1)
            for kind, z, width, orbit in (
                ("a", self.z_a, self.face_width_short, self.centre_distance_s1a),
                ("b", self.z_b, wide, self.centre_distance_s2b),
            )
        )
        return central + planets

    def mesh_phases(self, n: int) -> dict[str, float]:
        if self.mesh_phasing == "in_phase":
            return dict.fromkeys(MESH_KINDS, 0.0)
        psi = 2 * math.pi * (n - 1) / self.n_planets
        return {"s1a": self.z_s1 * psi, "s2b": self.z_s2 * psi, "rb": -self.z_r * psi, "ab": 0.0}

    def meshes(self):
        out = []
        for n in range(1, self.n_planets + 1):
            ph = self.mesh_phases(n)
            out += [
                self.mesh(f"s1a[{n}]", "s1", f"a{n}", self.k_s1a, phase=ph["s1a"]),
                self.mesh(f"s2b[{n}]", "s2", f"b{n}", self.k_s2b, phase=ph["s2b"]),
                self.mesh(f"rb[{n}]", f"b{n}", "r", self.k_rb, internal=True, phase=ph["rb"]),
                self.mesh(f"ab[{n}]", f"a{n}", f"b{n}", self.k_ab, phase=ph["ab"]),
            ]
        return tuple(out)

    def network(self) -> GearNetwork:
        """Validate the design and build its gear network, with the load case applied."""
        self.raise_problems("Ravigneaux design")
        roles, fixed = (self.input_member, self.output_member), (self.fixed,)
        return self.loaded_network("ravigneaux", self.members(), self.meshes(), "s1a[1]", roles, fixed)
