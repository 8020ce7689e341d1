"""What every preset shares: the mesh excitation a study varies, and the load case."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from .. import problems, setup_vector
from ..assembly import equilibrium_output_torque
from ..checks import Problems
from ..harmonics import Harmonic
from ..jit import register_jitable
from ..network import (
    ExternalTorque,
    GearNetwork,
    Member,
    Mesh,
)
from ..trig import sin_cos

STEEL_DENSITY = 7850.0  # kg/m^3
#: harmonic orders of the mesh frequency that the torque ripple fields set
RIPPLE_ORDERS = (1, 2)


@dataclass(frozen=True)
class MeshStudy:
    """Mesh excitation applied identically to every mesh (SI units).

    backlash: total backlash b of every mesh, m.
    stiffness_ratio: C_k = k_a / k_m, amplitude of the first stiffness harmonic, -.
    stiffness_phase: phase of that harmonic, rad (k = k_m (1 + C_k cos(phi + phase))).
    te_mean: mean static transmission error, m.
    te_amplitude: first-harmonic static transmission error amplitude, m.
    te_phase: phase of the TE harmonic, rad.
    damping_ratio: xi of eq. 3b, -.
    excitation: "prescribed" or "rolling" mesh phase.
    length_scale: b_d of eq. 7, m.
    damping_model: "viscous" (the paper's: c delta' also in the backlash gap) or "contact"
        (Modelica's ElastoBacklash: damping only in contact, without a force jump; see
        element.mesh_element).
    fixed_member_damping: mass of a fixed member in eq. 3b: "own_inertia" (the paper's) or
        "rigid" (infinite; more damping on the meshes with the fixed member).
    input_ripple_amplitude_h, input_ripple_phase_h (h = 1, 2): torque ripple on the input
        member, N m and rad: a term A_h cos(h phi + phase_h) of the mesh phase phi added to the
        input torque. output_ripple_amplitude_h, output_ripple_phase_h: the same on the output
        member. Amplitudes may be negative (a phase of pi).
    """

    backlash: float = 0.0
    stiffness_ratio: float = 0.0
    stiffness_phase: float = 0.0
    te_mean: float = 0.0
    te_amplitude: float = 0.0
    te_phase: float = 0.0
    damping_ratio: float = 0.05
    excitation: str = "prescribed"
    length_scale: float = 50e-6
    damping_model: str = "viscous"
    fixed_member_damping: str = "own_inertia"
    input_ripple_amplitude_1: float = 0.0
    input_ripple_phase_1: float = 0.0
    input_ripple_amplitude_2: float = 0.0
    input_ripple_phase_2: float = 0.0
    output_ripple_amplitude_1: float = 0.0
    output_ripple_phase_1: float = 0.0
    output_ripple_amplitude_2: float = 0.0
    output_ripple_phase_2: float = 0.0

    def torque_ripple(self, role: str) -> tuple[Harmonic, ...]:
        """The ripple harmonics on the ``input`` or ``output`` member (amplitudes in N m)."""
        out = []
        for h in RIPPLE_ORDERS:
            amplitude = getattr(self, f"{role}_ripple_amplitude_{h}")
            if amplitude:
                out.append(Harmonic(h, amplitude, getattr(self, f"{role}_ripple_phase_{h}")))
        return tuple(out)

    def raise_problems(self, kind: str) -> None:
        """Raise one ParameterError listing every problem of the design (``kind`` names it)."""
        p = Problems()
        p.extend(self.problems())
        p.raise_if_any(kind)

    def loaded_network(
        self,
        name: str,
        members: tuple[Member, ...],
        meshes: tuple[Mesh, ...],
        reference_mesh: str,
        roles: tuple[str, str],
        fixed: tuple[str, ...] = (),
    ) -> GearNetwork:
        """The gear network of ``members`` and ``meshes`` with the study's excitation and the
        design's load case on ``roles`` = (input member, output member): ``input_torque`` (N m)
        and the input ripple on the input member, ``output_torque`` (by default the torque that
        balances the input) and the output ripple on the output member."""
        input_member, output_member = roles
        network = GearNetwork(
            name=name,
            members=members,
            meshes=meshes,
            fixed=fixed,
            excitation=self.excitation,
            reference_mesh=reference_mesh,
            length_scale=self.length_scale,
            output_member=output_member,
            fixed_member_damping=self.fixed_member_damping,
        )
        out = self.output_torque
        if out is None:
            out = equilibrium_output_torque(network, input_member, output_member, self.input_torque)
        torques = (
            ExternalTorque(input_member, self.input_torque, self.torque_ripple("input")),
            ExternalTorque(output_member, out, self.torque_ripple("output")),
        )
        return dataclasses.replace(network, torques=torques)

    def load_problems(self, p: Problems, central: tuple[str, ...]) -> None:
        """The load case of a planetary design: fixed, input and output among ``central``,
        distinct, and finite torques (the design's fields of those names)."""
        load_case_problems(
            p,
            central,
            self.fixed,
            self.input_member,
            self.output_member,
            self.input_torque,
            self.output_torque,
        )

    def study_problems(self, p: Problems) -> None:
        """The mesh excitation's problems (gearset.problems, the checks the native FMU runs)."""
        names = {f.name for f in dataclasses.fields(MeshStudy)}
        values = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name in names}
        p.extend(
            problems.render(problems.records(setup_vector.pack(values, complete=False), "study"), values)
        )

    def mesh(
        self,
        name: str,
        gear: str,
        mate: str,
        stiffness: float,
        internal: bool = False,
        phase: float = 0.0,
    ) -> Mesh:
        k_h = (Harmonic(1, self.stiffness_ratio, self.stiffness_phase),) if self.stiffness_ratio else ()
        e_h = (Harmonic(1, self.te_amplitude, self.te_phase),) if self.te_amplitude else ()
        return Mesh(
            name=name,
            gear=gear,
            mate=mate,
            stiffness=stiffness,
            internal=internal,
            stiffness_harmonics=k_h,
            backlash=self.backlash,
            te_mean=self.te_mean,
            te_harmonics=e_h,
            damping_ratio=self.damping_ratio,
            phase=phase,
            damping_model=self.damping_model,
        )


def with_dimensionless(
    design,
    backlash: float | None = None,
    stiffness_ratio: float | None = None,
    te_mean: float | None = None,
    te_amplitude: float | None = None,
):
    """Set the paper's dimensionless study values (b, C_k, e_m, e_a), converting lengths with
    the design's b_d: backlash = b * b_d, te = e * b_d. Returns a new design."""
    b_d = design.length_scale
    changes = {}
    if backlash is not None:
        changes["backlash"] = backlash * b_d
    if stiffness_ratio is not None:
        changes["stiffness_ratio"] = stiffness_ratio
    if te_mean is not None:
        changes["te_mean"] = te_mean * b_d
    if te_amplitude is not None:
        changes["te_amplitude"] = te_amplitude * b_d
    return dataclasses.replace(design, **changes)


@register_jitable
def _two_product(a: float, b: float) -> tuple[float, float]:
    """(p, e) with p = fl(a b) and p + e = a b exactly (Dekker's split: no FMA needed)."""
    p = a * b
    t = 134217729.0 * a  # 2^27 + 1
    ah = t - (t - a)
    al = a - ah
    t = 134217729.0 * b
    bh = t - (t - b)
    bl = b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


@register_jitable
def fourth_power(x: float) -> float:
    """x^4 correctly rounded, the same on every machine (libm's pow is not: glibc's misses the
    nearest double for about 1 input in 1000), from a double-double square of a double-double
    square."""
    h, lo = _two_product(x, x)
    p, e = _two_product(h, h)
    return p + (e + (2.0 * h * lo + lo * lo))


@register_jitable
def disk_inertia(radius: float, width: float, density: float = STEEL_DENSITY) -> float:
    """Solid steel disk about its axis, kg m^2."""
    return 0.5 * density * math.pi * width * fourth_power(radius)


@register_jitable
def disk_mass(radius: float, width: float, density: float = STEEL_DENSITY) -> float:
    return density * math.pi * width * (radius * radius)


@register_jitable
def annulus_inertia(inner: float, outer: float, width: float, density: float = STEEL_DENSITY) -> float:
    return 0.5 * density * math.pi * width * (fourth_power(outer) - fourth_power(inner))


@register_jitable
def base_radius(module: float, teeth: int, pressure_angle: float) -> float:
    """Base-circle radius r_b = m z cos(alpha) / 2, m (gearset.trig: the same on every machine)."""
    return 0.5 * module * teeth * sin_cos(pressure_angle)[1]


@register_jitable
def planet_values(
    module: float, teeth: int, pressure_angle: float, width: float, orbit: float, density: float
) -> tuple[float, float, float]:
    """(inertia kg m^2, base radius m, orbit inertia kg m^2) of a planet: a steel disk at its
    pitch radius, ``width`` wide (m), whose mass orbits at radius ``orbit`` (m)."""
    radius = 0.5 * module * teeth
    return (
        disk_inertia(radius, width, density),
        base_radius(module, teeth, pressure_angle),
        disk_mass(radius, width, density) * (orbit * orbit),
    )


def planet(
    name: str,
    module: float,
    teeth: int,
    pressure_angle: float,
    width: float,
    orbit: float,
    density: float = STEEL_DENSITY,
) -> Member:
    """A planet on carrier c: a steel disk at its pitch radius, ``width`` wide (m), whose mass
    orbits at radius ``orbit`` (m)."""
    inertia, radius, orbit_inertia = planet_values(module, teeth, pressure_angle, width, orbit, density)
    return Member(name, inertia, radius, teeth, carrier="c", orbit_inertia=orbit_inertia)


def load_case_problems(
    p: Problems,
    members: tuple[str, ...],
    fixed: str,
    input_member: str,
    output_member: str,
    input_torque: float,
    output_torque: float | None,
) -> None:
    """Roles must name distinct central members; torques must be finite."""
    roles = {"fixed": fixed, "input_member": input_member, "output_member": output_member}
    for role, name in roles.items():
        if name not in members:
            p.add(f"{role} = {name!r}: must be one of {', '.join(members)}")
    if len(set(roles.values())) < 3:
        p.add(f"fixed, input_member and output_member must differ, got {roles}")
    p.finite("input_torque", input_torque)
    if output_torque is not None:
        p.finite("output_torque", output_torque)
