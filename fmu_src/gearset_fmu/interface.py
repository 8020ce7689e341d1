"""The FMU's variable list, as data: names, causality, variability, units, defaults, meaning,
and how parameter values map onto the design and co-simulation configuration.

The slave registers exactly these variables; the build writes units and documentation from the
same list, so the three never disagree. Names are Modelica-style structured names.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from gearset.cycles import CYCLE_HARMONICS
from gearset.errors import ParameterError
from gearset.presets.common import RIPPLE_ORDERS
from gearset.presets.ravigneaux import CENTRAL, RavigneauxDesign
from gearset.scales import scales
from gearset.simulate import StepPolicy

from .cosim import CYCLE_COUNT_OFF, INPUT_ATTRIBUTES, CoSimConfig, Flange  # noqa: F401 - INPUT_ATTRIBUTES: public here
from .settings import DESIGN_DEFAULTS, N_PLANETS

#: the design the FMU's parameters start from: the reference gear data, for the build's planet count
REFERENCE = dataclasses.replace(RavigneauxDesign(), n_planets=N_PLANETS, **DESIGN_DEFAULTS)

#: what the per-mesh-cycle outputs read with cycle.statistics = off
CYCLES_OFF = f"every *.cycle.* output and cycle.end_time stay NaN, cycle.count is {CYCLE_COUNT_OFF}"


@dataclass(frozen=True)
class Variable:
    """One FMU variable. kind: Real, Integer or String. causality: parameter, calculatedParameter,
    input or output. variability: fixed, tunable, continuous or discrete. target: for parameters,
    "design.<field>" or "config.<path>"."""

    name: str
    kind: str
    causality: str
    variability: str
    unit: str
    description: str
    start: Any = None
    target: str = ""


def _p(name, kind, variability, unit, description, target, start=None) -> Variable:
    if start is None:
        obj, _, field = target.partition(".")
        start = getattr(REFERENCE, field) if obj == "design" else _config_default(field)
    return Variable(name, kind, "parameter", variability, unit, description, start, target)


def _config_default(path: str) -> Any:
    value: Any = CoSimConfig()
    for part in path.split("."):
        value = getattr(value, part)
    return value


def parameters() -> list[Variable]:
    g, t = "fixed", "tunable"
    out = [
        _p("geometry.n_planets", "Integer", g, "", "number of planet pairs N (structural: this FMU's outputs are built for it)", "design.n_planets"),
        _p("geometry.z_s1", "Integer", g, "", "teeth of the small sun s1 (meshes with the short planets)", "design.z_s1"),
        _p("geometry.z_s2", "Integer", g, "", "teeth of the large sun s2 (meshes with the long planets)", "design.z_s2"),
        _p("geometry.z_r", "Integer", g, "", "teeth of the ring r; z_r = z_s2 + 2 z_b", "design.z_r"),
        _p("geometry.z_a", "Integer", g, "", "teeth of a short planet a_n", "design.z_a"),
        _p("geometry.z_b", "Integer", g, "", "teeth of a long planet b_n", "design.z_b"),
        _p("geometry.module", "Real", g, "m", "module of all gears", "design.module"),
        _p("geometry.pressure_angle", "Real", g, "rad", "pressure angle", "design.pressure_angle"),
        _p("geometry.face_width_short", "Real", g, "m", "face width of the s1 / short-planet plane", "design.face_width_short"),
        _p("geometry.face_width_long", "Real", g, "m", "face width of the s2 / ring plane", "design.face_width_long"),
        _p("geometry.ring_rim", "Real", g, "m", "ring rim thickness beyond its pitch circle", "design.ring_rim"),
        _p("geometry.density", "Real", g, "kg/m3", "gear steel density", "design.density"),
        _p("inertia.shaft_s1", "Real", g, "kg.m2", "inertia lumped on the s1 shaft besides the gear (calibrated)", "design.shaft_inertia_s1"),
        _p("inertia.shaft_s2", "Real", g, "kg.m2", "inertia lumped on the s2 shaft besides the gear", "design.shaft_inertia_s2"),
        _p("inertia.shaft_r", "Real", g, "kg.m2", "inertia lumped on the ring shaft besides the gear", "design.shaft_inertia_r"),
        _p("inertia.carrier", "Real", g, "kg.m2", "carrier without planets (calibrated)", "design.carrier_inertia"),
        _p("mesh.k_s1a", "Real", g, "N/m", "mean stiffness of the s1-a meshes (paper)", "design.k_s1a"),
        _p("mesh.k_s2b", "Real", g, "N/m", "mean stiffness of the s2-b meshes (paper)", "design.k_s2b"),
        _p("mesh.k_rb", "Real", g, "N/m", "mean stiffness of the r-b meshes (paper)", "design.k_rb"),
        _p("mesh.k_ab", "Real", g, "N/m", "mean stiffness of the a-b meshes (paper)", "design.k_ab"),
        _p("mesh.backlash", "Real", t, "m", "total backlash b of every mesh (dead-zone width)", "design.backlash"),
        _p("mesh.stiffness_ratio", "Real", t, "1", "C_k = k_a / k_m, first stiffness harmonic", "design.stiffness_ratio"),
        _p("mesh.stiffness_phase", "Real", t, "rad", "phase of the stiffness harmonic", "design.stiffness_phase"),
        _p("mesh.te_mean", "Real", t, "m", "mean static transmission error", "design.te_mean"),
        _p("mesh.te_amplitude", "Real", t, "m", "first-harmonic static transmission error amplitude", "design.te_amplitude"),
        _p("mesh.te_phase", "Real", t, "rad", "phase of the TE harmonic", "design.te_phase"),
        _p("mesh.damping_ratio", "Real", t, "1", "mesh damping ratio xi (paper eq. 3b)", "design.damping_ratio"),
        _p("mesh.damping_model", "String", g, "", "mesh damping: viscous (paper's, also in the gap) or contact (ElastoBacklash: only in contact, no force jump)", "design.damping_model"),
        _p("mesh.fixed_member_damping", "String", g, "", "mass of the fixed member in eq. 3b: own_inertia (paper's) or rigid (infinite)", "design.fixed_member_damping"),
        _p("mesh.phasing", "String", g, "", "planet mesh phasing: in_phase or sequential", "design.mesh_phasing"),
        _p("mesh.length_scale", "Real", g, "m", "characteristic length b_d of the dimensionless outputs", "design.length_scale"),
        _p("excitation.mode", "String", g, "", "mesh phase: prescribed (from mesh_frequency) or rolling (from the motion)", "design.excitation"),
        _p("load.fixed", "String", g, "", "fixed central member (s1, s2, r or c)", "design.fixed"),
        _p("load.input_member", "String", g, "", "input central member", "design.input_member"),
        _p("load.output_member", "String", g, "", "output central member", "design.output_member"),
        _p("load.input_torque", "Real", t, "N.m", "static input torque: the initial equilibrium and the reference load", "design.input_torque"),
        *_ripple_parameters(),
        _p("input_flange.mode", "String", g, "", "torque: torque input; motion: angle and speed inputs through a shaft", "config.input_flange.mode"),
        _p("input_flange.shaft_stiffness", "Real", g, "N.m/rad", "shaft stiffness of a motion-driven input flange", "config.input_flange.shaft_stiffness"),
        _p("input_flange.shaft_damping", "Real", g, "N.m.s/rad", "shaft damping of a motion-driven input flange", "config.input_flange.shaft_damping"),
        _p("output_flange.mode", "String", g, "", "torque or motion, as for the input flange", "config.output_flange.mode"),
        _p("output_flange.shaft_stiffness", "Real", g, "N.m/rad", "shaft stiffness of a motion-driven output flange", "config.output_flange.shaft_stiffness"),
        _p("output_flange.shaft_damping", "Real", g, "N.m.s/rad", "shaft damping of a motion-driven output flange", "config.output_flange.shaft_damping"),
        _p("solver.steps_per_mesh_period", "Integer", g, "", "internal RK4 steps per mesh period (at least)", "config.policy.steps_per_mesh_period"),
        _p("solver.steps_per_natural_period", "Integer", g, "", "internal steps per period of the highest natural frequency (at least)", "config.policy.steps_per_natural_period"),
        _p("solver.max_mesh_frequency", "Real", g, "rad/s", "rolling mode: mesh frequency the fixed internal step is sized for (0: natural bound only)", "config.max_mesh_frequency"),
        _p("initial.input_speed", "Real", g, "rad/s", "rigid-body speed at the start, as the input member's speed", "config.initial_input_speed"),
        _p("cycle.statistics", "String", g, "", f"on: the per-mesh-cycle outputs are computed; off: they are not ({CYCLES_OFF}) and a doStep costs less", "config.cycle_statistics"),
    ]  # fmt: skip
    static = dict((t.member, t.mean) for t in REFERENCE.network().torques)
    out.append(Variable("load.output_torque", "Real", "calculatedParameter", "fixed", "N.m",
                        "static output torque that balances load.input_torque (from the kinematics)",
                        static[REFERENCE.output_member]))  # fmt: skip
    return out


def _ripple_parameters() -> list[Variable]:
    out = []
    for role, member in (("input", "input member"), ("output", "output member")):
        for h in RIPPLE_ORDERS:
            out += [
                _p(f"load.{role}_ripple_amplitude[{h}]", "Real", "tunable", "N.m", f"torque ripple on the {member}: amplitude A of A cos({h} phi + phase), phi the mesh phase", f"design.{role}_ripple_amplitude_{h}"),
                _p(f"load.{role}_ripple_phase[{h}]", "Real", "tunable", "rad", f"phase of the order-{h} torque ripple on the {member}", f"design.{role}_ripple_phase_{h}"),
            ]  # fmt: skip
    return out


def design_field_names() -> dict[str, str]:
    """FMU parameter name -> RavigneauxDesign field (``mesh.backlash`` -> ``backlash``), for every
    parameter that sets the design (the others configure the co-simulation)."""
    return {v.name: v.target.partition(".")[2] for v in parameters() if v.target.startswith("design.")}


def inputs() -> list[Variable]:
    w_d = scales(REFERENCE.network()).frequency
    static = dict((t.member, t.mean) for t in REFERENCE.network().torques)
    c = "continuous"
    return [
        Variable("mesh_frequency", "Real", "input", c, "rad/s", "prescribed mesh frequency (mesh phase rate); changing it keeps the phase continuous", round(0.6 * w_d, 3)),
        Variable("input_flange.tau", "Real", "input", c, "N.m", "external torque on the input member (torque mode)", REFERENCE.input_torque),
        Variable("input_flange.phi", "Real", "input", c, "rad", "angle of the shaft end driving the input member (motion mode)", 0.0),
        Variable("input_flange.w", "Real", "input", c, "rad/s", "speed of the shaft end driving the input member (motion mode)", 0.0),
        Variable("output_flange.tau", "Real", "input", c, "N.m", "external torque on the output member (torque mode)", static[REFERENCE.output_member]),
        Variable("output_flange.phi", "Real", "input", c, "rad", "angle of the shaft end driving the output member (motion mode)", 0.0),
        Variable("output_flange.w", "Real", "input", c, "rad/s", "speed of the shaft end driving the output member (motion mode)", 0.0),
    ]  # fmt: skip


def outputs(n_planets: int = REFERENCE.n_planets) -> list[Variable]:
    c = "continuous"
    out = [
        Variable("mesh_phase", "Real", "output", c, "rad", "global mesh phase phi (2 pi per tooth); mesh k sees phi + its offset"),
        Variable("mesh_rate", "Real", "output", c, "rad/s", "d(mesh_phase)/dt: the actual mesh frequency"),
    ]  # fmt: skip
    names = {"s1": "small sun s1", "s2": "large sun s2", "r": "ring r", "c": "carrier c"}
    for m in CENTRAL:
        out += [
            Variable(f"{m}.phi", "Real", "output", c, "rad", f"rotation of the {names[m]}"),
            Variable(f"{m}.w", "Real", "output", c, "rad/s", f"speed of the {names[m]}"),
            Variable(f"{m}.a", "Real", "output", c, "rad/s2", f"angular acceleration of the {names[m]}"),
        ]
    for n in range(1, n_planets + 1):
        for kind, label in (("s1a", "s1-a"), ("s2b", "s2-b"), ("rb", "r-b"), ("ab", "a-b")):
            k = f"{kind}[{n}]"
            out += [
                Variable(f"{k}.delta", "Real", "output", c, "m", f"{label}{n} mesh deflection along the line of action (eq. 2, TE included)"),
                Variable(f"{k}.delta_bar", "Real", "output", c, "1", f"{label}{n} mesh deflection / b_d (paper's dimensionless deflection)"),
                Variable(f"{k}.force", "Real", "output", c, "N", f"{label}{n} dynamic mesh force k(t) f(delta) + c delta' (contact damping model: damping only in contact, never pulling)"),
                Variable(f"{k}.contact", "Integer", "output", "discrete", "", f"{label}{n} contact: 1 positive flank, 0 separated, -1 negative flank"),
                Variable(f"{k}.te", "Real", "output", c, "m", f"{label}{n} static transmission error e(phi)"),
            ]  # fmt: skip
    out += cycle_outputs(n_planets)
    out += [
        Variable("input_flange.shaft_torque", "Real", "output", c, "N.m", "torque acting on the input member from outside: input_flange.tau in torque mode, the shaft torque shaft_stiffness (phi_end - phi) + shaft_damping (w_end - w) in motion mode"),
        Variable("output_flange.shaft_torque", "Real", "output", c, "N.m", "torque acting on the output member from outside: output_flange.tau in torque mode, the shaft torque shaft_stiffness (phi_end - phi) + shaft_damping (w_end - w) in motion mode"),
        Variable("model_hash", "String", "output", "discrete", "", "SHA-256 of the bundled physics and FMU adapter packages that are executing"),
        Variable("status_message", "String", "output", "discrete", "", "empty, or every parameter problem that keeps the FMU from stepping"),
    ]  # fmt: skip
    return out


#: the per-mesh-cycle statistics (definitions in gearset.kernel, "per-mesh-cycle statistics")
CYCLE_STATISTICS = (
    ("min", "m", "smallest deflection over the internal grid points of the last mesh cycle and its ends"),
    ("max", "m", "largest deflection over the internal grid points of the last mesh cycle and its ends"),
    ("mean", "m", "mean deflection over the last mesh cycle (trapezoid rule in mesh phase)"),
    ("rms", "m", "root mean square deflection over the last mesh cycle (trapezoid rule in mesh phase)"),
    ("poincare", "m", "deflection at the start of the last mesh cycle (mesh phase a multiple of 2 pi)"),
    ("separated", "1", "fraction of the last mesh cycle (in phase) spent in the backlash gap"),
)
CYCLE_HARMONIC_STATISTICS = (
    ("a", "m", "cosine coefficient of harmonic {h} of the mesh phase over the last mesh cycle"),
    ("b", "m", "sine coefficient of harmonic {h} of the mesh phase over the last mesh cycle"),
    ("h", "m", "amplitude of harmonic {h} of the mesh phase over the last mesh cycle"),
)


def cycle_outputs(n_planets: int = REFERENCE.n_planets) -> list[Variable]:
    """The per-mesh-cycle outputs: published when the global mesh phase passes a multiple of
    2 pi, from the committed internal steps (not the communication points); with
    cycle.statistics = off, never (see CYCLES_OFF)."""
    d = "discrete"
    out = [
        Variable(
            "cycle.count",
            "Integer",
            "output",
            d,
            "",
            f"mesh cycles completed since initialisation ({CYCLE_COUNT_OFF} with cycle.statistics = off)",
        ),
        Variable(
            "cycle.end_time",
            "Real",
            "output",
            d,
            "s",
            "time at which the last mesh cycle ended (NaN with cycle.statistics = off)",
        ),
    ]
    for n in range(1, n_planets + 1):
        for kind, label in (("s1a", "s1-a"), ("s2b", "s2-b"), ("rb", "r-b"), ("ab", "a-b")):
            k = f"{kind}[{n}]"
            out += [Variable(f"{k}.cycle.{s}", "Real", "output", d, u, f"{label}{n}: {text}")
                    for s, u, text in CYCLE_STATISTICS]  # fmt: skip
            out += [Variable(f"{k}.cycle.{s}[{h}]", "Real", "output", d, u, f"{label}{n}: {text.format(h=h)}")
                    for s, u, text in CYCLE_HARMONIC_STATISTICS for h in range(1, CYCLE_HARMONICS + 1)]  # fmt: skip
    return out


def all_variables() -> list[Variable]:
    return parameters() + inputs() + outputs()


def variable(name: str) -> Variable:
    """The variable called ``name`` (KeyError for a name this FMU does not have)."""
    return {v.name: v for v in all_variables()}[name]


def fmu_start_values(design: RavigneauxDesign) -> dict[str, Any]:
    """FMU parameter values (SI, by FMU name) for a design, for those that differ from the FMU's
    defaults; a ParameterError for a design the FMU does not model."""
    if not isinstance(design, RavigneauxDesign):
        raise ParameterError(
            [f"the FMU models the Ravigneaux set only; this design is a {type(design).__name__}"],
            "design",
        )
    out = {}
    for var in parameters():
        obj, _, name = var.target.partition(".")
        if obj == "design" and getattr(design, name) != getattr(REFERENCE, name):
            out[var.name] = getattr(design, name)
    # the load acts through the flange torque inputs; the load.* parameters only set the
    # initial equilibrium, so a changed load must also be applied there
    static = {t.member: t.mean for t in design.network().torques}
    ref = {t.member: t.mean for t in REFERENCE.network().torques}
    for flange, member in (
        ("input_flange", design.input_member),
        ("output_flange", design.output_member),
    ):
        if static[member] != ref.get(member):
            out[f"{flange}.tau"] = static[member]
    return out


def build_model_inputs(values: dict[str, Any]) -> tuple[RavigneauxDesign, CoSimConfig]:
    """Design and configuration from parameter values keyed by FMU name."""
    design_changes: dict[str, Any] = {}
    config: dict[str, Any] = {"input_flange": {}, "output_flange": {}, "policy": {}}
    for var in parameters():
        if not var.target:
            continue
        obj, _, path = var.target.partition(".")
        value = values.get(var.name, var.start)
        if obj == "design":
            design_changes[path] = value
        else:
            head, _, tail = path.partition(".")
            if tail:
                config[head][tail] = value
            else:
                config[head] = value
    if design_changes.get("n_planets", REFERENCE.n_planets) != REFERENCE.n_planets:
        raise ParameterError([
            f"geometry.n_planets = {design_changes['n_planets']!r}: structural; this FMU declares outputs "
            f"for {REFERENCE.n_planets} planet pairs (rebuild the FMU for another count)"
        ], "FMU parameters")  # fmt: skip
    design = dataclasses.replace(REFERENCE, **design_changes)
    cfg = CoSimConfig(
        input_flange=Flange(**config["input_flange"]),
        output_flange=Flange(**config["output_flange"]),
        policy=StepPolicy(**config["policy"]),
        max_mesh_frequency=config["max_mesh_frequency"],
        initial_input_speed=config["initial_input_speed"],
        cycle_statistics=config["cycle_statistics"],
    )
    return design, cfg
