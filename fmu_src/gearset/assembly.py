"""Assembly of a GearNetwork into the matrices of

    M q'' + G^T [k(phi) f(G q - e(phi)) + c (G q' - e'(phi))] + K_s (q - q_b) + C_s (q' - w_b) = T(phi)

q: rotations (rad) of the members that are not fixed. The rigid-body (kinematic) modes are the
null space of [G; K_s^(1/2)], computed here and handled explicitly by everything downstream.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from . import exact_order
from .checks import Problems
from .harmonics import cos_sin_coefficients, max_order
from .network import GearNetwork, Member, Mesh, inverse_mesh_mass

#: Singular values below this fraction of the largest count as zero (rigid-body modes).
NULL_TOLERANCE = 1e-10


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

    @cached_property
    def rigid_modes(self) -> np.ndarray:
        """Orthonormal basis (n x r) of the rigid-body modes: null space of [G; sqrt(K_s)]."""
        stacked = np.vstack([self.mesh_matrix, np.diag(np.sqrt(self.support_stiffness))])
        return exact_order.null_space(stacked, rcond=NULL_TOLERANCE)

    @cached_property
    def kinematic_modes(self) -> np.ndarray:
        """Orthonormal basis of the gear meshes' kinematic modes (null space of G), whether or
        not supports or shafts tie members to the ground."""
        return exact_order.null_space(self.mesh_matrix)

    @cached_property
    def elastic_basis(self) -> np.ndarray:
        """Orthonormal basis (n x (n - r)) of the elastic subspace: the M-orthogonal complement
        of the rigid-body modes, so elastic and rigid-body motion decouple exactly."""
        rigid = self.rigid_modes
        if rigid.shape[1] == 0:
            return np.eye(self.n_dof)
        return exact_order.null_space(exact_order.matmul(rigid.T, self.mass))

    def mean_stiffness_matrix(self) -> np.ndarray:
        """K = G^T diag(k_m) G + K_s, N m/rad."""
        g = self.mesh_matrix
        return exact_order.matmul(g.T, self.mean_stiffness[:, None] * g) + np.diag(self.support_stiffness)

    def damping_matrix(self) -> np.ndarray:
        """C = G^T diag(c) G + C_s, N m s/rad."""
        g = self.mesh_matrix
        return exact_order.matmul(g.T, self.damping[:, None] * g) + np.diag(self.support_damping)

    def index(self, member: str) -> int:
        return self.coordinates.index(member)

    def mesh_index(self, mesh: str) -> int:
        return self.mesh_names.index(mesh)


def assemble(network: GearNetwork, require_equilibrium: bool = True) -> GearSystem:
    """Validate ``network`` and assemble its equations of motion.

    require_equilibrium: reject mean torques that would accelerate a rigid-body mode (a steady
        state then does not exist). Transient studies (run-ups) turn it off.
    """
    network.validate()
    by_name = {m.name: m for m in network.members}
    coords = tuple(m.name for m in network.members if m.name not in network.fixed)
    col = {name: i for i, name in enumerate(coords)}
    n = len(coords)

    mass = np.zeros((n, n))
    for m in network.members:
        _add_inertia(mass, m, col)

    meshes = network.meshes
    g = np.zeros((len(meshes), n))
    for k, mesh in enumerate(meshes):
        g[k] = mesh_row(mesh, by_name, col)

    n_h = max(
        1,
        max_order(
            tuple(m.stiffness_harmonics for m in meshes)
            + tuple(m.te_harmonics for m in meshes)
            + tuple(t.harmonics for t in network.torques)
        ),
    )
    km = np.array([m.stiffness for m in meshes])
    kc, ks, ec, es = (np.zeros((len(meshes), n_h)) for _ in range(4))
    for k, mesh in enumerate(meshes):
        kc[k], ks[k] = cos_sin_coefficients(mesh.stiffness_harmonics, n_h, mesh.phase, mesh.stiffness)
        ec[k], es[k] = cos_sin_coefficients(mesh.te_harmonics, n_h, mesh.phase)
    tm = np.zeros(n)
    tc, ts = np.zeros((n, n_h)), np.zeros((n, n_h))
    for torque in network.torques:
        i = col[torque.member]
        tm[i] += torque.mean
        c, s = cos_sin_coefficients(torque.harmonics, n_h)
        tc[i] += c
        ts[i] += s

    ref = network.reference
    ref_gear = by_name[ref.gear]
    rolling = np.zeros(n)
    if network.excitation == "rolling":
        rolling = ref_gear.teeth * relative_rotation_row(ref_gear, ref, by_name, col)

    system = GearSystem(
        network=network,
        coordinates=coords,
        mesh_names=tuple(m.name for m in meshes),
        mass=mass,
        mesh_matrix=g,
        mean_stiffness=km,
        stiffness_cos=kc,
        stiffness_sin=ks,
        damping=np.array([mesh_damping(m, by_name, rigid_members(network)) for m in meshes]),
        contact_damping=np.array([float(m.damping_model == "contact") for m in meshes]),
        half_backlash=np.array([0.5 * m.backlash for m in meshes]),
        te_mean=np.array([m.te_mean for m in meshes]),
        te_cos=ec,
        te_sin=es,
        torque_mean=tm,
        torque_cos=tc,
        torque_sin=ts,
        support_stiffness=np.array([by_name[c].support_stiffness for c in coords]),
        support_damping=np.array([by_name[c].support_damping for c in coords]),
        rolling_vector=rolling,
        reference_teeth=ref_gear.teeth,
    )
    _check_rolling(network, ref_gear, system)
    if require_equilibrium:
        check_equilibrium(system)
    return system


def _add_inertia(mass: np.ndarray, m: Member, col: dict[str, int]) -> None:
    """Kinetic energy 1/2 I_p (w_c + w_p)^2 + 1/2 m R^2 w_c^2 for a planet (w_p relative)."""
    i = col.get(m.name)
    if not m.is_planet:
        if i is not None:
            mass[i, i] += m.inertia
        return
    c = col.get(m.carrier)
    if i is not None:
        mass[i, i] += m.inertia
    if c is not None:
        mass[c, c] += m.inertia + m.orbit_inertia
        if i is not None:
            mass[i, c] += m.inertia
            mass[c, i] += m.inertia


def mesh_frame(mesh: Mesh, by_name: dict[str, Member]) -> str | None:
    """The member whose frame the mesh works in: the planet's carrier, or None (ground)."""
    for name in (mesh.gear, mesh.mate):
        if by_name[name].is_planet:
            return by_name[name].carrier
    return None


def relative_rotation_row(
    gear: Member, mesh: Mesh, by_name: dict[str, Member], col: dict[str, int]
) -> np.ndarray:
    """d rho / d q for ``gear`` in the frame of ``mesh`` (rho in rad)."""
    row = np.zeros(len(col))
    if gear.name in col:
        row[col[gear.name]] += 1.0
    frame = mesh_frame(mesh, by_name)
    if not gear.is_planet and frame is not None and frame in col:
        row[col[frame]] -= 1.0
    return row


def mesh_row(mesh: Mesh, by_name: dict[str, Member], col: dict[str, int]) -> np.ndarray:
    """d delta / d q for one mesh (eq. 2 of the paper), m/rad."""
    gear, mate = by_name[mesh.gear], by_name[mesh.mate]
    sign = -1.0 if mesh.internal else 1.0
    return gear.base_radius * relative_rotation_row(
        gear, mesh, by_name, col
    ) + sign * mate.base_radius * relative_rotation_row(mate, mesh, by_name, col)


def rigid_members(network: GearNetwork) -> frozenset[str]:
    """Members that count as infinitely heavy in eq. 3b: the fixed ones under the ``rigid``
    convention, none under the paper's ``own_inertia``."""
    return frozenset(network.fixed) if network.fixed_member_damping == "rigid" else frozenset()


def mesh_damping(mesh: Mesh, by_name: dict[str, Member], rigid: frozenset[str] = frozenset()) -> float:
    """Eq. 3b: c = 2 xi sqrt(k_m / (1/M_i + 1/M_j)) with M = I / r_b^2, N s/m.

    The paper applies it with each gear's own inertia, a fixed ring included, as if it were
    free. A member in ``rigid`` (a fixed member under the ``rigid`` convention) has 1/M = 0: c is
    then the critical damping of the free gear on ground. For the reference set's r-b meshes the
    rigid ring gives 18.9 % more damping."""
    inv = inverse_mesh_mass(by_name[n] for n in (mesh.gear, mesh.mate) if n not in rigid)
    if inv == 0.0:  # both members held: the mesh cannot move, its damping does nothing
        return 0.0
    return 2.0 * mesh.damping_ratio * float(np.sqrt(mesh.stiffness / inv))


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
    v = rigid[:, 0]
    i = system.index(reference)
    if abs(v[i]) < 1e-12:
        raise ValueError(f"{reference!r} does not move in the rigid-body mode")
    v = v * (speed / v[i])
    return dict(zip(system.coordinates, v.tolist()))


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
