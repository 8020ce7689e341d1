"""Per-point results of a frequency response and their files (CSV appended per point, JSON
metadata). Column units: omega dimensionless (w / w_d), omega_rad_per_s in rad/s, rotation
coefficients in rad, mesh deflection quantities in m; regime codes in REGIME_CODES."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from gearset.regimes import REGIME_CODES, impact_regime
from harness.hbm.continuation import Point
from harness.hbm.fourier import FourierBasis, coefficient_labels
from harness.hbm.gear_problem import GearHarmonicBalance
from harness.hbm.stability import Floquet

#: Samples used to reconstruct a periodic solution for min / max (at least the AFT's N).
RECONSTRUCTION_SAMPLES = 1024
#: The same for a describing-function solution (one harmonic of q): the sampled extremes of a
#: sinusoid are then within 1 - cos(pi / 128) = 0.03 % of its amplitude.
DF_RECONSTRUCTION_SAMPLES = 128


@dataclass(frozen=True, eq=False)
class MeshSummary:
    """Per mesh, from the reconstructed periodic deflection G q - e (all m).
    mean, minimum, maximum, amplitude (half peak-to-peak); regime: impact regime label;
    harmonics: deflection coefficients (n_mesh x (2H+1)) in the ``fourier`` layout."""

    mean: np.ndarray
    minimum: np.ndarray
    maximum: np.ndarray
    amplitude: np.ndarray
    regime: tuple[str, ...]
    harmonics: np.ndarray


@dataclass(frozen=True, eq=False)
class PointRecord:
    """One frequency-response point.

    omega: dimensionless mesh frequency. converged / iterations / residual_norm / status /
    message: the corrector's report. rotation: q coefficients (n x (2H+1)), rad. meshes: per-mesh
    summary (None if not converged). stability: Floquet result (None if not computed).
    branch: branch (continuation) or sweep direction index. arclength: along the branch.
    period: n of a period-n solution (it repeats after n mesh periods).
    """

    omega: float
    converged: bool
    iterations: int
    residual_norm: float
    status: str
    message: str
    rotation: np.ndarray | None
    meshes: MeshSummary | None
    stability: Floquet | None
    branch: int = 0
    arclength: float = math.nan
    period: int = 1

    @property
    def label(self) -> str:
        if not self.converged:
            return "not_converged"
        return self.stability.label if self.stability is not None else "unknown"


@functools.cache
def _reconstruction_basis(harmonics: int, samples: int) -> FourierBasis:
    """Shared per (H, N): its synthesis matrix is built once, not once per point."""
    return FourierBasis(harmonics, samples)


def summarise(problem: GearHarmonicBalance, x: np.ndarray, omega: float) -> MeshSummary:
    """Mesh statistics of a solution, evaluated with the model's mesh_history."""
    per = DF_RECONSTRUCTION_SAMPLES if problem.method == "df" else RECONSTRUCTION_SAMPLES
    samples = max(per * problem.period, problem.basis.samples)
    basis = _reconstruction_basis(problem.harmonics, samples)
    w = problem.mesh_frequency(omega)
    delta = problem.simulator.mesh_history(problem.states(problem.coefficients(x), w, basis), w)[0]
    lo, hi = delta.min(axis=0), delta.max(axis=0)
    hb = problem.system.half_backlash
    regimes = tuple(impact_regime(a, b, h) for a, b, h in zip(lo, hi, hb))
    return MeshSummary(delta.mean(axis=0), lo, hi, 0.5 * (hi - lo), regimes, basis.to_frequency(delta))


def record(
    problem: GearHarmonicBalance, point: Point, stability: Floquet | None, branch: int = 0
) -> PointRecord:
    conv = point.converged
    return PointRecord(
        omega=point.lam,
        converged=conv,
        iterations=point.iterations,
        residual_norm=point.residual_norm,
        status=point.status,
        message=point.message,
        rotation=problem.rotation_coefficients(point.x) if conv else None,
        meshes=summarise(problem, point.x, point.lam) if conv else None,
        stability=stability if conv else None,
        branch=branch,
        arclength=point.arclength,
        period=problem.period,
    )


def column_names(problem: GearHarmonicBalance) -> list[str]:
    """Columns of the problem's CSV. Coefficients are per harmonic of the base frequency, the
    mesh frequency / period (so a1 of a period-2 file is the half-order subharmonic)."""
    s = problem.system
    labels = coefficient_labels(problem.harmonics)
    names = [
        "omega",
        "omega_rad_per_s",
        "branch",
        "period",
        "arclength",
        "converged",
        "iterations",
        "residual_norm",
        "stable",
        "max_multiplier",
    ]
    for m in s.mesh_names:
        names += [f"{m}.{q}" for q in ("mean", "min", "max", "amplitude", "regime")]
    for m in s.mesh_names:
        names += [f"{m}.delta.{c}" for c in labels]
    for c in s.coordinates:
        names += [f"{c}.q.{lab}" for lab in labels]
    return names


def row(problem: GearHarmonicBalance, rec: PointRecord) -> list[float]:
    s = problem.system
    nh = problem.basis.size
    stab = rec.stability
    out = [
        rec.omega,
        problem.mesh_frequency(rec.omega),
        rec.branch,
        rec.period,
        rec.arclength,
        float(rec.converged),
        rec.iterations,
        rec.residual_norm,
        math.nan if stab is None else float(stab.stable),
        math.nan if stab is None else stab.max_modulus,
    ]
    m = rec.meshes
    for k in range(s.n_mesh):
        if m is None:
            out += [math.nan] * 5
        else:
            out += [m.mean[k], m.minimum[k], m.maximum[k], m.amplitude[k], REGIME_CODES[m.regime[k]]]
    out += [math.nan] * (s.n_mesh * nh) if m is None else m.harmonics.ravel().tolist()
    out += [math.nan] * (s.n_dof * nh) if rec.rotation is None else rec.rotation.ravel().tolist()
    return out
