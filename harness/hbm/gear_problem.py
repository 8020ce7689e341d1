"""Harmonic balance of the gear network's equations in elastic coordinates.

The system (SI, prescribed mesh phase phi = w t):

    M q'' + C_s q' + K_s q + G^T F(t) = T(phi),   F = k(phi) f(G q - e) + c (G q' - e')

with q = E a (E = system.elastic_basis, M-orthogonal to the rigid-body modes, so the rigid
coordinate is exactly decoupled and set to zero). Unknowns are the Fourier coefficients of a
in the layout of ``fourier`` (coordinate-major). The mesh force F is never written here: AFT
evaluates it in the time domain with the model's ``Simulator.mesh_history``; the DF method uses
the paper's describing functions. M, G, k, c, e and T all come from the assembled GearSystem.

Scaling (what Newton and continuation see): x = a / x_scale with x_scale = b_d / ||G E||_2 (rad),
R = residual / r_scale with r_scale = max(k_m) b_d ||G E||_2 (N m), parameter Omega = w / w_d.
"""

from __future__ import annotations

import numpy as np

import gearset
from gearset import GearSystem
from gearset.kernel import contact_slope

from .describing import dead_zone_harmonics
from .fourier import FourierBasis
from .options import HarmonicOptions
from .problem import HillMatrices, Linearisation


class GearHarmonicBalance:
    """R(x, Omega) of one assembled gear system, with analytic dR/dx and dR/dOmega."""

    def __init__(self, system: GearSystem, options: HarmonicOptions = HarmonicOptions()) -> None:
        if np.any(system.rolling_vector):
            raise ValueError(
                "harmonic balance needs a prescribed mesh phase (excitation='prescribed'); the "
                "rolling mode makes the period depend on the solution"
            )
        rigid = system.rigid_modes
        if rigid.shape[1] and np.abs(rigid.T @ system.torque_mean).max() > 1e-9 * max(
            1.0, float(np.abs(system.torque_mean).max())
        ):
            raise ValueError(
                "mean torques are not in equilibrium over the rigid-body mode(s): the mean "
                "(0th-harmonic) equations have no solution"
            )
        self.system = system
        self.options = options
        self.method = options.method
        self.basis = FourierBasis(options.harmonics, options.n_samples)
        self.simulator = gearset.Simulator(system)
        self.scales = gearset.scales(system.network)
        e = system.elastic_basis
        self.elastic_basis = e
        self.n_elastic = e.shape[1]
        self.ge = system.mesh_matrix @ e  # mesh deflection per elastic coordinate, m/rad
        self.me = e.T @ system.mass @ e
        self.ce = e.T @ np.diag(system.support_damping) @ e
        self.ke = e.T @ np.diag(system.support_stiffness) @ e
        gnorm = float(np.linalg.norm(self.ge, 2)) if self.ge.size else 1.0
        self.x_scale = self.scales.length / gnorm
        self.r_scale = float(system.mean_stiffness.max()) * self.scales.length * gnorm
        self.load = self._load()
        b = self.basis
        nh = b.size
        eye = np.eye(nh)
        d = b.derivative
        self._mass_op = np.kron(self.me, d @ d)
        self._support_damping_op = np.kron(self.ce, d)
        self._support_stiffness_op = np.kron(self.ke, eye)
        self._hill_mass = np.kron(self.me, eye)
        mesh_damping = self.ge.T @ (system.damping[:, None] * self.ge)
        self._hill_damping_static = np.kron(self.ce + mesh_damping, eye)
        self._hill_gyro = np.kron(self.me, d)
        n = self.n_elastic
        self._mesh_outer = (self.ge[:, :, None] * self.ge[:, None, :]).reshape(-1, n * n)

    # ------------------------------------------------------------------ layout
    @property
    def size(self) -> int:
        return self.n_elastic * self.basis.size

    @property
    def harmonics(self) -> int:
        return self.basis.harmonics

    def coefficients(self, x: np.ndarray) -> np.ndarray:
        """Elastic coefficient rows (n_e x (2H+1)), rad, of the scaled unknowns x."""
        return (np.asarray(x) * self.x_scale).reshape(self.n_elastic, self.basis.size)

    def rotation_coefficients(self, x: np.ndarray) -> np.ndarray:
        """Coefficient rows of q = E a per system coordinate (n x (2H+1)), rad."""
        return self.elastic_basis @ self.coefficients(x)

    def pack(self, coefficients: np.ndarray) -> np.ndarray:
        return np.asarray(coefficients, dtype=float).ravel() / self.x_scale

    def mesh_frequency(self, omega: float) -> float:
        """w (rad/s) of the dimensionless Omega."""
        return self.scales.frequency_from_dimensionless(omega)

    def _load(self) -> np.ndarray:
        """E^T T(phi) as coefficient rows (n_e x (2H+1)), N m (orders above H are dropped)."""
        s = self.system
        t = np.zeros((s.n_dof, self.basis.size))
        t[:, 0] = s.torque_mean
        for h in range(1, min(self.harmonics, s.n_harmonics) + 1):
            i, j = self.basis.harmonic_index(h)
            t[:, i] = s.torque_cos[:, h - 1]
            t[:, j] = s.torque_sin[:, h - 1]
        return self.elastic_basis.T @ t

    # ------------------------------------------------------------------ time domain
    def states(self, coefficients: np.ndarray, w: float, basis: FourierBasis | None = None) -> np.ndarray:
        """Kernel states [q, q', phi] (N x (2n+1)) of elastic coefficient rows at w (rad/s)."""
        b = basis or self.basis
        qc = self.elastic_basis @ coefficients
        gam = b.synthesis
        q = gam @ qc.T
        v = w * gam @ (qc @ b.derivative.T).T
        return np.column_stack([q, v, b.phases])

    # ------------------------------------------------------------------ residual
    def linear_operator(self, w: float) -> np.ndarray:
        return w * w * self._mass_op + w * self._support_damping_op + self._support_stiffness_op

    def linearise(self, x: np.ndarray, omega: float) -> Linearisation:
        w = self.mesh_frequency(omega)
        a = self.coefficients(x)
        if self.method == "aft":
            fh, blocks, dfw = self._aft(a, w)
        else:
            fh, blocks, dfw = self._describing(a, w)
        g = self.ge
        lin_op = self.linear_operator(w)
        r = lin_op @ a.ravel() + (g.T @ fh - self.load).ravel()
        jac = lin_op + self._mesh_jacobian(blocks)
        dw = (2 * w * self._mass_op + self._support_damping_op) @ a.ravel() + (g.T @ dfw).ravel()
        return Linearisation(
            r / self.r_scale,
            jac * (self.x_scale / self.r_scale),
            dw * (self.scales.frequency / self.r_scale),
        )

    def _mesh_jacobian(self, blocks: np.ndarray) -> np.ndarray:
        """sum_m (g_m g_m^T) kron B_m for per-mesh coefficient blocks B_m (n_mesh x nh x nh):
        one matrix product with the precomputed outer products, then a reordering."""
        n, nh = self.n_elastic, self.basis.size
        jac = (self._mesh_outer.T @ blocks.reshape(blocks.shape[0], nh * nh)).reshape(n, n, nh, nh)
        return jac.transpose(0, 2, 1, 3).reshape(self.size, self.size)

    def residual(self, x: np.ndarray, omega: float) -> np.ndarray:
        return self.linearise(x, omega).residual

    def _aft(self, a: np.ndarray, w: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Mesh-force harmonics (n_mesh x nh, N), their per-mesh coefficient Jacobians
        (n_mesh x nh x nh, N/m) and d(force harmonics)/dw (n_mesh x nh), from the model."""
        b = self.basis
        delta, ddelta, k, force = self.simulator.mesh_history(self.states(a, w), w)
        slope = k * contact_slope(delta, self.system.half_backlash)  # N/m, samples x n_mesh
        fh = (b.analysis @ force).T
        # P diag(slope_m) Gamma per mesh as one batched product (n_mesh x nh x N @ N x nh)
        blocks = (b.analysis[None, :, :] * slope.T[:, None, :]) @ b.synthesis
        blocks += (w * self.system.damping)[:, None, None] * b.derivative
        dfw = (b.analysis @ (self.system.damping * ddelta / w)).T  # delta' is proportional to w
        return fh, blocks, dfw

    def _describing(self, a: np.ndarray, w: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The paper's eq. 11f force terms: k_m g + K^{c,s} g^m with g from eqs. 10a-f, plus
        the mesh damping c delta'. Only the first harmonic of k, e is used (eq. 9b, 9c)."""
        s = self.system
        e = np.column_stack([s.te_mean, s.te_cos[:, 0], s.te_sin[:, 0]])
        dh = self.ge @ a - e  # mesh deflection harmonics, m
        g, dg = dead_zone_harmonics(dh[:, 0], dh[:, 1], dh[:, 2], s.half_backlash)
        km, kc, ks = s.mean_stiffness, s.stiffness_cos[:, 0], s.stiffness_sin[:, 0]
        kmat = np.zeros((s.n_mesh, 3, 3))
        kmat[:, 0, 0] = km
        kmat[:, 1, 1] = km
        kmat[:, 2, 2] = km
        kmat[:, 1, 0] = kc  # eq. 11f: K^c g^m in the cosine equation
        kmat[:, 2, 0] = ks
        d = self.basis.derivative
        c = s.damping
        fh = np.einsum("mij,mj->mi", kmat, g) + w * c[:, None] * (dh @ d.T)
        blocks = kmat @ dg + (w * c)[:, None, None] * d
        dfw = c[:, None] * (dh @ d.T)
        return fh, blocks, dfw

    # ------------------------------------------------------------------ stability
    def hill_matrices(self, x: np.ndarray, omega: float) -> HillMatrices:
        w = self.mesh_frequency(omega)
        lin = self.linearise(x, omega)
        scale = self.x_scale / self.r_scale
        return HillMatrices(
            jacobian=lin.jacobian,
            damping=(2 * w * self._hill_gyro + self._hill_damping_static) * scale,
            mass=self._hill_mass * scale,
            frequency=w,
            n_coordinates=self.n_elastic,
        )

    # ------------------------------------------------------------------ starting point
    def static_guess(self) -> np.ndarray:
        """Scaled unknowns of the static equilibrium (mean only, no harmonics)."""
        q = gearset.static_equilibrium(self.system)
        a = np.zeros((self.n_elastic, self.basis.size))
        a[:, 0] = self.elastic_basis.T @ q
        return self.pack(a)

    def from_time_signal(self, rotations: np.ndarray) -> np.ndarray:
        """Scaled unknowns from one period of rotations q (N_t x n, uniformly sampled over
        exactly one period starting at phi = 0 mod 2 pi): branch hopping from a simulation."""
        rot = np.asarray(rotations, dtype=float)
        b = FourierBasis(self.harmonics, rot.shape[0])
        return self.pack(b.to_frequency(rot @ self.elastic_basis))
