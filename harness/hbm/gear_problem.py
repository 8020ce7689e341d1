"""Harmonic balance of the gear network's equations in elastic coordinates.

The system (SI, prescribed mesh phase phi = w t):

    M q'' + C_s q' + K_s q + G^T F(t) = T(phi),   F = k(phi) f(G q - e) + c (G q' - e')

with q = E a (E = system.elastic_basis, M-orthogonal to the rigid-body modes, so the rigid
coordinate is exactly decoupled and set to zero). Unknowns are the Fourier coefficients of a
in the layout of ``fourier`` (coordinate-major), in the base phase theta = w t / n of a
period-n solution (period n 2 pi / w; the mesh phase is phi = n theta). ``period = 1`` is the
ordinary response; H harmonics of the mesh frequency are n H harmonics of the base.

F is the model's mesh element (``gearset.element``, either damping model): AFT takes the
deflections from ``Simulator.mesh_history`` and the force with its derivatives from the element's
vectorised form; the DF method uses the paper's describing functions (viscous damping only).
M, G, k, c, e and T all come from the assembled GearSystem.

AFT quadrature. The discrete Fourier projection of the samples is the trapezoidal rule. The
mesh force has a kink where the mesh enters or leaves the gap, and the plain rule then jumps
whenever a sample crosses a contact boundary: the residual is only piecewise smooth in the
unknowns and continuation sees spurious zig-zag folds. The force is split into the part it keeps
in the gap at the same deflection rate (smooth: c delta' for viscous damping, zero for contact
damping) and the rest, which vanishes in the gap. On every sample interval whose contact state
changes, the rest is integrated as the linear interpolant through the crossing (where it is
zero), the crossing found by linear interpolation of delta. The residual becomes continuously
differentiable at the contact, with an analytic Jacobian; on intervals without a change it is
the plain rule. (The contact damping model's own switches inside a contact, where the damping
reaches the elastic force or the force would pull, are left to the plain rule: the force is
continuous there and only its slope jumps.)

Stability. Floquet multipliers are the eigenvalues of the monodromy matrix of the model's
variational equation (``Simulator.propagate_variations``), integrated along the harmonic-balance
orbit over one period with every switch of the mesh element's branch on that orbit placed on
the time grid. For the piecewise-linear mesh force this is exact up to the RK4 truncation of
the smooth pieces.

Scaling (what Newton and continuation see): x = a / x_scale with x_scale = b_d / ||G E||_2 (rad),
R = residual / r_scale with r_scale = max(k_m) b_d ||G E||_2 (N m), parameter Omega = w / w_d.
"""

from __future__ import annotations

import functools
import math

import numpy as np

import gearset
from gearset import GearSystem, StepPolicy
from gearset.element import contact_state, dead_zone_array, mesh_element_array
from harness.hbm.describing import dead_zone_harmonics
from harness.hbm.fourier import FourierBasis, synthesis_at
from harness.hbm.options import HarmonicOptions
from harness.hbm.problem import Linearisation, Monodromy

#: Steps of the variational equation: per mesh period and per period of the highest natural
#: frequency (a step refinement in the tests shows multipliers converged to ~1e-8 with these).
VARIATIONAL_STEPS = StepPolicy(steps_per_mesh_period=128, steps_per_natural_period=96)

#: Newton iterations that locate a contact switch of the orbit between two grid phases (from
#: the linear interpolation on the grid, which is already accurate to the grid spacing squared).
SWITCH_ITERATIONS = 4
#: Bisections that locate a switch of the contact damping model's branch between two sample
#: phases (to 2^-40 of their spacing).
BRANCH_BISECTIONS = 40


@functools.cache
def _basis(harmonics: int, samples: int) -> FourierBasis:
    """Shared per (H, N): the synthesis matrix is built once."""
    return FourierBasis(harmonics, samples)


class GearHarmonicBalance:
    """R(x, Omega) of one assembled gear system, with analytic dR/dx and dR/dOmega.

    period: n of a period-n solution (the base frequency is the mesh frequency / n).
    """

    def __init__(
        self, system: GearSystem, options: HarmonicOptions = HarmonicOptions(), period: int = 1
    ) -> None:
        if np.any(system.rolling_vector):
            raise ValueError(
                "harmonic balance needs a prescribed mesh phase (excitation='prescribed'); the "
                "rolling mode makes the period depend on the solution"
            )
        if not (isinstance(period, int) and period >= 1):
            raise ValueError(f"period must be an integer >= 1, got {period!r}")
        if options.method == "df" and period != 1:
            raise ValueError("the describing-function method has period-1 solutions only")
        if options.method == "df":
            _check_describing_damping(system)
        gearset.assembly.check_equilibrium(system)
        self.system = system
        self.options = options
        self.method = options.method
        self.period = period
        self.basis = _basis(period * options.harmonics, period * options.n_samples)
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
        eye = np.eye(b.size)
        d = b.derivative
        self._mass_op = np.kron(self.me, d @ d)
        self._support_damping_op = np.kron(self.ce, d)
        self._support_stiffness_op = np.kron(self.ke, eye)
        n = self.n_elastic
        self._mesh_outer = (self.ge[:, :, None] * self.ge[:, None, :]).reshape(-1, n * n)
        self._kinks = bool(np.any(system.half_backlash > 0))
        self._contact_damped = system.contact_damping.astype(bool) & (system.half_backlash > 0)

    # ------------------------------------------------------------------ layout
    @property
    def size(self) -> int:
        return self.n_elastic * self.basis.size

    @property
    def harmonics(self) -> int:
        """Harmonics of the base frequency (n H for period n)."""
        return self.basis.harmonics

    def with_period(self, period: int) -> GearHarmonicBalance:
        """The same system and options for period-``period`` solutions."""
        return GearHarmonicBalance(self.system, self.options, period)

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

    def period_seconds(self, omega: float) -> float:
        """Period of a solution of this problem, n 2 pi / w, s."""
        return self.period * 2.0 * math.pi / self.mesh_frequency(omega)

    def _load(self) -> np.ndarray:
        """E^T T(phi) as coefficient rows (n_e x (2H+1)), N m (orders above H are dropped)."""
        s = self.system
        t = np.zeros((s.n_dof, self.basis.size))
        t[:, 0] = s.torque_mean
        for h in range(1, min(self.options.harmonics, s.n_harmonics) + 1):
            i, j = self.basis.harmonic_index(h * self.period)
            t[:, i] = s.torque_cos[:, h - 1]
            t[:, j] = s.torque_sin[:, h - 1]
        return self.elastic_basis.T @ t

    # ------------------------------------------------------------------ periods and symmetry
    def convert(self, x: np.ndarray, source: GearHarmonicBalance) -> np.ndarray:
        """Scaled unknowns of this problem for the solution ``x`` of ``source`` (whose period
        divides this one's): base harmonic h there is harmonic h n / m here."""
        if self.period % source.period:
            raise ValueError(f"period {source.period} does not divide period {self.period}")
        ratio = self.period // source.period
        c_in = source.coefficients(x)
        out = np.zeros((self.n_elastic, self.basis.size))
        out[:, 0] = c_in[:, 0]
        for h in range(1, min(source.harmonics, self.harmonics // ratio) + 1):
            out[:, 2 * h * ratio - 1 : 2 * h * ratio + 1] = c_in[:, 2 * h - 1 : 2 * h + 1]
        return self.pack(out)

    def subharmonic_mask(self, parent: int = 1) -> np.ndarray:
        """True at the unknowns of base harmonics a period-``parent`` solution lacks (parent
        divides the period): the part of x that breaks the parent's symmetry."""
        step = self.period // parent
        h = np.concatenate([[0], np.repeat(np.arange(1, self.harmonics + 1), 2)])
        return np.tile(h % step != 0, self.n_elastic)

    def shifted(self, x: np.ndarray, mesh_periods: int = 1) -> np.ndarray:
        """The same motion ``mesh_periods`` mesh periods later (a solution too, since the
        excitation repeats every mesh period): base harmonic h turns by h 2 pi k / n."""
        c = self.coefficients(x).copy()
        beta = 2.0 * math.pi * mesh_periods / self.period
        for h in range(1, self.harmonics + 1):
            a, b = c[:, 2 * h - 1].copy(), c[:, 2 * h].copy()
            ch, sh = math.cos(h * beta), math.sin(h * beta)
            c[:, 2 * h - 1] = a * ch + b * sh
            c[:, 2 * h] = b * ch - a * sh
        return self.pack(c)

    def images(self, x: np.ndarray) -> list[np.ndarray]:
        """The period - 1 other time shifts of ``x`` by whole mesh periods."""
        return [self.shifted(x, k) for k in range(1, self.period)]

    # ------------------------------------------------------------------ time domain
    def _states(self, qc: np.ndarray, w: float, gam: np.ndarray, phases: np.ndarray) -> np.ndarray:
        """Kernel states [q, q', phi] at base phases (rows of ``gam`` = synthesis there)."""
        q = gam @ qc.T
        v = (w / self.period) * gam @ (qc @ self.basis.derivative.T).T
        return np.column_stack([q, v, self.period * phases])

    def states(self, coefficients: np.ndarray, w: float, basis: FourierBasis | None = None) -> np.ndarray:
        """Kernel states [q, q', phi] (N x (2n+1)) of elastic coefficient rows at w (rad/s)."""
        b = basis or self.basis
        return self._states(self.elastic_basis @ coefficients, w, b.synthesis, b.phases)

    def states_at(self, coefficients: np.ndarray, w: float, phases: np.ndarray) -> np.ndarray:
        """Kernel states at arbitrary base phases theta (rad)."""
        phases = np.asarray(phases, dtype=float)
        gam = synthesis_at(self.harmonics, phases)
        return self._states(self.elastic_basis @ coefficients, w, gam, phases)

    def deflection_at(self, x: np.ndarray, omega: float, phases: np.ndarray) -> np.ndarray:
        """Mesh deflections G q - e (samples x n_mesh, m) of a solution at base phases (rad)."""
        w = self.mesh_frequency(omega)
        return self.simulator.mesh_history(self.states_at(self.coefficients(x), w, phases), w)[0]

    # ------------------------------------------------------------------ residual
    def linear_operator(self, w: float) -> np.ndarray:
        wb = w / self.period
        return wb * wb * self._mass_op + wb * self._support_damping_op + self._support_stiffness_op

    def linearise(self, x: np.ndarray, omega: float) -> Linearisation:
        w = self.mesh_frequency(omega)
        wb = w / self.period
        a = self.coefficients(x)
        if self.method == "aft":
            fh, blocks, dfw = self._aft(a, w)
        else:
            fh, blocks, dfw = self._describing(a, w)
        g = self.ge
        lin_op = self.linear_operator(w)
        r = lin_op @ a.ravel() + (g.T @ fh - self.load).ravel()
        jac = lin_op + self._mesh_jacobian(blocks)
        dw = (2 * wb * self._mass_op + self._support_damping_op) @ a.ravel() / self.period
        dw += (g.T @ dfw).ravel()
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
        b, s = self.basis, self.system
        wb = w / self.period
        delta, ddelta, k, _ = self.simulator.mesh_history(self.states(a, w), w)
        mesh = (s.damping, s.half_backlash, s.contact_damping)
        force, slope, d_rate = mesh_element_array(delta, ddelta, k, *mesh)
        p, gam = b.analysis, b.synthesis
        if self._kinks:
            smooth, _, smooth_rate = mesh_element_array(0.0, ddelta, k, *mesh)  # as in the gap
            kinked = force - smooth
            weight, d_self, d_next, d_prev = _kink_quadrature(delta, s.half_backlash)
            force = smooth + weight * kinked
            slope = slope * weight + kinked * d_self
            d_rate = smooth_rate + weight * (d_rate - smooth_rate)
        fh = (p @ force).T
        blocks = weighted_products(slope, b.harmonics)  # P diag(slope_m) Gamma per mesh
        if self._kinks:
            n_s = b.samples
            for coupling, shift in ((kinked * d_next, 1), (kinked * d_prev, -1)):
                s_idx, m_idx = np.nonzero(coupling)
                if s_idx.size:
                    terms = coupling[s_idx, m_idx][:, None, None] * (
                        p[:, s_idx].T[:, :, None] * gam[(s_idx + shift) % n_s][:, None, :]
                    )
                    np.add.at(blocks, m_idx, terms)
        # d force / d delta' times d delta' / d coefficients = w_b Gamma D: P diag(.) Gamma is the
        # constant itself where the damping does not change along the orbit
        constant = np.all(d_rate == d_rate[:1], axis=0)
        blocks[constant] += (wb * d_rate[0, constant])[:, None, None] * b.derivative
        if not constant.all():
            blocks[~constant] += wb * weighted_products(d_rate[:, ~constant], b.harmonics) @ b.derivative
        dfw = (p @ (d_rate * ddelta / w)).T  # delta' is proportional to w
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
    def monodromy(self, x: np.ndarray, omega: float) -> Monodromy:
        """Monodromy matrix (2 n_e x 2 n_e, elastic [a, a']) of the orbit x at Omega."""
        w = self.mesh_frequency(omega)
        wb = w / self.period
        per_mesh_period = math.ceil(2 * math.pi / w / self.simulator.max_step(w, VARIATIONAL_STEPS))
        steps = self.period * max(1, per_mesh_period)
        grid = 2.0 * math.pi * np.arange(steps + 1) / steps
        # the deflection, sampled finely enough to carry its harmonics and to bracket switches
        highest = self._highest_harmonic()
        sampling = _basis(self.harmonics, max(steps, 4 * highest + 4))
        states = self.states(self.coefficients(x), w, sampling)
        orbit = [_PeriodicSeries(a, highest) for a in self.simulator.mesh_history(states, w)[:3]]
        phases = np.append(sampling.phases, 2.0 * math.pi)
        switches = [self._contact_switches(orbit[0], phases), self._damping_switches(orbit, phases)]
        nodes = np.union1d(grid, np.concatenate(switches))
        middle = 0.5 * (nodes[:-1] + nodes[1:])
        e = self.elastic_basis
        n, ne = e.shape
        start = np.zeros((2 * n, 2 * ne))
        start[:n, :ne] = e
        start[n:, ne:] = e
        end = self.simulator.propagate_variations(start, nodes / wb, orbit[0](middle), orbit[1](middle), w)
        return Monodromy(np.vstack([e.T @ end[:n], e.T @ end[n:]]), self.period_seconds(omega))

    def _branch(
        self, delta: np.ndarray, rate: np.ndarray, stiffness: np.ndarray, mesh: slice | np.ndarray
    ) -> np.ndarray:
        """The mesh element's branch (its derivatives, coded) at deflections, rates and
        stiffnesses of the meshes ``mesh`` (index array or slice, last axis)."""
        s = self.system
        params = (s.damping[mesh], s.half_backlash[mesh], s.contact_damping[mesh])
        _, slope, d_rate = mesh_element_array(delta, rate, stiffness, *params)
        return slope / stiffness + 3.0 * (d_rate != 0.0)

    def _damping_switches(self, orbit: list[_PeriodicSeries], grid: np.ndarray) -> np.ndarray:
        """Base phases (rad) where a contact-damped mesh's element switches branch inside a
        contact (the damping reaching the elastic force, the force reaching zero), from the
        orbit's deflection, rate and stiffness series: bracketed on ``grid``, then bisected."""
        if not self._contact_damped.any():
            return np.zeros(0)
        delta, rate, stiffness = orbit
        branch = self._branch(delta.samples, rate.samples, stiffness.samples, slice(None))
        s_idx, m_idx = np.nonzero((branch != _cyclic(branch, 1)) & self._contact_damped)
        lo, hi = grid[s_idx], grid[s_idx + 1]
        start = branch[s_idx, m_idx]
        for _ in range(BRANCH_BISECTIONS):
            mid = 0.5 * (lo + hi)
            values = [series.at_mesh(mid, m_idx)[0] for series in orbit]
            same = self._branch(*values, m_idx) == start
            lo, hi = np.where(same, mid, lo), np.where(same, hi, mid)
        return 0.5 * (lo + hi)

    def _highest_harmonic(self) -> int:
        """Highest base harmonic in the mesh deflections: the solution's, or the TE's."""
        return max(self.harmonics, self.period * self.system.n_harmonics)

    def _contact_switches(self, delta: _PeriodicSeries, grid: np.ndarray) -> np.ndarray:
        """Base phases (rad) where the orbit's deflection crosses +b/2 or -b/2 on some mesh:
        bracketed on ``grid`` (which ends at 2 pi), refined by safeguarded Newton steps on the
        deflection's Fourier series."""
        hb = self.system.half_backlash
        if not np.any(hb > 0):
            return np.zeros(0)
        on_grid = delta.samples
        roots = []
        for level in (hb, -hb):
            g = on_grid - level
            g_next = _cyclic(g, 1)
            s_idx, m_idx = np.nonzero((np.sign(g) != np.sign(g_next)) & (hb > 0))
            if not s_idx.size:
                continue
            lo, hi = grid[s_idx], grid[s_idx + 1]
            g_lo, g_hi = g[s_idx, m_idx], g_next[s_idx, m_idx]
            theta = lo + (hi - lo) * g_lo / np.where(g_lo != g_hi, g_lo - g_hi, 1.0)
            for _ in range(SWITCH_ITERATIONS):
                value, slope = delta.at_mesh(theta, m_idx)
                step = (value - level[m_idx]) / np.where(slope != 0, slope, 1.0)
                theta = np.clip(theta - step, lo, hi)
            roots.append(theta)
        return np.concatenate(roots) if roots else np.zeros(0)

    # ------------------------------------------------------------------ starting points
    def static_guess(self) -> np.ndarray:
        """Scaled unknowns of the static equilibrium (mean only, no harmonics)."""
        q = gearset.static_equilibrium(self.system)
        a = np.zeros((self.n_elastic, self.basis.size))
        a[:, 0] = self.elastic_basis.T @ q
        return self.pack(a)

    def from_time_signal(self, rotations: np.ndarray) -> np.ndarray:
        """Scaled unknowns from one period of rotations q (N_t x n, uniformly sampled over
        exactly ``period`` mesh periods starting at phi = 0 mod 2 pi): branch hopping from a
        simulation."""
        rot = np.asarray(rotations, dtype=float)
        b = FourierBasis(self.harmonics, rot.shape[0])
        # M-orthogonal projection: any rigid-body motion in the signal drops out exactly
        project = np.linalg.solve(self.me, self.elastic_basis.T @ self.system.mass)
        return self.pack(b.to_frequency(rot @ project.T))


def _check_describing_damping(system: GearSystem) -> None:
    """The paper's describing functions are those of k f(delta) + c delta' (viscous damping)."""
    contact = [name for name, flag in zip(system.mesh_names, system.contact_damping) if flag]
    if contact:
        from gearset.errors import ParameterError

        raise ParameterError(
            [
                f"mesh {name}.damping_model = 'contact': the describing-function method has the "
                "viscous mesh damping only; use method=aft, or damping_model=viscous"
                for name in contact
            ],
            "harmonic balance",
        )


def _kink_quadrature(
    delta: np.ndarray, half_backlash: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Quadrature weights of the elastic force samples and their derivatives (samples x n_mesh).

    Each sample s in contact owns half of each neighbouring interval. Where the neighbour o is in
    another contact state, only the fraction alpha = f(delta_s) / (delta_s - delta_o) of that
    interval (up to the linearly interpolated crossing) carries force, as a triangle. Returns the
    weight w_s = (alpha_left + alpha_right) / 2 (1 without a switch), d w_s / d delta_s, and
    d w_s / d delta_{s+1}, d w_s / d delta_{s-1}."""
    state = contact_state(delta, half_backlash)
    has_gap = half_backlash > 0  # without a gap the force is linear through zero: no kink
    f = dead_zone_array(delta, half_backlash)
    weight = np.zeros_like(delta)
    d_self = np.zeros_like(delta)
    neighbour = []
    for shift in (1, -1):  # the next sample, then the previous one (periodic)
        other, other_state = _cyclic(delta, shift), _cyclic(state, shift)
        switch = (state != other_state) & (state != 0) & has_gap
        gap = np.where(switch, delta - other, 1.0)
        alpha = np.where(switch, f / gap, 1.0)
        weight += 0.5 * alpha
        d_self += np.where(switch, 0.5 * (1.0 - alpha) / gap, 0.0)
        neighbour.append(np.where(switch, 0.5 * alpha / gap, 0.0))
    return weight, d_self, neighbour[0], neighbour[1]


@functools.cache
def _harmonic_pairs(harmonics: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """|j - k|, j + k and sign(j - k) for harmonics j, k = 1..H (H x H each)."""
    h = np.arange(1, harmonics + 1)
    j, k = np.meshgrid(h, h, indexing="ij")
    return np.abs(j - k), j + k, np.sign(j - k)


def weighted_products(weights: np.ndarray, harmonics: int) -> np.ndarray:
    """P diag(w_m) Gamma (nh x nh) for each column w_m of ``weights`` (N uniform samples x m).

    The entries are discrete sums of w times products of two harmonics, and a product of two
    harmonics is a sum of two (cos j cos k = [cos (j-k) + cos (j+k)] / 2, and so on), so every
    entry is a sum of two of the weights' own discrete Fourier sums of order |j -+ k| <= 2H:
    one FFT per column instead of an N-long product per entry (exact, for any N)."""
    n = weights.shape[0]
    spectrum = np.fft.fft(weights, axis=0)[np.arange(2 * harmonics + 1) % n] / n  # (2H+1) x m
    c, s = spectrum.real, -spectrum.imag  # (1/N) sum w cos(m theta), (1/N) sum w sin(m theta)
    absdiff, total, sign = _harmonic_pairs(harmonics)
    c_minus, c_plus = c[absdiff], c[total]
    s_plus, s_minus = s[total], sign[..., None] * s[absdiff]  # S_{j-k}, odd in j - k
    nh = 2 * harmonics + 1
    out = np.empty((weights.shape[1], nh, nh))
    out[:, 0, 0] = c[0]
    out[:, 0, 1::2] = c[1 : harmonics + 1].T
    out[:, 0, 2::2] = s[1 : harmonics + 1].T
    out[:, 1::2, 0] = 2 * c[1 : harmonics + 1].T
    out[:, 2::2, 0] = 2 * s[1 : harmonics + 1].T
    out[:, 1::2, 1::2] = np.moveaxis(c_minus + c_plus, -1, 0)  # cos j cos k
    out[:, 1::2, 2::2] = np.moveaxis(s_plus - s_minus, -1, 0)  # cos j sin k: S_{j+k} + S_{k-j}
    out[:, 2::2, 1::2] = np.moveaxis(s_plus + s_minus, -1, 0)  # sin j cos k: S_{j+k} + S_{j-k}
    out[:, 2::2, 2::2] = np.moveaxis(c_minus - c_plus, -1, 0)  # sin j sin k
    return out


def _cyclic(a: np.ndarray, shift: int) -> np.ndarray:
    """Rows shifted cyclically: row i of the result is row i + shift of ``a``."""
    return np.concatenate((a[shift:], a[:shift]))


class _PeriodicSeries:
    """Periodic samples (N uniform phases over 2 pi, x channels) as their Fourier series, exact
    for signals with no harmonic above ``highest`` < N / 2: evaluated anywhere with its slope."""

    def __init__(self, samples: np.ndarray, highest: int) -> None:
        n = samples.shape[0]
        if not highest < n / 2:
            raise ValueError(f"{n} samples cannot carry harmonic {highest}")
        self.samples = samples
        spectrum = np.fft.rfft(samples, axis=0)[: highest + 1] / n
        spectrum[1:] *= 2.0
        self.coefficients = spectrum  # x(theta) = Re sum_k c_k exp(i k theta)
        self.orders = np.arange(highest + 1)

    def __call__(self, theta: np.ndarray) -> np.ndarray:
        """Values at phases theta (len(theta) x channels)."""
        return (np.exp(1j * np.outer(theta, self.orders)) @ self.coefficients).real

    def at_mesh(self, theta: np.ndarray, channel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Value and d/dtheta of channel[i] at theta[i]."""
        rot = np.exp(1j * np.outer(theta, self.orders)) * self.coefficients[:, channel].T
        return rot.sum(axis=1).real, (rot @ (1j * self.orders)).real
