"""The set-up vector: every number a co-simulated Ravigneaux set is built from, in one float64
array, so that compiled code (gearset.cosim_setup), in process or in the native FMU, can build
the model with no Python object.

``FIELDS`` is the one table of its entries: the RavigneauxDesign fields, then the co-simulation
options (flanges, step policy, rolling-mode step size, initial speed, statistics), each with its
kind. A choice (a string option) is stored as its index in the options listed here, -1 for a
value that is not one of them (the validation names it). ``output_torque`` None (take it from
the kinematics) is stored as NaN. The index constants V_<NAME> (``V_N_PLANETS``, ...,
``V_INPUT_FLANGE_MODE``) are generated from the table,, and the native FMU's C layer gets the
same table (gearset_native.exports.setup_header).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, NamedTuple

import numpy as np

from .network import DAMPING_MODELS, EXCITATION_MODES, FIXED_MEMBER_DAMPING

CENTRAL_MEMBERS = ("s1", "s2", "r", "c")
MESH_PHASINGS = ("in_phase", "sequential")
FLANGE_MODES = ("torque", "motion")
ON_OFF = ("on", "off")


class Field(NamedTuple):
    """One entry: ``name`` (a RavigneauxDesign field, or a co-simulation option's path),
    ``kind`` ("real", "int" or "choice") and, for a choice, its ``options`` in code order."""

    name: str
    kind: str
    options: tuple[str, ...] = ()

    @property
    def ident(self) -> str:
        return "V_" + self.name.replace(".", "_").upper()


def _reals(*names: str) -> tuple[Field, ...]:
    return tuple(Field(n, "real") for n in names)


def _ints(*names: str) -> tuple[Field, ...]:
    return tuple(Field(n, "int") for n in names)


_RIPPLE = tuple(
    f"{role}_ripple_{what}_{h}"
    for role in ("input", "output")
    for h in (1, 2)
    for what in ("amplitude", "phase")
)

#: the set-up vector's entries, in order
FIELDS: tuple[Field, ...] = (
    *_ints("n_planets", "z_s1", "z_s2", "z_r", "z_a", "z_b"),
    *_reals("module", "pressure_angle", "face_width_short", "face_width_long", "ring_rim", "density"),
    *_reals("shaft_inertia_s1", "shaft_inertia_s2", "shaft_inertia_r", "carrier_inertia"),
    *_reals("k_s1a", "k_s2b", "k_rb", "k_ab"),
    Field("fixed", "choice", CENTRAL_MEMBERS),
    Field("input_member", "choice", CENTRAL_MEMBERS),
    Field("output_member", "choice", CENTRAL_MEMBERS),
    *_reals("input_torque", "output_torque"),
    Field("mesh_phasing", "choice", MESH_PHASINGS),
    *_reals("backlash", "stiffness_ratio", "stiffness_phase", "te_mean", "te_amplitude", "te_phase"),
    *_reals("damping_ratio"),
    Field("excitation", "choice", EXCITATION_MODES),
    *_reals("length_scale"),
    Field("damping_model", "choice", DAMPING_MODELS),
    Field("fixed_member_damping", "choice", FIXED_MEMBER_DAMPING),
    *_reals(*_RIPPLE),
    Field("input_flange.mode", "choice", FLANGE_MODES),
    *_reals("input_flange.shaft_stiffness", "input_flange.shaft_damping"),
    Field("output_flange.mode", "choice", FLANGE_MODES),
    *_reals("output_flange.shaft_stiffness", "output_flange.shaft_damping"),
    *_ints("policy.steps_per_mesh_period", "policy.steps_per_natural_period"),
    *_reals("max_mesh_frequency", "initial_input_speed"),
    Field("cycle_statistics", "choice", ON_OFF),
)
N_FIELDS = len(FIELDS)
#: entry name -> index
INDEX = {f.name: k for k, f in enumerate(FIELDS)}
BY_NAME = {f.name: f for f in FIELDS}

# the index constants, as module globals (numba compiles them as constants)
globals().update({f.ident: k for k, f in enumerate(FIELDS)})
V_N_PLANETS: int
V_Z_S1: int
V_Z_S2: int
V_Z_R: int
V_Z_A: int
V_Z_B: int
V_MODULE: int
V_PRESSURE_ANGLE: int
V_FACE_WIDTH_SHORT: int
V_FACE_WIDTH_LONG: int
V_RING_RIM: int
V_DENSITY: int
V_SHAFT_INERTIA_S1: int
V_SHAFT_INERTIA_S2: int
V_SHAFT_INERTIA_R: int
V_CARRIER_INERTIA: int
V_K_S1A: int
V_K_S2B: int
V_K_RB: int
V_K_AB: int
V_FIXED: int
V_INPUT_MEMBER: int
V_OUTPUT_MEMBER: int
V_INPUT_TORQUE: int
V_OUTPUT_TORQUE: int
V_MESH_PHASING: int
V_BACKLASH: int
V_STIFFNESS_RATIO: int
V_STIFFNESS_PHASE: int
V_TE_MEAN: int
V_TE_AMPLITUDE: int
V_TE_PHASE: int
V_DAMPING_RATIO: int
V_EXCITATION: int
V_LENGTH_SCALE: int
V_DAMPING_MODEL: int
V_FIXED_MEMBER_DAMPING: int
V_INPUT_RIPPLE_AMPLITUDE_1: int
V_INPUT_RIPPLE_PHASE_1: int
V_INPUT_RIPPLE_AMPLITUDE_2: int
V_INPUT_RIPPLE_PHASE_2: int
V_OUTPUT_RIPPLE_AMPLITUDE_1: int
V_OUTPUT_RIPPLE_PHASE_1: int
V_OUTPUT_RIPPLE_AMPLITUDE_2: int
V_OUTPUT_RIPPLE_PHASE_2: int
V_INPUT_FLANGE_MODE: int
V_INPUT_FLANGE_SHAFT_STIFFNESS: int
V_INPUT_FLANGE_SHAFT_DAMPING: int
V_OUTPUT_FLANGE_MODE: int
V_OUTPUT_FLANGE_SHAFT_STIFFNESS: int
V_OUTPUT_FLANGE_SHAFT_DAMPING: int
V_POLICY_STEPS_PER_MESH_PERIOD: int
V_POLICY_STEPS_PER_NATURAL_PERIOD: int
V_MAX_MESH_FREQUENCY: int
V_INITIAL_INPUT_SPEED: int
V_CYCLE_STATISTICS: int


def choice_code(field: Field, value: Any, unknown: dict | None = None) -> float:
    """The code of a choice's ``value``: its index in the options; a value that is not one gets
    a negative code, -1.0, or, with ``unknown`` (value -> code, shared by one packing), one per
    distinct value (-1, -2, ...), so that two roles given the same unknown member still compare
    equal."""
    if value in field.options:
        return float(field.options.index(value))
    if unknown is None:
        return -1.0
    key = repr(value)
    return unknown.setdefault(key, -1.0 - len(unknown))


def _number(field: Field, value: Any) -> float:
    """An entry's number; NaN for a value that is not one of its kind (an int entry given
    3.5, True or "3"; a real entry given text), which the validation then names."""
    if field.kind == "int":
        return float(value) if isinstance(value, int) and not isinstance(value, bool) else math.nan
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def pack(values: Mapping[str, Any], complete: bool = True) -> np.ndarray:
    """The set-up vector of ``values`` (entry name -> value). ``complete``: every entry must be
    there; otherwise a missing one is NaN (for checking a part of the vector only)."""
    missing = [f.name for f in FIELDS if f.name not in values]
    if missing and complete:
        raise KeyError(f"set-up vector: no value for {', '.join(missing)}")
    out = np.full(N_FIELDS, math.nan)
    unknown: dict[str, float] = {}
    for k, f in enumerate(FIELDS):
        if f.name not in values:
            continue
        value = values[f.name]
        if f.kind == "choice":
            out[k] = choice_code(f, value, unknown)
        elif value is not None:
            out[k] = _number(f, value)
    return out
