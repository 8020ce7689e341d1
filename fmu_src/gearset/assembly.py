"""Assembly of a GearNetwork into the matrices of

    M q'' + G^T [k(phi) f(G q - e(phi)) + c (G q' - e'(phi))] + K_s (q - q_b) + C_s (q' - w_b) = T(phi)

q: rotations (rad) of the members that are not fixed. The rigid-body (kinematic) modes are the
null space of [G; K_s^(1/2)], computed here and handled explicitly by everything downstream.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from . import exact_order
from .checks import Problems
from .harmonics import add_harmonic, packed
from .jit import register_jitable
from .network import GearNetwork, Member
from .setup_numbers import compiled_system_numbers, kinematic_speeds_of, stiffness_matrix_of


@dataclass(frozen=True, eq=False)
class GearSystem:
    """The assembled equations of one validated network (SI units throughout).

    coordinates: member names, one per coordinate of q.
    mass: M, kg m^2.
    mesh_matrix: G (n_mesh x n), m/rad; mesh deflection = G q - e.
    mean_stiffness: k_m per mesh, N/m.
    stiffness_cos / stiffness_sin: k(phi) = k_m + sum_h KC[:,h] cos(h phi) + KS[:,h] sin(h phi), N/m.
    damping: c per mesh (eq. 3b), N s/m.
    contact_damping: per mesh 1.0 where the damping acts in contact only (``contact`` model),
        0.0 where it is viscous everywhere.
    half_backlash: b/2 per mesh, m.
    te_mean, te_cos, te_sin: e(phi), m, like the stiffness.
    torque_mean, torque_cos, torque_sin: T(phi), N m, per coordinate.
    support_stiffness / support_damping: diagonal of K_s (N m/rad) and C_s (N m s/rad).
    rolling_vector: d phi/dq in rolling mode (rad per rad), zero in prescribed mode.
    """

    network: GearNetwork
    coordinates: tuple[str, ...]
    mesh_names: tuple[str, ...]
    mass: np.ndarray
    mesh_matrix: np.ndarray
    mean_stiffness: np.ndarray
    stiffness_cos: np.ndarray
    stiffness_sin: np.ndarray
    damping: np.ndarray
    contact_damping: np.ndarray
    half_backlash: np.ndarray
    te_mean: np.ndarray
    te_cos: np.ndarray
    te_sin: np.ndarray
    torque_mean: np.ndarray
    torque_cos: np.ndarray
    torque_sin: np.ndarray
    support_stiffness: np.ndarray
    support_damping: np.ndarray
    rolling_vector: np.ndarray
    reference_teeth: int

    @property
    def n_dof(self) -> int:
        return len(self.coordinates)

    @property
    def n_mesh(self) -> int:
        return len(self.mesh_names)

    @property
    def n_harmonics(self) -> int:
        return self.stiffness_cos.shape[1]

    @cached_property
    def mass_inverse(self) -> np.ndarray:
        return exact_order.inv(self.mass)

    def numbers(self, statics: bool = False) -> tuple:
        """gearset.setup_numbers.system_numbers of this system: (rigid-body modes, elastic
        basis, the elastic eigenproblem's w^2 and vectors, static rotations, the statics'
        residual)."""
        return compiled_system_numbers(
            self.mass, self.mesh_matrix, self.mean_stiffness, self.damping, self.half_backlash,
            self.contact_damping, self.te_mean, self.torque_mean, self.support_stiffness, statics,
        )  # fmt: skip

    @cached_property
    def _bases(self) -> tuple:
        return self.numbers()

    @cached_property
    def rigid_modes(self) -> np.ndarray:
        """Orthonormal basis (n x r) of the rigid-body modes: null space of [G; sqrt(K_s)]."""
        return self._bases[0]

    @cached_property
    def kinematic_modes(self) -> np.ndarray:
        """Orthonormal basis of the gear meshes' kinematic modes (null space of G), whether or
        not supports or shafts tie members to the ground."""
        return exact_order.null_space(self.mesh_matrix)

    @cached_property
    def elastic_basis(self) -> np.ndarray:
        """Orthonormal basis (n x (n - r)) of the elastic subspace: the M-orthogonal complement
        of the rigid-body modes, so elastic and rigid-body motion decouple exactly."""
        return self._bases[1]

    @property
    def highest_natural_frequency(self) -> float:
        """Largest natural frequency of the linearised system, rad/s."""
        return float(math.sqrt(max(float(self._bases[2].max()), 0.0)))

    @property
    def elastic_eigenproblem(self) -> tuple[np.ndarray, np.ndarray]:
        """(w^2, mode vectors in the elastic coordinates) of K phi = w^2 M phi on the elastic
        subspace (gearset.setup_numbers.elastic_eigenproblem_of)."""
        return self._bases[2].copy(), self._bases[3].copy()

    def mean_stiffness_matrix(self) -> np.ndarray:
        """K = G^T diag(k_m) G + K_s, N m/rad (gearset.setup_numbers' formula, which the step
        bound and the statics use)."""
        return self._mean_stiffness_matrix.copy()

    @cached_property
    def _mean_stiffness_matrix(self) -> np.ndarray:
        return stiffness_matrix_of(self.mesh_matrix, self.mean_stiffness, self.support_stiffness)

    def damping_matrix(self) -> np.ndarray:
        """C = G^T diag(c) G + C_s, N m s/rad."""
        g = self.mesh_matrix
        return exact_order.matmul(g.T, self.damping[:, None] * g) + np.diag(self.support_damping)

    def index(self, member: str) -> int:
        return self.coordinates.index(member)

    def mesh_index(self, mesh: str) -> int:
        return self.mesh_names.index(mesh)


def assemble(network: GearNetwork, require_equilibrium: bool = True) -> GearSystem:
    """Validate ``network`` and assemble its equations of motion (``assemble_arrays``).

    require_equilibrium: reject mean torques that would accelerate a rigid-body mode (a steady
        state then does not exist). Transient studies (run-ups) turn it off.
    """
    network.validate()
    members, meshes = network.members, network.meshes
    index = {m.name: i for i, m in enumerate(members)}
    fixed = np.array([m.name in network.fixed for m in members], dtype=np.int64)
    member_values = (
        np.array([m.inertia for m in members], dtype=np.float64),
        np.array([m.base_radius for m in members], dtype=np.float64),
        np.array([m.teeth for m in members], dtype=np.int64),
        np.array([-1 if m.carrier is None else index[m.carrier] for m in members], dtype=np.int64),
        np.array([m.orbit_inertia for m in members], dtype=np.float64),
        np.array([m.support_stiffness for m in members], dtype=np.float64),
        np.array([m.support_damping for m in members], dtype=np.float64),
    )
    mesh_values = (
        np.array([index[m.gear] for m in meshes], dtype=np.int64),
        np.array([index[m.mate] for m in meshes], dtype=np.int64),
        np.array([m.internal for m in meshes], dtype=np.int64),
        np.array([m.stiffness for m in meshes], dtype=np.float64),
        np.array([m.backlash for m in meshes], dtype=np.float64),
        np.array([m.te_mean for m in meshes], dtype=np.float64),
        np.array([m.damping_ratio for m in meshes], dtype=np.float64),
        np.array([m.phase for m in meshes], dtype=np.float64),
        np.array([m.damping_model == "contact" for m in meshes], dtype=np.int64),
    )
    torques = network.torques
    torque_values = (
        np.array([index[t.member] for t in torques], dtype=np.int64),
        np.array([t.mean for t in torques], dtype=np.float64),
    )
    arrays = _assemble_arrays(
        *member_values,
        fixed,
        *mesh_values,
        *packed(tuple(m.stiffness_harmonics for m in meshes)),
        *packed(tuple(m.te_harmonics for m in meshes)),
        *torque_values,
        *packed(tuple(t.harmonics for t in torques)),
        1,
        network.excitation == "rolling",
        meshes.index(network.reference),
        network.fixed_member_damping == "rigid",
    )
    names = SYSTEM_ARRAYS
    values = dict(zip(names, arrays))
    coordinates = tuple(m.name for m in members if m.name not in network.fixed)
    system = GearSystem(
        network=network,
        coordinates=coordinates,
        mesh_names=tuple(m.name for m in meshes),
        reference_teeth=network.member(network.reference.gear).teeth,
        **{k: v for k, v in values.items() if k != "column"},
    )
    _check_rolling(network, network.member(network.reference.gear), system)
    if require_equilibrium:
        check_equilibrium(system)
    return system


#: what ``assemble_arrays`` returns, in order (GearSystem's fields, and each member's column)
SYSTEM_ARRAYS = (
    "mass", "mesh_matrix", "mean_stiffness", "stiffness_cos", "stiffness_sin", "damping",
    "contact_damping", "half_backlash", "te_mean", "te_cos", "te_sin", "torque_mean",
    "torque_cos", "torque_sin", "support_stiffness", "support_damping", "rolling_vector", "column",
)  # fmt: skip


@register_jitable
def _rotation_row(row, gear, frame, carrier, column, scale):
    """Add ``scale`` d rho / d q of member ``gear`` in the mesh frame ``frame`` (a carrier's
    member index, or -1 for ground) to ``row``."""
    if column[gear] >= 0:
        row[column[gear]] += scale
    if carrier[gear] < 0 and frame >= 0 and column[frame] >= 0:
        row[column[frame]] -= scale


@register_jitable
def assemble_arrays(
    inertia, base_radius, teeth, carrier, orbit_inertia, support_stiffness, support_damping, fixed,
    gear, mate, internal, stiffness, backlash, te_mean, damping_ratio, phase, contact,
    k_orders, k_amplitudes, k_phases, e_orders, e_amplitudes, e_phases,
    torque_member, torque_mean, t_orders, t_amplitudes, t_phases,
    min_harmonics, rolling, reference, rigid_fixed,
):  # fmt: skip
    """The equations of motion of a network given as arrays (``assemble`` packs a GearNetwork):
    per member its inertia, base radius, teeth, carrier (member index, -1 for a central member),
    orbit inertia, support stiffness and damping and whether it is fixed; per mesh its gear and
    mate (member indices), internal flag, k_m, b, e_m, xi, phase offset and contact-damping flag;
    the stiffness, TE and torque harmonics as (orders, amplitudes, phases) rows padded with
    order 0; per external torque its member and mean. At least ``min_harmonics`` harmonics are
    kept (padding with zero coefficients adds exact zeros). ``rolling``: the mesh phase follows
    the reference mesh's gear; ``rigid_fixed``: fixed members count as infinitely heavy in the
    mesh damping (eq. 3b). Returns the arrays of SYSTEM_ARRAYS, in order."""
    n_members, n_mesh = inertia.shape[0], gear.shape[0]
    column = np.full(n_members, -1, dtype=np.int64)
    n = 0
    for i in range(n_members):
        if fixed[i] == 0:
            column[i] = n
            n += 1
    mass = np.zeros((n, n))
    for i in range(n_members):  # 1/2 I_p (w_c + w_p)^2 + 1/2 m R^2 w_c^2 for a planet
        at, c = column[i], carrier[i]
        if c < 0:
            if at >= 0:
                mass[at, at] += inertia[i]
            continue
        if at >= 0:
            mass[at, at] += inertia[i]
        if column[c] >= 0:
            mass[column[c], column[c]] += inertia[i] + orbit_inertia[i]
            if at >= 0:
                mass[at, column[c]] += inertia[i]
                mass[column[c], at] += inertia[i]
    g = np.zeros((n_mesh, n))
    for k in range(n_mesh):  # eq. 2: d delta / d q, m/rad
        frame = carrier[gear[k]] if carrier[gear[k]] >= 0 else carrier[mate[k]]
        first, second = np.zeros(n), np.zeros(n)
        _rotation_row(first, gear[k], frame, carrier, column, 1.0)
        _rotation_row(second, mate[k], frame, carrier, column, 1.0)
        sign = -1.0 if internal[k] else 1.0
        for j in range(n):
            g[k, j] = base_radius[gear[k]] * first[j] + sign * base_radius[mate[k]] * second[j]
    n_h = min_harmonics
    for orders in (k_orders, e_orders, t_orders):
        for i in range(orders.shape[0]):
            for j in range(orders.shape[1]):
                n_h = max(n_h, orders[i, j])
    kc, ks, ec, es = (
        np.zeros((n_mesh, n_h)),
        np.zeros((n_mesh, n_h)),
        np.zeros((n_mesh, n_h)),
        np.zeros((n_mesh, n_h)),
    )
    damping, contact_damping, half_backlash = np.zeros(n_mesh), np.zeros(n_mesh), np.zeros(n_mesh)
    for k in range(n_mesh):
        for j in range(k_orders.shape[1]):
            if k_orders[k, j] > 0:
                add_harmonic(
                    kc[k], ks[k], k_orders[k, j], k_amplitudes[k, j], k_phases[k, j], phase[k], stiffness[k]
                )
        for j in range(e_orders.shape[1]):
            if e_orders[k, j] > 0:
                add_harmonic(ec[k], es[k], e_orders[k, j], e_amplitudes[k, j], e_phases[k, j], phase[k], 1.0)
        damping[k] = mesh_damping_value(
            stiffness[k], damping_ratio[k], gear[k], mate[k], inertia, base_radius, fixed, rigid_fixed
        )
        contact_damping[k] = 1.0 if contact[k] else 0.0
        half_backlash[k] = 0.5 * backlash[k]
    tm, tc, ts = np.zeros(n), np.zeros((n, n_h)), np.zeros((n, n_h))
    for t in range(torque_member.shape[0]):
        i = column[torque_member[t]]
        tm[i] += torque_mean[t]
        c, s = np.zeros(n_h), np.zeros(n_h)
        for j in range(t_orders.shape[1]):
            if t_orders[t, j] > 0:
                add_harmonic(c, s, t_orders[t, j], t_amplitudes[t, j], t_phases[t, j], 0.0, 1.0)
        for h in range(n_h):
            tc[i, h] += c[h]
            ts[i, h] += s[h]
    sk, sc = np.zeros(n), np.zeros(n)
    for i in range(n_members):
        if column[i] >= 0:
            sk[column[i]], sc[column[i]] = support_stiffness[i], support_damping[i]
    rolling_vector = np.zeros(n)
    if rolling:
        ref_gear = gear[reference]
        frame = carrier[ref_gear] if carrier[ref_gear] >= 0 else carrier[mate[reference]]
        _rotation_row(rolling_vector, ref_gear, frame, carrier, column, 1.0)
        for j in range(n):
            rolling_vector[j] = teeth[ref_gear] * rolling_vector[j]
    return (
        mass, g, stiffness.copy(), kc, ks, damping, contact_damping, half_backlash, te_mean.copy(), ec, es,
        tm, tc, ts, sk, sc, rolling_vector, column,
    )  # fmt: skip


@register_jitable
def mesh_damping_value(stiffness, damping_ratio, gear, mate, inertia, base_radius, fixed, rigid_fixed):
    """Eq. 3b: c = 2 xi sqrt(k_m / (1/M_i + 1/M_j)) with M = I / r_b^2, N s/m.

    The paper applies it with each gear's own inertia, a fixed ring included, as if it were
    free. With ``rigid_fixed`` a fixed member has 1/M = 0: c is then the critical damping of the
    free gear on ground. For the reference set's r-b meshes the rigid ring gives 18.9 % more
    damping."""
    inv = 0.0
    for i in (gear, mate):
        if not (rigid_fixed and fixed[i]):
            inv += base_radius[i] * base_radius[i] / inertia[i]
    if inv == 0.0:  # both members held: the mesh cannot move, its damping does nothing
        return 0.0
    return 2.0 * damping_ratio * math.sqrt(stiffness / inv)


#: interpreted: a few loops over the members and meshes, cheaper than a compile
_assemble_arrays = assemble_arrays


def _check_rolling(network: GearNetwork, ref_gear: Member, system: GearSystem) -> None:
    if network.excitation != "rolling":
        return
    p = Problems()
    if ref_gear.teeth < 1:
        p.add(f"rolling excitation: reference gear {ref_gear.name!r} has teeth = {ref_gear.teeth}")
    elif not np.any(system.rolling_vector):
        p.add(
            f"rolling excitation: reference gear {ref_gear.name!r} cannot turn relative to its "
            "mesh frame (both are fixed)"
        )
    p.raise_if_any(f"gear network {network.name!r}")


def check_equilibrium(system: GearSystem) -> None:
    """Mean torques must do no work on any rigid-body mode, or no steady state exists.

    The error states the torque on the output member that equilibrium requires.
    """
    rigid = system.rigid_modes
    if rigid.shape[1] == 0:
        return
    imbalance = rigid.T @ system.torque_mean
    scale = max(1.0, float(np.abs(system.torque_mean).max()))
    if np.all(np.abs(imbalance) <= 1e-9 * scale):
        return
    net = system.network
    p = Problems()
    out = net.output_member
    if out is not None and out in system.coordinates and rigid.shape[1] == 1:
        i = system.index(out)
        v = rigid[:, 0]
        others = system.torque_mean @ v - system.torque_mean[i] * v[i]
        if abs(v[i]) > 1e-12:
            need = -others / v[i]
            p.add(
                f"torque on {out!r} = {system.torque_mean[i]:.6g} N m violates static equilibrium: "
                f"the kinematics require {need:.6g} N m for the other torques given"
            )
    if not p.items:
        given = ", ".join(f"{c} = {t:.6g} N m" for c, t in zip(system.coordinates, system.torque_mean) if t)
        p.add(
            f"mean torques ({given or 'none'}) are not in equilibrium over the {rigid.shape[1]} "
            f"rigid-body mode(s); residual power per unit speed {np.abs(imbalance).max():.6g} N m"
        )
    p.raise_if_any(f"load case of {net.name!r}")


def kinematic_speeds(system: GearSystem, reference: str, speed: float = 1.0) -> dict[str, float]:
    """Speeds of every coordinate in the single rigid-body mode, scaled so ``reference`` turns
    at ``speed``. Planet speeds are relative to their carrier. Needs exactly one rigid mode."""
    rigid = system.rigid_modes
    if rigid.shape[1] != 1:
        raise ValueError(
            f"kinematic speeds need exactly one rigid-body mode, the system has {rigid.shape[1]}"
        )
    i = system.index(reference)
    if abs(rigid[i, 0]) < 1e-12:
        raise ValueError(f"{reference!r} does not move in the rigid-body mode")
    return dict(zip(system.coordinates, kinematic_speeds_of(rigid, i, float(speed)).tolist()))


def equilibrium_output_torque(
    network: GearNetwork, input_member: str, output_member: str, input_torque: float
) -> float:
    """The output torque (N m) that balances ``input_torque`` over the single rigid-body mode:
    T_in w_in + T_out w_out = 0 (power balance; other central members carry no torque)."""
    import dataclasses

    bare = dataclasses.replace(network, torques=())
    system = assemble(bare, require_equilibrium=False)
    speeds = kinematic_speeds(system, input_member)
    w_out = speeds[output_member]
    if abs(w_out) < 1e-12:
        raise ValueError(f"{output_member!r} does not turn when {input_member!r} does")
    return -input_torque * speeds[input_member] / w_out
