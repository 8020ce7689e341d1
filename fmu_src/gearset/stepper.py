"""The co-simulation step: one communication step of a bound gear set in one compiled call.

Everything a co-simulated instance keeps lives in two arrays bound once (``bind``): a float64
arena (control scalars, state, outputs, mesh-cycle statistics, the kernel data and all scratch)
and an int64 arena (sizes and the mesh matrix's coordinate indices), laid out as gearset.arena
declares (its tables generate the index constants and the views used here, and the C header).
A doStep passes only those two arrays and two floats, so the compiled call unboxes two arrays
and allocates nothing. The internal step grid is anchored in time and does not depend on the
communication step: a communication point between grid points is reached by a partial step
that is not committed, so the committed trajectory is the same for any communication step size
(bit for bit at grid points, with constant inputs).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .arena import BUF_MESH as BUF_MESH  # the layout's names, re-exported for the step's users
from .arena import (
    C_INPUTS,
    CONTROL_INDEX,
    FLANGE_INDEX,
    HEADER_INDEX,
    float_starts,
    float_views,
    int_starts,
    int_views,
)
from .arena import I_HEADER as I_HEADER
from .arena import N_CONTROL as N_CONTROL
from .arena import SEGMENTS as SEGMENTS
from .arena import segment_sizes as segment_sizes
from .arena import segment_starts as segment_starts
from .cycles import CG_COUNT, CG_END_TIME, CG_INDEX, cycle_advance, cycle_index, cycle_reset_into
from .element import contact_flank
from .integrator import Drive, Workspace, drive_rhs, mesh_state, rk4_step, support_torque
from .jit import borrowed, register_jitable
from .layout import (
    D_DOF,
    D_MESH,
    DOF_TM,
    MESH_HARMONICS,
    MESH_HB,
    STATUS_NONFINITE,
    STATUS_OK,
    KernelData,
    phase_basis,
    phase_rate,
    static_te,
)

#: the communication point is not the instance's time (see TIME_TOLERANCE)
STATUS_TIME = 2
#: an input or the communication step is not acceptable (non-finite, step <= 0, w < 0)
STATUS_BAD_INPUT = 3

#: A communication point this close to the instance's time (relative to the larger of the time
#: and the step) is that time: masters accumulate t += h with rounding.
TIME_TOLERANCE = 1e-9
#: A grid point closer to a communication point than GRID_SNAP of a step, or TIME_SNAP of the
#: time (a few rounding units), counts as on it: after a long run t / h reaches 1e7, so even a
#: master that computes t = t0 + k h exactly misses the grid by more than 1e-9 of a step, and a
#: grid point left uncommitted would end a mesh cycle one step late.
GRID_SNAP = 1e-9
TIME_SNAP = 2e-15

# The arenas' layout is declared in gearset.arena; the index constants are its, by name.
# control scalars (float arena, first entries): clock and grid, inputs (SI), constants
_C = CONTROL_INDEX
C_TIME, C_T_GRID, C_T_ANCHOR, C_H = _C["C_TIME"], _C["C_T_GRID"], _C["C_T_ANCHOR"], _C["C_H"]
C_GRID_FREQ, C_INPUT_TIME, C_OMEGA = _C["C_GRID_FREQ"], _C["C_INPUT_TIME"], _C["C_OMEGA"]
C_BAD_STEP, C_MESH_FREQ, C_TAU_IN = _C["C_BAD_STEP"], _C["C_MESH_FREQ"], _C["C_TAU_IN"]
C_TAU_OUT, C_PHI_IN, C_W_IN = _C["C_TAU_OUT"], _C["C_PHI_IN"], _C["C_W_IN"]
C_PHI_OUT, C_W_OUT, C_H_NATURAL = _C["C_PHI_OUT"], _C["C_W_OUT"], _C["C_H_NATURAL"]
C_STEPS_PER_MESH_PERIOD, C_ROLLING = _C["C_STEPS_PER_MESH_PERIOD"], _C["C_ROLLING"]
C_MAX_MESH_FREQ, C_LENGTH_SCALE, C_ZERO = _C["C_MAX_MESH_FREQ"], _C["C_LENGTH_SCALE"], _C["C_ZERO"]
#: 1.0: the mesh-cycle statistics are kept; 0.0: not computed (cyc keeps its values)
C_CYCLE_STATISTICS = _C["C_CYCLE_STATISTICS"]
#: 1.0: the outputs were taken at the committed grid point with the grid's mesh frequency, so the
#: workspace's harmonic basis and mesh state (copied from the outputs') are the next step's
#: first stage's; anything that moves the state, the phase basis or the mesh frequency clears it.
#: MESH_AND_K1: and the outputs' derivative is that first stage (no flange is motion-driven, so
#: the stage's base angles are the outputs'); setting an input lowers it to 1.0
C_MESH_READY = _C["C_MESH_READY"]
MESH_AND_K1 = 2.0
#: per flange (input, output): coordinate (-1: none), motion mode (1.0) or torque (0.0), shaft
#: stiffness N m/rad and damping N m s/rad
C_FLANGES = _C["C_FLANGES"]
F_COORD, F_MOTION = FLANGE_INDEX["F_COORD"], FLANGE_INDEX["F_MOTION"]
F_STIFFNESS, F_DAMPING = FLANGE_INDEX["F_STIFFNESS"], FLANGE_INDEX["F_DAMPING"]
#: entries of one flange's block
FLANGE_BLOCK = len(FLANGE_INDEX)

# int arena header: sizes (n dof, meshes, G width, mesh columns, dof columns, harmonics)
I_N, I_M, I_GW = HEADER_INDEX["I_N"], HEADER_INDEX["I_M"], HEADER_INDEX["I_GW"]
I_MC, I_DC, I_NH = HEADER_INDEX["I_MC"], HEADER_INDEX["I_DC"], HEADER_INDEX["I_NH"]


class Bound(NamedTuple):
    """Views of the arenas (see ``views``; BOUND_SEGMENTS names the segment of each)."""

    ctrl: np.ndarray
    y: np.ndarray  # committed grid state
    qb0: np.ndarray  # base angle at the step's start (motion flanges)
    vb: np.ndarray  # base speed (motion flanges)
    buf: np.ndarray  # outputs at the communication point
    cyc: np.ndarray  # mesh-cycle statistics (gearset.cycles): accumulators, last cycle, globals
    acc: np.ndarray  # the pieces of cyc
    out: np.ndarray
    glob: np.ndarray
    d: tuple  # KernelData as a plain tuple
    w: Workspace
    wo: Workspace  # writes the outputs' deflection, rate, stiffness and force into buf
    k1: np.ndarray
    k2: np.ndarray
    k3: np.ndarray
    k4: np.ndarray
    tmp: np.ndarray
    x: np.ndarray
    cycle_scratch: np.ndarray
    yc: np.ndarray  # the committed state before the step (restored on a non-finite state)
    cc: np.ndarray  # the statistics before the step (likewise)
    qb: np.ndarray
    yo: np.ndarray
    deriv: np.ndarray
    y_out: np.ndarray  # the outputs' state and its derivative (the start of buf)
    y_out_deriv: np.ndarray
    delta_bar: np.ndarray  # the outputs' blocks of buf besides wo's
    te: np.ndarray
    contact: np.ndarray
    shaft: np.ndarray  # the two shaft torques


#: the arena segment (gearset.arena; "ints." for the int arena) each view of a Bound is; the
#: kernel data by its index in the tuple, a Workspace's arrays by "w." / "wo." and their field
BOUND_SEGMENTS = {
    "ctrl": "control",
    "y": "y",
    "qb0": "base.qb0",
    "vb": "base.vb",
    "buf": "buf",
    "cyc": "cyc",
    "acc": "cyc.acc",
    "out": "cyc.out",
    "glob": "cyc.glob",
    "d.0": "minv",
    "d.1": "ints.g_idx",
    "d.2": "g_val",
    "d.3": "mesh",
    "d.4": "dof",
    "w.cos_b": "scratch.cos_b",
    "w.sin_b": "scratch.sin_b",
    "w.delta": "scratch.w_delta",
    "w.ddelta": "scratch.w_ddelta",
    "w.k": "scratch.w_k",
    "w.force": "scratch.w_force",
    "w.gen": "scratch.gen",
    "wo.cos_b": "scratch.cos_b",
    "wo.sin_b": "scratch.sin_b",
    "wo.delta": "buf.delta",
    "wo.ddelta": "buf.delta_rate",
    "wo.k": "buf.stiffness",
    "wo.force": "buf.force",
    "wo.gen": "scratch.gen",
    **{name: f"scratch.{name}" for name in ("k1", "k2", "k3", "k4", "tmp", "x", "cycle_scratch")},
    **{name: f"scratch.{name}" for name in ("yc", "cc", "qb", "yo", "deriv")},
    "y_out": "buf.y_out",
    "y_out_deriv": "buf.deriv",
    "delta_bar": "buf.delta_bar",
    "te": "buf.te",
    "contact": "buf.contact",
    "shaft": "buf.shaft_torque",
}


@register_jitable
def views(reals: np.ndarray, ints: np.ndarray) -> Bound:
    """The arenas' pieces as arrays (views: no copy, owning no reference: see jit.borrowed), each
    a segment of gearset.arena's tables (BOUND_SEGMENTS)."""
    reals, ints = borrowed(reals), borrowed(ints)
    v = float_views(reals, ints)
    d = (v.minv, int_views(ints).g_idx, v.g_val, v.mesh, v.dof)
    w = Workspace(v.scratch_cos_b, v.scratch_sin_b, v.scratch_w_delta, v.scratch_w_ddelta, v.scratch_w_k,
                  v.scratch_w_force, v.scratch_gen)  # fmt: skip
    wo = Workspace(v.scratch_cos_b, v.scratch_sin_b, v.buf_delta, v.buf_delta_rate, v.buf_stiffness,
                   v.buf_force, v.scratch_gen)  # fmt: skip
    return Bound(
        v.control,
        v.y,
        v.base_qb0,
        v.base_vb,
        v.buf,
        v.cyc,
        v.cyc_acc,
        v.cyc_out,
        v.cyc_glob,
        d,
        w,
        wo,
        v.scratch_k1,
        v.scratch_k2,
        v.scratch_k3,
        v.scratch_k4,
        v.scratch_tmp,
        v.scratch_x,
        v.scratch_cycle_scratch,
        v.scratch_yc,
        v.scratch_cc,
        v.scratch_qb,
        v.scratch_yo,
        v.scratch_deriv,
        v.buf_y_out,
        v.buf_deriv,
        v.buf_delta_bar,
        v.buf_te,
        v.buf_contact,
        v.buf_shaft_torque,
    )


def named_views(b: Bound) -> dict[str, tuple[str, np.ndarray]]:
    """The views of ``b``: {field: (its segment's path (BOUND_SEGMENTS), view)}, for
    arena.check_layout. Raises ValueError if ``b`` holds an array BOUND_SEGMENTS does not name."""
    out, unnamed = {}, []
    for field, value in zip(b._fields, b):
        items = {field: value}
        if isinstance(value, tuple):
            names = value._fields if hasattr(value, "_fields") else range(len(value))
            items = {f"{field}.{k}": part for k, part in zip(names, value)}
        for key, view in items.items():
            if key in BOUND_SEGMENTS:
                out[key] = (BOUND_SEGMENTS[key], view)
            else:
                unnamed.append(key)
    if unnamed:
        raise ValueError(f"views not in BOUND_SEGMENTS: {unnamed}")
    return out


def bind(data: KernelData) -> tuple[np.ndarray, np.ndarray]:
    """(float arena, int arena) holding a copy of ``data`` and zeroed state, outputs, scratch."""
    minv, g_idx, g_val, mesh, dof = data
    n, m, gw = minv.shape[0], g_idx.shape[0], g_idx.shape[1]
    mc, dc = mesh.shape[1], dof.shape[1]
    nh = (mc - MESH_HARMONICS) // 4
    dims = (n, m, gw, mc, dc, nh)
    ints = np.zeros(int_starts(*dims).end, dtype=np.int64)
    ints[[I_N, I_M, I_GW, I_MC, I_DC, I_NH]] = dims
    int_views(ints).g_idx[...] = g_idx
    reals = np.zeros(float_starts(*dims).end)
    v = float_views(reals, ints)
    for view, array in zip((v.minv, v.g_val, v.mesh, v.dof), (minv, g_val, mesh, dof)):
        view[...] = np.asarray(array, dtype=np.float64)
    return reals, ints


@register_jitable
def buf_offsets(ny: int, m: int) -> tuple:
    """(start of the per-mesh blocks, start of the shaft torques) in the output buffer."""
    o = float_starts((ny - 1) // 2, m, 0, 0, 0, 0)  # the buffer's layout needs n and m only
    return o.buf_delta - o.buf, o.buf_shaft_torque - o.buf


@register_jitable
def flange_torque(ctrl: np.ndarray, flange: int, y: np.ndarray, n: int, t: float) -> float:
    """The torque (N m) the flange's shaft passes into the gear set at time ``t`` with state
    ``y``: the torque input itself, or the shaft's spring and damper from the driven base
    (angle extrapolated from when the inputs were set) to the member."""
    f = C_FLANGES + FLANGE_BLOCK * flange
    i = int(ctrl[f + F_COORD])
    if i < 0:
        return 0.0
    if ctrl[f + F_MOTION] == 0.0:
        return ctrl[C_TAU_IN] if flange == 0 else ctrl[C_TAU_OUT]
    phi, w = (ctrl[C_PHI_IN], ctrl[C_W_IN]) if flange == 0 else (ctrl[C_PHI_OUT], ctrl[C_W_OUT])
    return support_torque(
        ctrl[f + F_STIFFNESS], ctrl[f + F_DAMPING], y[i], y[n + i], phi, w, t - ctrl[C_INPUT_TIME]
    )


@register_jitable
def _feedthrough(ctrl: np.ndarray, y_out: np.ndarray, shaft: np.ndarray, n: int) -> None:
    """The outputs that follow the inputs directly (the shaft torques), at the current time
    (from the outputs' state ``y_out`` into ``shaft``)."""
    for flange in range(2):
        shaft[flange] = flange_torque(ctrl, flange, y_out, n, ctrl[C_TIME])


@register_jitable
def _write_outputs(
    reals: np.ndarray,
    ints: np.ndarray,
    n: int,
    t: float,
    y: np.ndarray,
    omega: float,
    qb: np.ndarray,
    t_base: float,
) -> None:
    """Outputs at state ``y`` and time ``t`` into the buffer (base angle ``qb`` at ``t_base``).
    The helpers that are not inlined take the arenas, not their views: a call passes every
    array of its arguments field by field."""
    b = views(reals, ints)
    ny = 2 * n + 1
    d = b.d
    m = d[D_MESH].shape[0]
    drive_rhs(t, y, Drive(omega, qb, b.vb, t_base), d, b.wo, b.deriv)
    for i in range(ny):
        b.y_out[i] = y[i]
        b.y_out_deriv[i] = b.deriv[i]
    length = b.ctrl[C_LENGTH_SCALE]
    for j in range(m):
        row = d[D_MESH][j]
        delta = b.wo.delta[j]
        b.delta_bar[j] = delta / length
        b.te[j] = static_te(row, b.wo.cos_b, b.wo.sin_b)
        b.contact[j] = contact_flank(delta, row[MESH_HB])
    _feedthrough(b.ctrl, b.y_out, b.shaft, n)


@register_jitable
def _torques_to_kernel(b: Bound) -> None:
    """Torque inputs of torque-driven flanges into the kernel's torque column (when an input is
    set: the step itself writes nothing into the kernel data, which keeps it fast)."""
    c = b.ctrl
    for flange in range(2):
        f = C_FLANGES + FLANGE_BLOCK * flange
        i = int(c[f + F_COORD])
        if i >= 0 and c[f + F_MOTION] == 0.0:
            b.d[D_DOF][i, DOF_TM] = c[C_TAU_IN] if flange == 0 else c[C_TAU_OUT]


@register_jitable
def _bases_to_kernel(b: Bound, t_start: float) -> None:
    """Base angle (at ``t_start``) and speed of motion-driven flanges."""
    c = b.ctrl
    for flange in range(2):
        f = C_FLANGES + FLANGE_BLOCK * flange
        i = int(c[f + F_COORD])
        if i >= 0 and c[f + F_MOTION] != 0.0:
            phi, w = (c[C_PHI_IN], c[C_W_IN]) if flange == 0 else (c[C_PHI_OUT], c[C_W_OUT])
            b.qb0[i] = phi + w * (t_start - c[C_INPUT_TIME])
            b.vb[i] = w


@register_jitable
def grid_step(c: np.ndarray) -> float:
    """Internal step: the mesh period (prescribed mode: divided exactly) and the highest
    natural period bound it."""
    h_nat = c[C_H_NATURAL]
    spm = c[C_STEPS_PER_MESH_PERIOD]
    if c[C_ROLLING] != 0.0:
        w = c[C_MAX_MESH_FREQ]
        return min(h_nat, 2 * math.pi / (spm * w)) if w > 0 else h_nat
    if c[C_MESH_FREQ] <= 0:
        return h_nat
    period = 2 * math.pi / c[C_MESH_FREQ]
    return period / max(spm, math.ceil(period / h_nat - 1e-12))


@register_jitable
def _copy(dst: np.ndarray, src: np.ndarray) -> None:
    """dst[:] = src as a plain loop (which compiles to a block copy; numba's generic slice
    assignment costs several times that)."""
    for i in range(src.shape[0]):
        dst[i] = src[i]


@register_jitable
def _roll_back(y: np.ndarray, yc: np.ndarray, cyc: np.ndarray, cc: np.ndarray, cycles: bool) -> None:
    """The committed point and statistics (if kept) as they were before the step. It takes the
    four arrays, not the Bound: the arrays a call passes stay live through the step's loop."""
    _copy(y, yc)
    if cycles:
        _copy(cyc, cc)


@register_jitable
def _keep_mesh_state(reals: np.ndarray, ints: np.ndarray) -> None:
    """The outputs' mesh state (at the committed grid point) into the workspace: the next
    step's first stage (see C_MESH_READY). The harmonic basis is shared already."""
    b = views(reals, ints)
    w, wo = b.w, b.wo
    for j in range(w.delta.shape[0]):
        w.delta[j], w.ddelta[j], w.k[j], w.force[j] = wo.delta[j], wo.ddelta[j], wo.k[j], wo.force[j]
    b.ctrl[C_MESH_READY] = 1.0
    c = b.ctrl
    if c[C_FLANGES + F_MOTION] == 0.0 and c[C_FLANGES + FLANGE_BLOCK + F_MOTION] == 0.0:
        _copy(b.k1, b.deriv)
        c[C_MESH_READY] = MESH_AND_K1


@register_jitable
def _advance(
    reals: np.ndarray,
    ints: np.ndarray,
    t0: float,
    dt: float,
    n_steps: int,
    remainder: float,
    omega: float,
    t_out: float,
) -> tuple:
    """``n_steps`` committed grid steps on y, then an uncommitted partial step of ``remainder``
    s, the mesh-cycle statistics over every committed grid point, and the outputs at the
    communication point ``t_out`` (the instance's time from now on). All or nothing: on a
    non-finite state nothing is written (y, cyc and buf keep their values) and
    (STATUS_NONFINITE, bad step) is returned."""
    b = views(reals, ints)
    d = b.d
    n = d[0].shape[0]
    y, w, qb0, vb = b.y, b.w, b.qb0, b.vb
    acc, out, glob, scratch = b.acc, b.out, b.glob, b.cycle_scratch
    k1, k2, k3, k4, tmp, x = b.k1, b.k2, b.k3, b.k4, b.tmp, b.x
    cycles = b.ctrl[C_CYCLE_STATISTICS] != 0.0
    ready = b.ctrl[C_MESH_READY]
    b.ctrl[C_MESH_READY] = 0.0
    _copy(b.yc, y)
    if cycles:
        _copy(b.cc, b.cyc)
    drive = Drive(omega, qb0, vb, t0)
    for step in range(n_steps):
        phi = y[2 * n]
        start_ready, k1_ready = ready != 0.0 and step == 0, ready == MESH_AND_K1 and step == 0
        if not rk4_step(y, t0 + step * dt, dt, drive, d, w, k1, k2, k3, k4, tmp, x, start_ready, k1_ready):
            _roll_back(y, b.yc, b.cyc, b.cc, cycles)
            return STATUS_NONFINITE, step + 1
        if cycles and step > 0:  # the deflections at the step's start: grid point ``step``
            cycle_advance(phi, t0 + step * dt, x, d, acc, glob, out, scratch)
    t_grid = t0 + n_steps * dt
    qb = b.qb
    for i in range(n):
        qb[i] = qb0[i] + vb[i] * (t_grid - t0)
    yo = y
    if remainder > 0.0:
        if cycles and n_steps > 0:
            phase_basis(y[2 * n], w.cos_b, w.sin_b)
            v = y[n : 2 * n]
            rate = phase_rate(v, omega, d)
            mesh_state(y[:n], v, rate, w.cos_b, w.sin_b, d, w.delta, w.ddelta, w.k, w.force)
            cycle_advance(y[2 * n], t_grid, w.delta, d, acc, glob, out, scratch)
        yo = b.yo
        _copy(yo, y)
        if not rk4_step(yo, t_grid, remainder, Drive(omega, qb, vb, t_grid), d, w, k1, k2, k3, k4, tmp, x):
            _roll_back(y, b.yc, b.cyc, b.cc, cycles)
            return STATUS_NONFINITE, n_steps + 1
    b.ctrl[C_TIME] = t_out
    _write_outputs(reals, ints, n, t_grid + remainder, yo, omega, qb, t_grid)
    if remainder == 0.0:
        # on the grid the outputs' mesh state is the grid point's (the same function, same state)
        if cycles and n_steps > 0:
            cycle_advance(y[2 * n], t_grid, b.wo.delta, d, acc, glob, out, scratch)
        _keep_mesh_state(reals, ints)
    return STATUS_OK, n_steps


#: input_problems' bits beyond one per input (bit k: input k of C_INPUTS is not finite)
BAD_MESH_FREQ = 1 << len(C_INPUTS)  # a negative prescribed mesh frequency
BAD_STEP = 2 << len(C_INPUTS)  # a communication step that is not a positive number


@register_jitable
def input_problems(c: np.ndarray, step_size: float) -> int:
    """What keeps the inputs in the control scalars ``c`` and ``step_size`` from a step, as bits
    (0: nothing): bit k, input k of C_INPUTS is not finite; BAD_MESH_FREQ; BAD_STEP."""
    bad = 0
    for k in range(len(C_INPUTS)):
        if not math.isfinite(c[C_INPUTS[k]]):
            bad |= 1 << k
    if math.isfinite(c[C_MESH_FREQ]) and c[C_MESH_FREQ] < 0 and c[C_ROLLING] == 0.0:
        bad |= BAD_MESH_FREQ
    if not (math.isfinite(step_size) and step_size > 0):
        bad |= BAD_STEP
    return bad


@register_jitable
def cosim_input_problems(reals: np.ndarray, ints: np.ndarray, step_size: float) -> int:
    """input_problems of the instance's inputs as set, for a step of ``step_size`` s."""
    return input_problems(borrowed(reals), step_size)


@register_jitable
def cosim_dostep(reals: np.ndarray, ints: np.ndarray, current_time: float, step_size: float) -> int:
    """One communication step from ``current_time`` (the instance's time) by ``step_size`` s:
    the input check, the grid (laid anew when the mesh frequency changed, anchored at the last
    committed point: the mesh phase is a state, so it stays continuous), the steps and the
    outputs. Returns STATUS_OK, or STATUS_TIME / STATUS_BAD_INPUT / STATUS_NONFINITE (then
    nothing changed; the bad step is in the control entry C_BAD_STEP)."""
    reals, ints = borrowed(reals), borrowed(ints)  # passed on to helpers
    b = views(reals, ints)
    c = b.ctrl
    now = c[C_TIME]
    if abs(current_time - now) > TIME_TOLERANCE * max(abs(now), abs(step_size)):
        return STATUS_TIME
    if input_problems(c, step_size) != 0:
        return STATUS_BAD_INPUT
    if c[C_MESH_FREQ] != c[C_GRID_FREQ] or c[C_H] == 0.0:
        c[C_H] = grid_step(c)
        c[C_T_ANCHOR] = c[C_T_GRID]
        c[C_GRID_FREQ] = c[C_MESH_FREQ]
        c[C_OMEGA] = 0.0 if c[C_ROLLING] != 0.0 else c[C_MESH_FREQ]
        c[C_MESH_READY] = 0.0
    target = current_time + step_size
    h, t_anchor, t_now = c[C_H], c[C_T_ANCHOR], c[C_T_GRID]
    k_now = round((t_now - t_anchor) / h)
    snap = max(GRID_SNAP, TIME_SNAP * abs(target) / h)  # in steps
    k_target = max(k_now, math.floor((target - t_anchor) / h + snap))
    t_grid = t_anchor + k_target * h
    remainder = target - t_grid
    remainder = remainder if remainder > snap * h else 0.0
    _bases_to_kernel(b, t_now)
    status, bad_step = _advance(reals, ints, t_now, h, k_target - k_now, remainder, c[C_OMEGA], target)
    if status != STATUS_OK:
        c[C_BAD_STEP] = bad_step
        return status
    c[C_T_GRID] = t_grid
    return STATUS_OK


@register_jitable
def cosim_outputs(reals: np.ndarray, ints: np.ndarray, y: np.ndarray, omega: float) -> None:
    """The outputs at state ``y`` at the instance's time (no step), with the inputs as set."""
    reals, ints = borrowed(reals), borrowed(ints)  # passed on to helpers
    b = views(reals, ints)
    n = b.d[0].shape[0]
    t = b.ctrl[C_TIME]
    b.ctrl[C_MESH_READY] = 0.0  # the basis is ``y``'s from here on, and ``y`` may be any state
    _torques_to_kernel(b)
    _bases_to_kernel(b, t)
    _write_outputs(reals, ints, n, t, y, omega, b.qb0, t)


@register_jitable
def cosim_feedthrough(reals: np.ndarray, ints: np.ndarray) -> None:
    """After an input was set: the torque inputs into the kernel data, and the outputs that
    follow the inputs directly."""
    b = views(reals, ints)
    _torques_to_kernel(b)
    _feedthrough(b.ctrl, b.y_out, b.shaft, b.d[0].shape[0])
    if b.ctrl[C_MESH_READY] == MESH_AND_K1:  # the first stage has the inputs as they were
        b.ctrl[C_MESH_READY] = 1.0


#: cycle.count while the mesh-cycle statistics are off
CYCLE_COUNT_OFF = -1.0


@register_jitable
def cosim_start(reals: np.ndarray, ints: np.ndarray, start_time: float) -> None:
    """Initialisation from the committed state y (the static equilibrium the set-up placed
    there) at ``start_time`` s: the clock, the outputs at y with the inputs as set, and a new
    (first) mesh cycle, none published yet (nor ever with the statistics off)."""
    reals, ints = borrowed(reals), borrowed(ints)  # passed on to helpers
    b = views(reals, ints)
    c = b.ctrl
    c[C_TIME] = c[C_T_GRID] = c[C_T_ANCHOR] = start_time
    c[C_INPUT_TIME] = start_time
    c[C_GRID_FREQ] = math.nan
    n = b.d[0].shape[0]
    cosim_outputs(reals, ints, b.y, 0.0 if c[C_ROLLING] != 0.0 else c[C_MESH_FREQ])
    phi = b.y[2 * n]
    for i in range(b.glob.shape[0]):
        b.glob[i] = 0.0
    b.glob[CG_INDEX] = cycle_index(phi)
    b.glob[CG_END_TIME] = math.nan
    for i in range(b.out.shape[0]):
        b.out[i] = math.nan
    if c[C_CYCLE_STATISTICS] == 0.0:
        b.glob[CG_COUNT] = CYCLE_COUNT_OFF
        return
    cycle_reset_into(phi, start_time, b.wo.delta, b.acc, b.glob, b.cycle_scratch)


@register_jitable
def cosim_set_input(reals: np.ndarray, ints: np.ndarray, k: int, value: float) -> None:
    """Input ``k`` (in the order of C_INPUTS, SI) set to ``value`` now: a motion-driven
    flange's base angle is extrapolated from this moment on."""
    c = borrowed(reals)
    c[C_INPUTS[k]] = value
    c[C_INPUT_TIME] = c[C_TIME]
    cosim_feedthrough(reals, ints)
