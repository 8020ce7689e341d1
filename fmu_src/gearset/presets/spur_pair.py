"""Two gears on fixed axes with one external mesh: the single-mesh reference problem."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..checks import Problems
from ..network import GearNetwork, Member
from .common import MeshStudy, base_radius, disk_inertia


@dataclass(frozen=True)
class SpurPairDesign(MeshStudy):
    """A spur gear pair (SI units; angles in rad).

    z_1, z_2: tooth counts of pinion g1 and wheel g2. module: m. pressure_angle: rad.
    face_width: m; the gear-body inertias follow as steel disks at pitch radius.
    shaft_inertia_1, shaft_inertia_2: inertia lumped on each shaft, kg m^2.
    stiffness: mean mesh stiffness, N/m.
    input_torque: on g1, N m. output_torque: on g2, N m (None: from equilibrium).
    The input member is g1, the output member g2 (for the torque ripple fields).
    """

    z_1: int = 25
    z_2: int = 40
    module: float = 3e-3
    pressure_angle: float = math.radians(20.0)
    face_width: float = 0.02
    shaft_inertia_1: float = 0.0
    shaft_inertia_2: float = 0.0
    stiffness: float = 3.0e8
    input_torque: float = 100.0
    output_torque: float | None = None

    def problems(self) -> list[str]:
        p = Problems()
        for z in ("z_1", "z_2"):
            p.integer_at_least(z, getattr(self, z), 6)
        for name in ("module", "face_width", "stiffness"):
            p.positive(name, getattr(self, name))
        for name in ("shaft_inertia_1", "shaft_inertia_2"):
            p.nonnegative(name, getattr(self, name))
        p.finite("pressure_angle", self.pressure_angle)
        p.finite("input_torque", self.input_torque)
        if self.output_torque is not None:
            p.finite("output_torque", self.output_torque)
        self.study_problems(p)
        return p.items

    def network(self) -> GearNetwork:
        self.raise_problems("spur pair design")
        members = tuple(
            Member(
                name,
                disk_inertia(0.5 * self.module * z, self.face_width) + extra,
                base_radius(self.module, z, self.pressure_angle),
                z,
            )
            for name, z, extra in (
                ("g1", self.z_1, self.shaft_inertia_1),
                ("g2", self.z_2, self.shaft_inertia_2),
            )
        )
        return self.loaded_network(
            "spur_pair", members, (self.mesh("g12", "g1", "g2", self.stiffness),), "g12", ("g1", "g2")
        )
