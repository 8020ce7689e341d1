"""What is wrong with a set-up vector (gearset.setup_vector), found by compiled code and put into
words from one table of texts.

``setup_problems`` checks a Ravigneaux design and its co-simulation options and writes one record
per problem: (code, entry index, a, b, c), the numbers a text needs. ``TEXTS`` holds each code's
text with placeholders: {name} (the entry's name as the user knows it), {value} (its value as
given), {a}, {b}, {c} (numbers; a format spec such as {a:.6g} where the text wants one) and
{options} (the allowed values). Python renders them with the values as given (``render``); the
native FMU's C layer renders the same texts with its own copy of the values. The checks are
those of RavigneauxDesign.problems and CoSimConfig.problems, which render these records.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .jit import register_jitable
from .setup_vector import (
    FIELDS,
    V_BACKLASH,
    V_CARRIER_INERTIA,
    V_CYCLE_STATISTICS,
    V_DAMPING_MODEL,
    V_DAMPING_RATIO,
    V_DENSITY,
    V_EXCITATION,
    V_FACE_WIDTH_SHORT,
    V_FIXED,
    V_FIXED_MEMBER_DAMPING,
    V_INITIAL_INPUT_SPEED,
    V_INPUT_FLANGE_MODE,
    V_INPUT_MEMBER,
    V_INPUT_RIPPLE_AMPLITUDE_1,
    V_INPUT_TORQUE,
    V_K_AB,
    V_K_S1A,
    V_LENGTH_SCALE,
    V_MAX_MESH_FREQUENCY,
    V_MESH_PHASING,
    V_MODULE,
    V_N_PLANETS,
    V_OUTPUT_FLANGE_MODE,
    V_OUTPUT_MEMBER,
    V_OUTPUT_RIPPLE_PHASE_2,
    V_OUTPUT_TORQUE,
    V_POLICY_STEPS_PER_MESH_PERIOD,
    V_POLICY_STEPS_PER_NATURAL_PERIOD,
    V_PRESSURE_ANGLE,
    V_SHAFT_INERTIA_R,
    V_SHAFT_INERTIA_S1,
    V_STIFFNESS_PHASE,
    V_STIFFNESS_RATIO,
    V_TE_AMPLITUDE,
    V_TE_MEAN,
    V_TE_PHASE,
    V_Z_A,
    V_Z_B,
    V_Z_R,
    V_Z_S1,
)
from .trig import sin_cos

#: code -> text (see the module's docstring for the placeholders); code 0 is never used
TEXTS = (
    "",
    "{name} = {value}: must be a finite number",
    "{name} = {value}: must be > 0",
    "{name} = {value}: must be >= 0",
    "{name} = {value}: must be an integer",
    "{name} = {value}: must be >= {a:.0f}",
    "{name} = {value}: must be one of {options}",
    "{name} = {value} rad: must lie in (0, pi/2)",
    "{name} = {value}: k(t) = k_m (1 + C_k cos) turns negative for C_k >= 1",
    "{name} = {value}: must be one of s1, s2, r, c",
    "fixed, input_member and output_member must differ, got {roles}",
    "z_r = {value}: the long planet meshes with s2 and r on one centre distance, so z_r must equal "
    "z_s2 + 2 z_b = {a:.0f}",
    "centre distances s1-a = {a:.6g} m, s2-b = {b:.6g} m, a-b = {c:.6g} m do not close a triangle "
    "(|R_a - R_b| < a_ab < R_a + R_b)",
    "N = {c:.0f} planets cannot be assembled evenly: z_r + z_s2 = {a:.0f} is not divisible by N",
    "N = {c:.0f} planets cannot be assembled evenly: z_r - z_s1 = {a:.0f} is not divisible by N",
    "long planet (tip radius {a:.6g} m at {b:.6g} m) collides with sun s1 (tip radius {c:.6g} m)",
    "short planet reaches radius {a:.6g} m, beyond the ring's tip circle {b:.6g} m",
    "short planet a_n and long planet b_(n+1) overlap ({a:.6g} m apart, tips {b:.6g} m)",
    "adjacent a planets overlap at N = {c:.0f}",
    "adjacent b planets overlap at N = {c:.0f}",
    "{name} = {value}: must be 'torque' or 'motion'",
    "{name} = {value}: must be a finite number >= 0",
    "{name} = {value}: must be > 0 in motion mode",
    "{name} = {value}: must be an integer >= 4",
    "{name} = {value}: must be >= 0",
    "{name} = {value}: must be finite",
    "{name} = {value}: must be 'on' or 'off'",
)
(
    _,
    NOT_FINITE,
    NOT_POSITIVE,
    NEGATIVE,
    NOT_INTEGER,
    INTEGER_BELOW,
    NOT_ONE_OF,
    ANGLE_RANGE,
    RATIO_TOO_LARGE,
    NOT_A_MEMBER,
    ROLES_NOT_DISTINCT,
    RING_TEETH,
    NO_TRIANGLE,
    ASSEMBLY_SUM,
    ASSEMBLY_DIFFERENCE,
    LONG_PLANET_HITS_SUN,
    SHORT_PLANET_PAST_RING,
    PLANET_PAIRS_OVERLAP,
    A_PLANETS_OVERLAP,
    B_PLANETS_OVERLAP,
    FLANGE_MODE,
    SHAFT_VALUE,
    MOTION_STIFFNESS,
    SOLVER_STEPS,
    NOT_NONNEGATIVE,
    NOT_FINITE_SPEED,
    ON_OR_OFF,
) = range(len(TEXTS))
#: the most problems one vector can have (every entry wrong, and each geometry check)
MAX_PROBLEMS = 2 * len(FIELDS) + 16
RECORD = 5

#: the name a problem gives an entry, where the user knows it by another (the FMU's names)
DISPLAY_NAMES = {
    "policy.steps_per_mesh_period": "solver.steps_per_mesh_period",
    "policy.steps_per_natural_period": "solver.steps_per_natural_period",
    "max_mesh_frequency": "solver.max_mesh_frequency",
    "initial_input_speed": "initial.input_speed",
    "cycle_statistics": "cycle.statistics",
}


@register_jitable
def _add(out, count, code, entry, a=0.0, b=0.0, c=0.0):
    out[count, 0], out[count, 1], out[count, 2], out[count, 3], out[count, 4] = code, entry, a, b, c
    return count + 1


@register_jitable
def _finite(out, count, v, k):
    """(count, whether entry k is finite)."""
    if math.isfinite(v[k]):
        return count, True
    return _add(out, count, NOT_FINITE, k), False


@register_jitable
def _positive(out, count, v, k):
    count, ok = _finite(out, count, v, k)
    if ok and not v[k] > 0:
        count = _add(out, count, NOT_POSITIVE, k)
    return count


@register_jitable
def _nonnegative(out, count, v, k):
    count, ok = _finite(out, count, v, k)
    if ok and v[k] < 0:
        count = _add(out, count, NEGATIVE, k)
    return count


@register_jitable
def _integer_at_least(out, count, v, k, minimum):
    """An integer entry (NaN: the value given was not an integer) of at least ``minimum``."""
    if not math.isfinite(v[k]) or v[k] != math.floor(v[k]):
        return _add(out, count, NOT_INTEGER, k), False
    if v[k] < minimum:
        return _add(out, count, INTEGER_BELOW, k, minimum), False
    return count, True


@register_jitable
def _choice(out, count, v, k, code=NOT_ONE_OF):
    if v[k] < 0:
        count = _add(out, count, code, k)
    return count


@register_jitable
def planet_tips(n, z_s1, z_s2, z_r, z_a, z_b, m):
    """Tip radii (m) of s1, a and b, the ring's tip radius, the distance between a_n and
    b_(n+1), and the chords 2 R sin(pi / N) between neighbouring a and b planets."""
    ra, rb, d = 0.5 * m * (z_s1 + z_a), 0.5 * m * (z_s2 + z_b), 0.5 * m * (z_a + z_b)
    tip_s1, tip_a, tip_b = 0.5 * m * z_s1 + m, 0.5 * m * z_a + m, 0.5 * m * z_b + m
    ring_tip = 0.5 * m * z_r - m
    cos_pair = (ra * ra + rb * rb - d * d) / (2 * ra * rb)
    pair_angle = math.acos(max(-1.0, min(1.0, cos_pair)))  # between a_n and b_n, law of cosines
    gap = 2 * math.pi / n - pair_angle
    neighbour = math.sqrt(ra * ra + rb * rb - 2 * ra * rb * sin_cos(gap)[1])
    chord = sin_cos(math.pi / n)[0]
    return tip_s1, tip_a, tip_b, ring_tip, neighbour, 2 * ra * chord, 2 * rb * chord


@register_jitable
def _geometry(out, count, v):
    """How the tooth counts and the module fit together (RavigneauxDesign.geometry_problems)."""
    n = int(v[V_N_PLANETS])
    z_s1, z_s2, z_r, z_a, z_b = (
        int(v[V_Z_S1]),
        int(v[V_Z_S1 + 1]),
        int(v[V_Z_R]),
        int(v[V_Z_A]),
        int(v[V_Z_B]),
    )
    m = v[V_MODULE]
    if z_r != z_s2 + 2 * z_b:
        count = _add(out, count, RING_TEETH, V_Z_R, z_s2 + 2 * z_b)
    ra, rb, d = 0.5 * m * (z_s1 + z_a), 0.5 * m * (z_s2 + z_b), 0.5 * m * (z_a + z_b)
    if not (abs(ra - rb) < d < ra + rb):
        return _add(out, count, NO_TRIANGLE, -1, ra, rb, d)
    if (z_r + z_s2) % n:
        count = _add(out, count, ASSEMBLY_SUM, -1, z_r + z_s2, 0.0, n)
    if (z_r - z_s1) % n:
        count = _add(out, count, ASSEMBLY_DIFFERENCE, -1, z_r - z_s1, 0.0, n)
    tip_s1, tip_a, tip_b, ring_tip, neighbour, gap_a, gap_b = planet_tips(n, z_s1, z_s2, z_r, z_a, z_b, m)
    if rb - tip_b <= tip_s1:
        count = _add(out, count, LONG_PLANET_HITS_SUN, -1, tip_b, rb, tip_s1)
    if ra + tip_a >= ring_tip:
        count = _add(out, count, SHORT_PLANET_PAST_RING, -1, ra + tip_a, ring_tip)
    if n > 1 and neighbour <= tip_a + tip_b:
        count = _add(out, count, PLANET_PAIRS_OVERLAP, -1, neighbour, tip_a + tip_b)
    if n > 1 and gap_a <= 2 * tip_a:
        count = _add(out, count, A_PLANETS_OVERLAP, -1, 0.0, 0.0, n)
    if n > 1 and gap_b <= 2 * tip_b:
        count = _add(out, count, B_PLANETS_OVERLAP, -1, 0.0, 0.0, n)
    return count


@register_jitable
def design_problems_into(v, out, count):
    """The Ravigneaux design's problems (RavigneauxDesign.problems, in its order)."""
    count, ok = _integer_at_least(out, count, v, V_N_PLANETS, 1)
    for k in range(V_Z_S1, V_Z_B + 1):
        count, ok_z = _integer_at_least(out, count, v, k, 6)
        ok = ok and ok_z
    before = count
    count = _positive(out, count, v, V_MODULE)
    geometry_inputs_ok = ok and count == before
    for k in range(V_FACE_WIDTH_SHORT, V_DENSITY + 1):
        count = _positive(out, count, v, k)
    for k in range(V_K_S1A, V_K_AB + 1):
        count = _positive(out, count, v, k)
    count = _positive(out, count, v, V_CARRIER_INERTIA)
    for k in range(V_SHAFT_INERTIA_S1, V_SHAFT_INERTIA_R + 1):
        count = _nonnegative(out, count, v, k)
    count, finite = _finite(out, count, v, V_PRESSURE_ANGLE)
    if finite and not (0 < v[V_PRESSURE_ANGLE] < math.pi / 2):
        count = _add(out, count, ANGLE_RANGE, V_PRESSURE_ANGLE)
    for k in (V_FIXED, V_INPUT_MEMBER, V_OUTPUT_MEMBER):
        count = _choice(out, count, v, k, NOT_A_MEMBER)
    f, i, o = v[V_FIXED], v[V_INPUT_MEMBER], v[V_OUTPUT_MEMBER]
    if f == i or f == o or i == o:
        count = _add(out, count, ROLES_NOT_DISTINCT, -1)
    count = _finite(out, count, v, V_INPUT_TORQUE)[0]
    if not math.isnan(v[V_OUTPUT_TORQUE]):  # NaN: taken from the kinematics
        count = _finite(out, count, v, V_OUTPUT_TORQUE)[0]
    count = _choice(out, count, v, V_MESH_PHASING)
    return study_problems_into(v, out, count, geometry_inputs_ok)


@register_jitable
def study_problems_into(v, out, count, geometry_inputs_ok):
    """The mesh study's problems (MeshStudy.study_problems), then the geometry's."""
    count = _nonnegative(out, count, v, V_BACKLASH)
    count = _nonnegative(out, count, v, V_STIFFNESS_RATIO)
    if math.isfinite(v[V_STIFFNESS_RATIO]) and v[V_STIFFNESS_RATIO] >= 1:
        count = _add(out, count, RATIO_TOO_LARGE, V_STIFFNESS_RATIO)
    count = _finite(out, count, v, V_STIFFNESS_PHASE)[0]
    count = _finite(out, count, v, V_TE_MEAN)[0]
    count = _nonnegative(out, count, v, V_TE_AMPLITUDE)
    count = _finite(out, count, v, V_TE_PHASE)[0]
    count = _nonnegative(out, count, v, V_DAMPING_RATIO)
    count = _choice(out, count, v, V_EXCITATION)
    count = _positive(out, count, v, V_LENGTH_SCALE)
    count = _choice(out, count, v, V_DAMPING_MODEL)
    count = _choice(out, count, v, V_FIXED_MEMBER_DAMPING)
    for k in range(V_INPUT_RIPPLE_AMPLITUDE_1, V_OUTPUT_RIPPLE_PHASE_2 + 1):
        count = _finite(out, count, v, k)[0]
    if geometry_inputs_ok:
        count = _geometry(out, count, v)
    return count


@register_jitable
def options_problems_into(v, out, count):
    """The co-simulation options' problems (CoSimConfig.problems, in its order)."""
    for mode in (V_INPUT_FLANGE_MODE, V_OUTPUT_FLANGE_MODE):
        count = _choice(out, count, v, mode, FLANGE_MODE)
        for k in (mode + 1, mode + 2):
            if not (math.isfinite(v[k]) and v[k] >= 0):
                count = _add(out, count, SHAFT_VALUE, k)
        if v[mode] == 1.0 and not v[mode + 1] > 0:
            count = _add(out, count, MOTION_STIFFNESS, mode + 1)
    for k in (V_POLICY_STEPS_PER_MESH_PERIOD, V_POLICY_STEPS_PER_NATURAL_PERIOD):
        if not (math.isfinite(v[k]) and v[k] == math.floor(v[k]) and v[k] >= 4):
            count = _add(out, count, SOLVER_STEPS, k)
    if not (math.isfinite(v[V_MAX_MESH_FREQUENCY]) and v[V_MAX_MESH_FREQUENCY] >= 0):
        count = _add(out, count, NOT_NONNEGATIVE, V_MAX_MESH_FREQUENCY)
    if not math.isfinite(v[V_INITIAL_INPUT_SPEED]):
        count = _add(out, count, NOT_FINITE_SPEED, V_INITIAL_INPUT_SPEED)
    return _choice(out, count, v, V_CYCLE_STATISTICS, ON_OR_OFF)


@register_jitable
def setup_problems(v, out):
    """Every problem of set-up vector ``v`` as records in ``out`` (MAX_PROBLEMS x RECORD);
    returns how many."""
    count = design_problems_into(v, out, 0)
    return options_problems_into(v, out, count)


@register_jitable
def part_problems(v, out, part):
    """The problems of one part of ``v``: 0 the design, 1 the mesh study alone (no geometry),
    2 the co-simulation options, 3 all (``setup_problems``)."""
    if part == 0:
        return design_problems_into(v, out, 0)
    if part == 1:
        return study_problems_into(v, out, 0, False)
    if part == 2:
        return options_problems_into(v, out, 0)
    return setup_problems(v, out)


#: interpreted: a hundred comparisons, cheaper than a compile
_part_problems = part_problems
PARTS = {"design": 0, "study": 1, "options": 2, "all": 3}


def records(v: np.ndarray, part: str = "all") -> np.ndarray:
    """The problem records of ``v``'s ``part`` (see PARTS)."""
    out = np.zeros((MAX_PROBLEMS, RECORD))
    count = _part_problems(np.asarray(v, dtype=np.float64), out, PARTS[part])
    return out[:count]


def render(rows: np.ndarray, values: Mapping[str, Any]) -> list[str]:
    """The texts of problem records, with the entries' values as given (``values``: entry
    name -> value, as packed)."""
    out = []
    for code, entry, a, b, c in rows:
        field = FIELDS[int(entry)] if entry >= 0 else None
        name = "" if field is None else DISPLAY_NAMES.get(field.name, field.name)
        value = None if field is None else values.get(field.name)
        roles = {r: values.get(r) for r in ("fixed", "input_member", "output_member")}
        options = ", ".join(map(repr, field.options)) if field is not None else ""
        out.append(
            TEXTS[int(code)].format(name=name, value=repr(value), a=a, b=b, c=c, options=options, roles=roles)
        )
    return out
