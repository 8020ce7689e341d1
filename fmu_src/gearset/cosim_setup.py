"""The set-up of a co-simulated Ravigneaux set from its set-up vector (gearset.setup_vector), as
compiled code: the gear data's members and meshes, the load case, the motion-driven flanges,
the assembly, the kernel data, the step bound and the static equilibrium, written into the
arenas of gearset.stepper.

The co-simulation model (gearset_fmu.cosim.CoSimModel) and the native FMU both build their
arenas with these functions, and every piece is the function the Python objects use too
(presets.ravigneaux, assembly, linear, statics), so the numbers are one computation whichever
way the model is built. Nothing here allocates a Python object: the native FMU runs it at
initialisation and whenever a tunable parameter changes.

Status codes (``SETUP_*``): OK, or why the set-up could not be made; the validation of the
parameters (presets.ravigneaux, gearset_fmu.cosim) names the problem in words.
"""

from __future__ import annotations

import math

import numpy as np

from . import exact_linalg as L
from .arena import HEADER_INDEX, I_HEADER, float_starts, float_views, int_starts, int_views
from .assembly import assemble_arrays
from .jit import register_jitable, setup_entry
from .layout import MESH_HARMONICS
from .presets.ravigneaux import ravigneaux_member_values, ravigneaux_mesh_values
from .setup_numbers import (
    STATIC_TOLERANCE,
    elastic_basis_of,
    highest_natural_frequency_of,
    kinematic_speeds_of,
    rigid_modes_of,
    static_equilibrium_arrays,
)
from .setup_vector import (
    V_BACKLASH,
    V_CARRIER_INERTIA,
    V_CYCLE_STATISTICS,
    V_DAMPING_MODEL,
    V_DAMPING_RATIO,
    V_DENSITY,
    V_EXCITATION,
    V_FACE_WIDTH_LONG,
    V_FACE_WIDTH_SHORT,
    V_FIXED,
    V_FIXED_MEMBER_DAMPING,
    V_INITIAL_INPUT_SPEED,
    V_INPUT_FLANGE_MODE,
    V_INPUT_MEMBER,
    V_INPUT_RIPPLE_AMPLITUDE_1,
    V_INPUT_TORQUE,
    V_K_AB,
    V_K_RB,
    V_K_S1A,
    V_K_S2B,
    V_LENGTH_SCALE,
    V_MAX_MESH_FREQUENCY,
    V_MESH_PHASING,
    V_MODULE,
    V_N_PLANETS,
    V_OUTPUT_FLANGE_MODE,
    V_OUTPUT_MEMBER,
    V_OUTPUT_RIPPLE_AMPLITUDE_1,
    V_OUTPUT_TORQUE,
    V_POLICY_STEPS_PER_MESH_PERIOD,
    V_POLICY_STEPS_PER_NATURAL_PERIOD,
    V_PRESSURE_ANGLE,
    V_RING_RIM,
    V_SHAFT_INERTIA_R,
    V_SHAFT_INERTIA_S1,
    V_SHAFT_INERTIA_S2,
    V_STIFFNESS_PHASE,
    V_STIFFNESS_RATIO,
    V_TE_AMPLITUDE,
    V_TE_MEAN,
    V_TE_PHASE,
    V_Z_A,
    V_Z_B,
    V_Z_R,
    V_Z_S1,
    V_Z_S2,
)
from .stepper import (
    C_CYCLE_STATISTICS,
    C_FLANGES,
    C_GRID_FREQ,
    C_H,
    C_H_NATURAL,
    C_INPUT_TIME,
    C_INPUTS,
    C_LENGTH_SCALE,
    C_MAX_MESH_FREQ,
    C_MESH_FREQ,
    C_MESH_READY,
    C_OMEGA,
    C_ROLLING,
    C_STEPS_PER_MESH_PERIOD,
    C_T_ANCHOR,
    C_T_GRID,
    C_TIME,
    F_COORD,
    F_DAMPING,
    F_MOTION,
    F_STIFFNESS,
    FLANGE_BLOCK,
    cosim_feedthrough,
    cosim_outputs,
    views,
)

#: the fewest harmonics the arenas hold: the orders the parameters set decide (a ripple of order 2
#: makes two), so a tunable change may give the model other arenas (cosim_carry_state carries the
#: state across: its segments do not depend on the harmonics)
ARENA_HARMONICS = 1
#: the reference mesh (w_d, rolling phase): s1a[1]
REFERENCE_MESH = 0

SETUP_OK = 0
#: the mean load has no static solution (the residual stays above STATIC_TOLERANCE)
SETUP_NO_STATICS = 1
#: the load case has no single rigid-body mode in which the input and output members turn
SETUP_NO_KINEMATICS = 2
#: each status in words
SETUP_TEXTS = (
    "",
    "the mean load has no static solution (check the torques against the kinematics)",
    "the load case has no single rigid-body mode in which the input and output members turn",
)

_I_N, _I_M, _I_GW = HEADER_INDEX["I_N"], HEADER_INDEX["I_M"], HEADER_INDEX["I_GW"]
_I_MC, _I_DC, _I_NH = HEADER_INDEX["I_MC"], HEADER_INDEX["I_DC"], HEADER_INDEX["I_NH"]


@register_jitable
def _series(count, amplitude, phase):
    """``count`` rows of one first-order harmonic (none where the amplitude is zero)."""
    orders = np.zeros((count, 1), dtype=np.int64)
    amplitudes, phases = np.zeros((count, 1)), np.zeros((count, 1))
    if amplitude != 0.0:
        for k in range(count):
            orders[k, 0], amplitudes[k, 0], phases[k, 0] = 1, amplitude, phase
    return orders, amplitudes, phases


@register_jitable
def _network(v):
    """The design's members and meshes as assemble_arrays takes them."""
    members = ravigneaux_member_values(
        int(v[V_N_PLANETS]), int(v[V_Z_S1]), int(v[V_Z_S2]), int(v[V_Z_R]), int(v[V_Z_A]),
        int(v[V_Z_B]), v[V_MODULE], v[V_PRESSURE_ANGLE], v[V_FACE_WIDTH_SHORT], v[V_FACE_WIDTH_LONG],
        v[V_RING_RIM], v[V_DENSITY], v[V_SHAFT_INERTIA_S1], v[V_SHAFT_INERTIA_S2],
        v[V_SHAFT_INERTIA_R], v[V_CARRIER_INERTIA],
    )  # fmt: skip
    meshes = ravigneaux_mesh_values(
        int(v[V_N_PLANETS]), v[V_MESH_PHASING] == 1.0, int(v[V_Z_S1]), int(v[V_Z_S2]), int(v[V_Z_R]),
        v[V_K_S1A], v[V_K_S2B], v[V_K_RB], v[V_K_AB],
    )  # fmt: skip
    return members, meshes


@register_jitable
def _assemble(
    v, members, meshes, support_stiffness, support_damping, torque_member, torque_mean, ripple, min_h
):
    """assemble_arrays of the design with the given supports and torques (``ripple``: per
    torque, the amplitudes and phases of orders 1 and 2)."""
    inertia, radius, teeth, carrier, orbit = members
    gear, mate, internal, stiffness, phase = meshes
    m = gear.shape[0]
    fixed = np.zeros(inertia.shape[0], dtype=np.int64)
    fixed[int(v[V_FIXED])] = 1  # the central members come first, in the choice's order
    ones = np.ones(m)
    k_h = _series(m, v[V_STIFFNESS_RATIO], v[V_STIFFNESS_PHASE])
    e_h = _series(m, v[V_TE_AMPLITUDE], v[V_TE_PHASE])
    t = torque_member.shape[0]
    t_orders = np.zeros((t, 2), dtype=np.int64)
    t_amplitudes, t_phases = np.zeros((t, 2)), np.zeros((t, 2))
    for i in range(t):
        for h in range(2):
            if ripple[i, 2 * h] != 0.0:
                t_orders[i, h], t_amplitudes[i, h], t_phases[i, h] = (
                    h + 1,
                    ripple[i, 2 * h],
                    ripple[i, 2 * h + 1],
                )
    contact = np.full(m, 1 if v[V_DAMPING_MODEL] == 1.0 else 0, dtype=np.int64)
    backlash, te_mean, damping_ratio = v[V_BACKLASH] * ones, v[V_TE_MEAN] * ones, v[V_DAMPING_RATIO] * ones
    rolling, rigid_fixed = v[V_EXCITATION] == 1.0, v[V_FIXED_MEMBER_DAMPING] == 1.0
    return assemble_arrays(
        inertia, radius, teeth, carrier, orbit, support_stiffness, support_damping, fixed,
        gear, mate, internal, stiffness, backlash, te_mean, damping_ratio, phase, contact,
        k_h[0], k_h[1], k_h[2], e_h[0], e_h[1], e_h[2],
        torque_member, torque_mean, t_orders, t_amplitudes, t_phases,
        min_h, rolling, REFERENCE_MESH, rigid_fixed,
    )  # fmt: skip


@register_jitable
def _output_torque(v, members, meshes):
    """(status, the output torque N m): given, or the one that balances the input torque over
    the single rigid-body mode (assembly.equilibrium_output_torque)."""
    if not math.isnan(v[V_OUTPUT_TORQUE]):
        return SETUP_OK, v[V_OUTPUT_TORQUE]
    n_members = members[0].shape[0]
    none = np.zeros(0, dtype=np.int64)
    bare = _assemble(
        v, members, meshes, np.zeros(n_members), np.zeros(n_members), none, np.zeros(0), np.zeros((0, 4)), 1
    )
    rigid = rigid_modes_of(bare[1], bare[14])
    column = bare[17]
    i, o = column[int(v[V_INPUT_MEMBER])], column[int(v[V_OUTPUT_MEMBER])]
    if rigid.shape[1] != 1 or i < 0 or o < 0 or abs(rigid[i, 0]) < 1e-12:
        return SETUP_NO_KINEMATICS, math.nan
    speeds = kinematic_speeds_of(rigid, i, 1.0)
    if abs(speeds[o]) < 1e-12:
        return SETUP_NO_KINEMATICS, math.nan
    return SETUP_OK, -v[V_INPUT_TORQUE] * speeds[i] / speeds[o]


@register_jitable
def _cosim_system(v, min_h):
    """(status, the output torque, the assembled arrays) of the co-simulated set: the design's
    load case, with each motion-driven flange's member tied to its base by the shaft (and its
    torque left to the shaft)."""
    members, meshes = _network(v)
    status, output_torque = _output_torque(v, members, meshes)
    return status, output_torque, _cosim_arrays(v, members, meshes, output_torque, min_h)


@register_jitable
def _cosim_arrays(v, members, meshes, output_torque, min_h):
    """assemble_arrays of the co-simulated set with the output member's torque given."""
    n_members = members[0].shape[0]
    support_stiffness, support_damping = np.zeros(n_members), np.zeros(n_members)
    torque_member = np.zeros(2, dtype=np.int64)
    torque_mean, ripple = np.zeros(2), np.zeros((2, 4))
    count = 0
    for k in range(2):  # the input flange, then the output flange
        member = int(v[V_INPUT_MEMBER]) if k == 0 else int(v[V_OUTPUT_MEMBER])
        mode = V_INPUT_FLANGE_MODE if k == 0 else V_OUTPUT_FLANGE_MODE
        mean = v[V_INPUT_TORQUE] if k == 0 else output_torque
        ripple_at = V_INPUT_RIPPLE_AMPLITUDE_1 if k == 0 else V_OUTPUT_RIPPLE_AMPLITUDE_1
        if v[mode] == 1.0:  # motion: a shaft to the driven base
            support_stiffness[member], support_damping[member] = v[mode + 1], v[mode + 2]
            continue
        torque_member[count], torque_mean[count] = member, mean
        for j in range(4):
            ripple[count, j] = v[ripple_at + j]
        count += 1
    return _assemble(
        v, members, meshes, support_stiffness, support_damping, torque_member[:count].copy(),
        torque_mean[:count].copy(), ripple[:count].copy(), min_h,
    )  # fmt: skip


@register_jitable
def _row_width(g):
    """Nonzeros of G's fullest row (at least 1): the row-sparse form's width."""
    width = 1
    for k in range(g.shape[0]):
        count = 0
        for j in range(g.shape[1]):
            if g[k, j] != 0.0:
                count += 1
        width = max(width, count)
    return width


@register_jitable
def setup_dims(v):
    """(n, m, gw, mc, dc, nh): the arenas' dimensions (gearset.arena) for set-up vector ``v``
    (the loads do not change them)."""
    members, meshes = _network(v)
    arrays = _cosim_arrays(v, members, meshes, 0.0, ARENA_HARMONICS)
    g, kc = arrays[1], arrays[3]
    n, m, nh = g.shape[1], g.shape[0], kc.shape[1]
    return n, m, _row_width(g), MESH_HARMONICS + 4 * nh, 1 + 2 * nh + 3, nh


@register_jitable
def arena_lengths(v):
    """(float arena length, int arena length) for set-up vector ``v``."""
    n, m, gw, mc, dc, nh = setup_dims(v)
    return float_starts(n, m, gw, mc, dc, nh).end, int_starts(n, m, gw, mc, dc, nh).end


@register_jitable
def cosim_setup(v, reals, ints):
    """Write the model of set-up vector ``v`` into zeroed arenas of ``arena_lengths(v)``: the
    sizes, the kernel data, the step bound, the options and flanges, the inputs at the design's
    load case (no mesh frequency, bases at rest), the outputs' shaft torques and the cycle
    statistics unset. Returns (status, the static output torque N m)."""
    status, output_torque, a = _cosim_system(v, ARENA_HARMONICS)
    mass, g, km, kc, ks, damping, contact, hb, em, ec, es, tm, tc, ts, sk, sc, rolling, column = a
    n, m = g.shape[1], g.shape[0]
    nh = kc.shape[1]
    gw = _row_width(g)
    dims = (n, m, gw, MESH_HARMONICS + 4 * nh, 1 + 2 * nh + 3, nh)
    for k in range(I_HEADER):
        ints[k] = 0
    ints[_I_N], ints[_I_M], ints[_I_GW], ints[_I_MC], ints[_I_DC], ints[_I_NH] = dims
    fv = float_views(reals, ints)
    g_idx = int_views(ints).g_idx
    minv = L.inv(mass)
    for i in range(n):
        for j in range(n):
            fv.minv[i, j] = minv[i, j]
    for k in range(m):  # row-sparse G: each mesh touches at most three coordinates
        at = 0
        for j in range(n):
            if g[k, j] != 0.0:
                g_idx[k, at], fv.g_val[k, at] = j, g[k, j]
                at += 1
    for k in range(m):
        row = fv.mesh[k]
        row[0], row[1], row[2], row[3], row[4] = km[k], damping[k], hb[k], em[k], contact[k]
        for h in range(nh):
            base = MESH_HARMONICS + h
            row[base], row[base + nh], row[base + 2 * nh], row[base + 3 * nh] = (
                kc[k, h],
                ks[k, h],
                ec[k, h],
                es[k, h],
            )
    for i in range(n):
        row = fv.dof[i]
        row[0] = tm[i]
        for h in range(nh):
            row[1 + h], row[1 + nh + h] = tc[i, h], ts[i, h]
        row[1 + 2 * nh], row[2 + 2 * nh], row[3 + 2 * nh] = sk[i], sc[i], rolling[i]
    e = elastic_basis_of(rigid_modes_of(g, sk), mass)
    w_max = highest_natural_frequency_of(mass, g, km, sk, e)
    b = views(reals, ints)
    c = b.ctrl
    c[C_H_NATURAL] = 2 * math.pi / (v[V_POLICY_STEPS_PER_NATURAL_PERIOD] * w_max)
    c[C_STEPS_PER_MESH_PERIOD] = v[V_POLICY_STEPS_PER_MESH_PERIOD]
    c[C_ROLLING] = 1.0 if v[V_EXCITATION] == 1.0 else 0.0
    c[C_MAX_MESH_FREQ] = v[V_MAX_MESH_FREQUENCY]
    c[C_LENGTH_SCALE] = v[V_LENGTH_SCALE]
    c[C_CYCLE_STATISTICS] = 1.0 if v[V_CYCLE_STATISTICS] == 0.0 else 0.0
    for k in range(2):
        member = int(v[V_INPUT_MEMBER]) if k == 0 else int(v[V_OUTPUT_MEMBER])
        mode = V_INPUT_FLANGE_MODE if k == 0 else V_OUTPUT_FLANGE_MODE
        f = C_FLANGES + FLANGE_BLOCK * k
        c[f + F_COORD] = column[member]
        c[f + F_MOTION] = 1.0 if v[mode] == 1.0 else 0.0
        c[f + F_STIFFNESS], c[f + F_DAMPING] = v[mode + 1], v[mode + 2]
    start_inputs = (0.0, v[V_INPUT_TORQUE], output_torque, 0.0, 0.0, 0.0, 0.0)
    for k in range(len(C_INPUTS)):
        c[C_INPUTS[k]] = start_inputs[k]
    c[C_GRID_FREQ] = math.nan
    for i in range(b.out.shape[0]):
        b.out[i] = math.nan
    cosim_feedthrough(reals, ints)
    return status, output_torque


@register_jitable
def cosim_static_state(v, reals, ints):
    """The initialisation's state of the model ``cosim_setup`` wrote: the static equilibrium
    under the mean load, turning at the initial rigid-body speed, as the committed state y.
    Returns (status, the statics' largest residual N m)."""
    status, _, a = _cosim_system(v, ARENA_HARMONICS)
    mass, g, km, _, _, damping, contact, hb, em, _, _, tm, _, _, sk, _, _, column = a
    n = g.shape[1]
    e = elastic_basis_of(rigid_modes_of(g, sk), mass)
    q, residual = static_equilibrium_arrays(g, km, damping, hb, contact, em, tm, sk, e, 50)
    b = views(reals, ints)
    for i in range(2 * n + 1):
        b.y[i] = 0.0
    for i in range(n):
        b.y[i] = q[i]
    speed = v[V_INITIAL_INPUT_SPEED]
    kinematic = L.null_space(g, -1.0)  # the gear-mesh mode, whether or not shafts tie the flanges
    i_in = column[int(v[V_INPUT_MEMBER])]
    if speed != 0.0 and kinematic.shape[1] == 1 and i_in >= 0 and abs(kinematic[i_in, 0]) > 1e-12:
        for i in range(n):
            b.y[n + i] = kinematic[i, 0] * (speed / kinematic[i_in, 0])
    b.ctrl[C_MESH_READY] = 0.0  # the kept mesh state is another state's
    scale = 1.0
    for i in range(n):
        scale = max(scale, abs(tm[i]))
    if status == SETUP_OK and residual > STATIC_TOLERANCE * scale:
        status = SETUP_NO_STATICS
    return status, residual


@register_jitable
def cosim_carry_state(reals, ints, old_reals, old_ints):
    """Continue in the model (reals, ints) from where the model (old_reals, old_ints) of the same
    structure is (a tunable parameter changed): its committed state, clock, inputs, outputs'
    state and mesh-cycle statistics; the new model's data gives the outputs there."""
    b, o = views(reals, ints), views(old_reals, old_ints)
    c, oc = b.ctrl, o.ctrl
    for i in range(b.y.shape[0]):
        b.y[i] = o.y[i]
    c[C_MESH_READY] = 0.0  # the kept mesh state is the old model's
    c[C_TIME], c[C_T_GRID], c[C_T_ANCHOR] = oc[C_TIME], oc[C_T_GRID], oc[C_T_ANCHOR]
    c[C_H], c[C_GRID_FREQ], c[C_INPUT_TIME] = oc[C_H], oc[C_GRID_FREQ], oc[C_INPUT_TIME]
    c[C_OMEGA] = 0.0 if c[C_ROLLING] != 0.0 else c[C_GRID_FREQ]
    for k in range(len(C_INPUTS)):
        c[C_INPUTS[k]] = oc[C_INPUTS[k]]
    cosim_feedthrough(reals, ints)
    cosim_outputs(reals, ints, o.y_out.copy(), 0.0 if c[C_ROLLING] != 0.0 else c[C_MESH_FREQ])
    for i in range(b.cyc.shape[0]):
        b.cyc[i] = o.cyc[i]


#: what ``cosim_call`` does: write the model, place the static state, carry another's state
MODEL, STATIC_STATE, CARRY = 0, 1, 2


@register_jitable
def cosim_call(v, reals, ints, old_reals, old_ints, what):
    """``cosim_setup`` (MODEL), ``cosim_static_state`` (STATIC_STATE) or ``cosim_carry_state``
    from the old arenas (CARRY), as (status, output torque or residual): one compiled entry point
    for Python, since each entry point compiles the whole set-up again."""
    if what == MODEL:
        return cosim_setup(v, reals, ints)
    if what == STATIC_STATE:
        return cosim_static_state(v, reals, ints)
    cosim_carry_state(reals, ints, old_reals, old_ints)
    return SETUP_OK, 0.0


#: the set-up as Python calls it (compiled when numba is on)
compiled_arena_lengths = setup_entry(arena_lengths)
compiled_cosim_call = setup_entry(cosim_call)
