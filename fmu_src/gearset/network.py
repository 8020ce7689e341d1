"""A generic lumped torsional gear network: members, meshes and boundary conditions, in SI units.

Coordinates are member rotations in rad, all positive in one sense about the set's axis. A planet's
coordinate is its rotation relative to its carrier (the paper's u_{a_n c}); a central member's is
absolute. Mesh deflections along the line of action (m) follow the paper's eq. 2:

* external mesh:   delta = r_g * rho_g + r_m * rho_m - e
* internal mesh:   delta = r_g * rho_g - r_m * rho_m - e   (mate = the internal gear, e.g. a ring)

where rho is the rotation relative to the mesh frame: the carrier when either gear is a planet,
ground otherwise. Positive delta beyond half the backlash is contact on the "positive" flank
(contact state +1); see README, "Sign conventions".
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Literal

from .checks import Problems
from .harmonics import Harmonic, series_minimum

ExcitationMode = Literal["prescribed", "rolling"]
EXCITATION_MODES = ("prescribed", "rolling")
DampingModel = Literal["viscous", "contact"]
DAMPING_MODELS = ("viscous", "contact")
FixedMemberDamping = Literal["own_inertia", "rigid"]
FIXED_MEMBER_DAMPING = ("own_inertia", "rigid")


@dataclass(frozen=True)
class Member:
    """A rotating body.

    name: unique identifier.
    inertia: moment of inertia about its own axis, kg m^2 (for a central member, everything
        lumped on its shaft).
    base_radius: base-circle radius, m (0 for a carrier, which has no teeth).
    teeth: number of teeth (0 for a carrier); used for the rolling mesh phase and geometry.
    carrier: for a planet, the name of the carrier it rides on; None for a central member.
    orbit_inertia: for a planet, its mass times orbit radius squared, kg m^2 (added to the
        carrier's inertia).
    support_stiffness: torsional stiffness to ground (or to a driven base), N m/rad.
    support_damping: torsional damping to ground (or to a driven base), N m s/rad.
    """

    name: str
    inertia: float
    base_radius: float = 0.0
    teeth: int = 0
    carrier: str | None = None
    orbit_inertia: float = 0.0
    support_stiffness: float = 0.0
    support_damping: float = 0.0

    @property
    def is_planet(self) -> bool:
        return self.carrier is not None


@dataclass(frozen=True)
class Mesh:
    """A gear mesh between ``gear`` and ``mate``.

    internal: True when ``mate`` is an internal gear (a ring); ``gear`` is then the pinion.
    stiffness: mean mesh stiffness k_m, N/m.
    stiffness_harmonics: fluctuation of k(t)/k_m - 1 (amplitudes are dimensionless ratios).
    backlash: total backlash b (dead-zone width, eq. 4), m.
    te_mean: mean static transmission error, m.
    te_harmonics: static transmission error harmonics (amplitudes in m).
    damping_ratio: xi of eq. 3b, c = 2 xi sqrt(k_m / (1/M_i + 1/M_j)), M = I / r_b^2.
    phase: mesh phase offset, rad of the mesh cycle; this mesh sees phi + phase.
    damping_model: ``viscous`` (the paper's: c delta' acts in the gap too, F = k f(delta) +
        c delta') or ``contact`` (Modelica's ElastoBacklash: no force in the gap; in contact the
        damping force is limited to the elastic force, so F rises continuously from zero at the
        contact and never pulls; see element.mesh_element).
    """

    name: str
    gear: str
    mate: str
    stiffness: float
    internal: bool = False
    stiffness_harmonics: tuple[Harmonic, ...] = ()
    backlash: float = 0.0
    te_mean: float = 0.0
    te_harmonics: tuple[Harmonic, ...] = ()
    damping_ratio: float = 0.0
    phase: float = 0.0
    damping_model: DampingModel = "viscous"


@dataclass(frozen=True)
class ExternalTorque:
    """External torque on a central member, N m: mean + harmonics of the mesh phase."""

    member: str
    mean: float = 0.0
    harmonics: tuple[Harmonic, ...] = ()


@dataclass(frozen=True)
class GearNetwork:
    """A complete gear network.

    fixed: members held at zero rotation (removed from the coordinates).
    torques: external torques; members neither fixed nor loaded are free.
    excitation: ``prescribed`` (mesh phase = integral of a given mesh frequency, as in the
        paper) or ``rolling`` (mesh phase = z * relative rotation of the reference mesh's gear).
    reference_mesh: the mesh that defines w_d (eq. 7) and the rolling mesh phase.
    length_scale: b_d of eq. 7, m.
    output_member: the member whose torque follows from equilibrium (used in error messages).
    fixed_member_damping: the mass a fixed member contributes to the mesh damping of eq. 3b:
        ``own_inertia`` (the paper's: its own I / r_b^2, as if it were free) or ``rigid``
        (infinite: 1/M = 0, the damping of a gear meshing with ground).
    """

    name: str
    members: tuple[Member, ...]
    meshes: tuple[Mesh, ...]
    fixed: tuple[str, ...] = ()
    torques: tuple[ExternalTorque, ...] = ()
    excitation: ExcitationMode = "prescribed"
    reference_mesh: str = ""
    length_scale: float = 50e-6
    output_member: str | None = None
    fixed_member_damping: FixedMemberDamping = "own_inertia"
    notes: tuple[str, ...] = field(default=(), compare=False)

    def member(self, name: str) -> Member:
        for m in self.members:
            if m.name == name:
                return m
        raise KeyError(name)

    def mesh(self, name: str) -> Mesh:
        for m in self.meshes:
            if m.name == name:
                return m
        raise KeyError(name)

    @property
    def reference(self) -> Mesh:
        return self.mesh(self.reference_mesh) if self.reference_mesh else self.meshes[0]

    def problems(self) -> list[str]:
        """Every structural and numerical problem with this network (empty when valid)."""
        p = Problems()
        names = [m.name for m in self.members]
        for dup in sorted({n for n in names if names.count(n) > 1}):
            p.add(f"member name {dup!r} is used more than once")
        by_name = {m.name: m for m in self.members}
        if not self.members:
            p.add("network has no members")
        if not self.meshes:
            p.add("network has no meshes")
        for m in self.members:
            _member_problems(m, by_name, p)
        mesh_names = [m.name for m in self.meshes]
        for dup in sorted({n for n in mesh_names if mesh_names.count(n) > 1}):
            p.add(f"mesh name {dup!r} is used more than once")
        for mesh in self.meshes:
            _mesh_problems(mesh, by_name, p)
        for name in self.fixed:
            if name not in by_name:
                p.add(f"fixed member {name!r} does not exist")
            elif by_name[name].is_planet:
                p.add(f"fixed member {name!r} is a planet; only central members can be fixed")
        for torque in self.torques:
            if torque.member not in by_name:
                p.add(f"torque on {torque.member!r}: member does not exist")
            elif torque.member in self.fixed:
                p.add(f"torque on {torque.member!r}: member is fixed")
            p.finite(f"torque[{torque.member}].mean", torque.mean)
            for h in torque.harmonics:
                _harmonic_problems(f"torque[{torque.member}].harmonic", h, p)
        p.one_of("excitation", self.excitation, EXCITATION_MODES)
        p.one_of("fixed_member_damping", self.fixed_member_damping, FIXED_MEMBER_DAMPING)
        if self.reference_mesh and self.reference_mesh not in mesh_names:
            p.add(f"reference_mesh = {self.reference_mesh!r}: no such mesh")
        p.positive("length_scale", self.length_scale)
        return p.items

    def validate(self) -> GearNetwork:
        p = Problems()
        p.extend(self.problems())
        p.raise_if_any(f"gear network {self.name!r}")
        return self


def _member_problems(m: Member, by_name: dict[str, Member], p: Problems) -> None:
    p.positive(f"{m.name}.inertia", m.inertia)
    p.nonnegative(f"{m.name}.base_radius", m.base_radius)
    p.nonnegative(f"{m.name}.orbit_inertia", m.orbit_inertia)
    p.nonnegative(f"{m.name}.support_stiffness", m.support_stiffness)
    p.nonnegative(f"{m.name}.support_damping", m.support_damping)
    if not isinstance(m.teeth, int) or m.teeth < 0:
        p.add(f"{m.name}.teeth = {m.teeth!r}: must be a non-negative integer")
    if m.carrier is not None:
        carrier = by_name.get(m.carrier)
        if carrier is None:
            p.add(f"{m.name}.carrier = {m.carrier!r}: no such member")
        elif carrier.is_planet:
            p.add(f"{m.name}.carrier = {m.carrier!r}: a carrier cannot itself be a planet")


def _mesh_problems(mesh: Mesh, by_name: dict[str, Member], p: Problems) -> None:
    n = mesh.name
    gear, mate = by_name.get(mesh.gear), by_name.get(mesh.mate)
    if gear is None:
        p.add(f"mesh {n}.gear = {mesh.gear!r}: no such member")
    if mate is None:
        p.add(f"mesh {n}.mate = {mesh.mate!r}: no such member")
    if mesh.gear == mesh.mate:
        p.add(f"mesh {n}: gear and mate are the same member {mesh.gear!r}")
    for label, g in (("gear", gear), ("mate", mate)):
        if g is not None and not g.base_radius > 0:
            p.add(f"mesh {n}.{label} {g.name!r} has base_radius = {g.base_radius!r}; must be > 0")
    if gear is not None and mate is not None and gear.is_planet and mate.is_planet:
        if gear.carrier != mate.carrier:
            p.add(f"mesh {n}: planets {gear.name!r} and {mate.name!r} ride on different carriers")
    if mesh.internal and mate is not None and mate.is_planet:
        p.add(f"mesh {n}: internal mesh needs the internal gear as mate, got planet {mate.name!r}")
    p.positive(f"mesh {n}.stiffness", mesh.stiffness)
    p.nonnegative(f"mesh {n}.backlash", mesh.backlash)
    p.finite(f"mesh {n}.te_mean", mesh.te_mean)
    p.nonnegative(f"mesh {n}.damping_ratio", mesh.damping_ratio)
    p.finite(f"mesh {n}.phase", mesh.phase)
    p.one_of(f"mesh {n}.damping_model", mesh.damping_model, DAMPING_MODELS)
    for h in mesh.stiffness_harmonics:
        _harmonic_problems(f"mesh {n}.stiffness_harmonic", h, p)
    for h in mesh.te_harmonics:
        _harmonic_problems(f"mesh {n}.te_harmonic", h, p)
    if mesh.stiffness_harmonics and all(
        math.isfinite(h.amplitude) and math.isfinite(h.phase) for h in mesh.stiffness_harmonics
    ):
        kmin = series_minimum(tuple(mesh.stiffness_harmonics))
        if kmin <= 0:
            p.add(
                f"mesh {n}.stiffness_harmonics: k(t)/k_m reaches {kmin:.4g} <= 0; the mesh "
                "stiffness must stay positive (reduce the fluctuation amplitude below 1)"
            )


def _harmonic_problems(name: str, h: Harmonic, p: Problems) -> None:
    if not isinstance(h.order, int) or h.order < 1:
        p.add(f"{name}.order = {h.order!r}: must be an integer >= 1")
    p.finite(f"{name}[{h.order}].amplitude", h.amplitude)
    p.finite(f"{name}[{h.order}].phase", h.phase)


def inverse_mesh_mass(members: Iterable[Member]) -> float:
    """1/M_i + 1/M_j of eq. 3b, M = I / r_b^2 (1/kg): how easily the members move along the line
    of action; w_d^2 = k_m times this for the reference mesh (eq. 7)."""
    return sum(m.base_radius**2 / m.inertia for m in members)
