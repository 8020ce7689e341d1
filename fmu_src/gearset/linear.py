"""Linear analysis (no backlash, constant mean stiffness): natural frequencies and modes with
the rigid-body modes removed, and the analytic steady-state forced response."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import exact_order
from .assembly import GearSystem


@dataclass(frozen=True)
class Modes:
    """Elastic modes of the linearised system.

    frequencies: natural frequencies, rad/s, ascending (rigid-body modes removed).
    shapes: mass-normalised mode shapes (n x n_modes) in the rotational coordinates.
    in_phase_participation: |phi^T G^T k_m 1| / max over modes: how strongly an identical
        (in-phase) transmission error on every mesh drives each mode; ~0 for planet modes.
    """

    frequencies: np.ndarray
    shapes: np.ndarray
    in_phase_participation: np.ndarray

    def in_phase(self, tolerance: float = 1e-6) -> np.ndarray:
        """Boolean mask of the modes that in-phase excitation drives."""
        return self.in_phase_participation > tolerance


def modes(system: GearSystem) -> Modes:
    """Solve K phi = w^2 M phi on the elastic subspace."""
    e = system.elastic_basis
    w2, vecs = system.elastic_eigenproblem  # the step bound's (gearset.setup_numbers)
    shapes = exact_order.matmul(e, vecs)
    drive = exact_order.matvec(system.mesh_matrix.T, system.mean_stiffness)
    participation = np.abs(exact_order.matvec(shapes.T, drive))
    participation = participation / max(participation.max(), 1e-300)
    return Modes(np.sqrt(np.clip(w2, 0.0, None)), shapes, participation)


def highest_natural_frequency(system: GearSystem) -> float:
    """Largest natural frequency of the linearised system, rad/s (``modes``' largest)."""
    return system.highest_natural_frequency


@dataclass(frozen=True)
class LinearResponse:
    """Complex amplitudes at one frequency: x(t) = Re(X exp(i w t)).

    frequency: excitation frequency w, rad/s.
    rotation: q amplitudes, rad.
    deflection: mesh deflection (G q - e) amplitudes, m.
    force: dynamic mesh force k_m delta + c delta' amplitudes, N.
    """

    frequency: float
    rotation: np.ndarray
    deflection: np.ndarray
    force: np.ndarray


def _response(system: GearSystem, w: float, torque: np.ndarray, te: np.ndarray) -> LinearResponse:
    g = system.mesh_matrix
    mesh_impedance = system.mean_stiffness + 1j * w * system.damping
    dynamic = system.mean_stiffness_matrix() - w**2 * system.mass + 1j * w * system.damping_matrix()
    rotation = np.linalg.solve(dynamic, torque + g.T @ (mesh_impedance * te))
    deflection = g @ rotation - te
    return LinearResponse(w, rotation, deflection, mesh_impedance * deflection)


def in_phase_te_response(system: GearSystem, frequency: float) -> LinearResponse:
    """Linear response to a unit (1 m) transmission error, identical and in phase on every
    mesh, at ``frequency`` rad/s: the excitation the paper's in-phase resonances refer to."""
    return _response(system, frequency, np.zeros(system.n_dof), np.ones(system.n_mesh))


def dominant_in_phase_resonances(
    system: GearSystem, count: int = 2, band: tuple[float, float] = (0.0, np.inf)
) -> np.ndarray:
    """Natural frequencies (rad/s, ascending) of the ``count`` in-phase modes in ``band`` whose
    resonance peak (largest mesh-deflection amplitude under in-phase TE) is highest."""
    md = modes(system)
    candidates = [
        (float(np.abs(in_phase_te_response(system, w).deflection).max()), float(w))
        for w, driven in zip(md.frequencies, md.in_phase())
        if driven and band[0] <= w <= band[1]
    ]
    strongest = sorted(candidates, reverse=True)[:count]
    return np.sort(np.array([w for _, w in strongest]))


def forced_response(system: GearSystem, mesh_frequency: float, harmonic: int = 1) -> LinearResponse:
    """Steady-state response to harmonic ``harmonic`` of the TE and the external torques at
    ``mesh_frequency`` (rad/s), with k = k_m and no backlash (the analytic linear reference)."""
    if harmonic < 1 or harmonic > system.n_harmonics:
        zero = np.zeros(system.n_mesh, complex)
        return LinearResponse(harmonic * mesh_frequency, np.zeros(system.n_dof, complex), zero, zero)
    w = harmonic * mesh_frequency
    h = harmonic - 1
    te = system.te_cos[:, h] - 1j * system.te_sin[:, h]
    torque = system.torque_cos[:, h] - 1j * system.torque_sin[:, h]
    return _response(system, w, torque, te)
