"""Period-n branches: branch switching at a period doubling, and starts from a simulated
period-n steady state.

At a period doubling of a period-n branch a real Floquet multiplier crosses -1. In the harmonic
balance of period 2n the period-n solutions are solutions too (they lack the odd base
harmonics), and the Jacobian block of those odd harmonics turns singular there: its null vector
is the direction of the period-2n branch, which continuation then follows from the branch point.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from harness.hbm.continuation import Point, localise_on_arclength
from harness.hbm.gear_problem import GearHarmonicBalance
from harness.hbm.options import ContinuationOptions
from harness.hbm.stability import floquet


@dataclass(frozen=True, eq=False)
class BranchStart:
    """Where a branch begins. problem: its harmonic balance (period n). x, lam: a (near)
    solution of it. tangent: the direction to leave along (None: the tangent there, oriented
    by ``directions``: +1 towards increasing lam, -1 decreasing, both for an interior start).
    parent: period of the solutions whose symmetry the branch breaks. origin: how it was found."""

    problem: GearHarmonicBalance
    x: np.ndarray
    lam: float
    tangent: np.ndarray | None
    parent: int
    origin: str
    directions: tuple[int, ...] = (1, -1)


def doubling_multiplier(problem: GearHarmonicBalance, x: np.ndarray, lam: float) -> float:
    """log |mu| of the real negative Floquet multiplier of largest modulus (-inf if none)."""
    mu = floquet(problem.monodromy(x, lam)).multipliers
    neg = mu[(np.abs(mu.imag) <= 1e-9 * np.abs(mu)) & (mu.real < 0)]
    return float(np.log(np.abs(neg).max())) if neg.size else -math.inf


def locate_period_doubling(
    problem: GearHarmonicBalance,
    before: Point,
    after: Point,
    options: ContinuationOptions,
    iterations: int = 6,
) -> Point:
    """The point between two branch points where the real negative multiplier has modulus 1
    (log |mu_-| changes sign)."""

    def log_modulus(z: np.ndarray, _tangent: np.ndarray) -> float:
        return doubling_multiplier(problem, z[:-1], z[-1])

    return localise_on_arclength(problem, before, after, log_modulus, options, iterations, tolerance=1e-8)


def switch_at_doubling(problem: GearHarmonicBalance, point: Point) -> BranchStart:
    """The period-2n branch leaving the period-n solution ``point`` (a period doubling):
    the null vector of the odd-harmonic Jacobian block of the period-2n balance."""
    doubled = problem.with_period(2 * problem.period)
    x2 = doubled.convert(point.x, problem)
    mask = doubled.subharmonic_mask(parent=problem.period)
    jac = doubled.linearise(x2, point.lam).jacobian
    odd = jac[np.ix_(mask, mask)]
    direction = np.zeros(doubled.size + 1)
    direction[:-1][mask] = np.linalg.svd(odd)[2][-1]
    origin = f"period doubling at {point.lam:.6g}"
    return BranchStart(doubled, x2, point.lam, direction, problem.period, origin, (1,))


@dataclass(frozen=True, eq=False)
class SimulatedState:
    """A steady state found by time integration. rotations: q (samples x n, rad) over exactly
    ``period`` mesh periods from mesh phase 0; deflection: the mesh deflections there (samples x
    n_mesh, m). spread: largest change of the deflections sampled once
    per ``period`` mesh periods over the last ``checks`` repetitions, relative to the deflection
    amplitude (0 for an exactly period-n motion). state: the kernel state at the end."""

    rotations: np.ndarray
    deflection: np.ndarray
    period: int
    spread: float
    state: np.ndarray


def simulate_steady_state(
    problem: GearHarmonicBalance,
    omega: float,
    period: int,
    settle_periods: int = 400,
    checks: int = 8,
    y0: np.ndarray | None = None,
    samples_per_period: int = 256,
) -> SimulatedState:
    """Integrate the model with its kernel at Omega for ``settle_periods`` mesh periods (from
    static equilibrium, or ``y0``), then record ``checks`` repetitions of ``period`` periods."""
    sim = problem.simulator
    w = problem.mesh_frequency(omega)
    bound = sim.max_step(w)
    per = max(samples_per_period, math.ceil(2 * math.pi / w / bound))
    dt = 2 * math.pi / w / per
    y = sim.static_state() if y0 is None else np.array(y0, dtype=float)
    y[-1] = 0.0
    y, _ = sim.advance(y, 0.0, settle_periods * per, dt, w)
    y[-1] = 0.0  # whole periods elapsed: the phase restarts at 0 (same excitation)
    y, rec = sim.advance(y, 0.0, checks * period * per, dt, w, record_every=1)
    n = problem.system.n_dof
    delta = sim.mesh_history(rec, w)[0]
    spread = float(np.ptp(delta[:: period * per], axis=0).max() / max(float(np.ptp(delta)), 1e-300))
    last = slice(-period * per - 1, -1)
    return SimulatedState(rec[last, :n], delta[last], period, spread, y)


def start_from_simulation(
    problem: GearHarmonicBalance,
    omega: float,
    period: int,
    settle_periods: int = 400,
    y0: np.ndarray | None = None,
) -> tuple[BranchStart, SimulatedState]:
    """A period-``period`` branch start at Omega from the simulated steady state (the caller
    checks ``SimulatedState.spread`` to see whether the motion is period-n at all)."""
    target = problem.with_period(period)
    sim = simulate_steady_state(target, omega, period, settle_periods, y0=y0)
    x0 = target.from_time_signal(sim.rotations)
    origin = f"time integration at {omega:.6g} (period-{period}, spread {sim.spread:.2g})"
    return BranchStart(target, x0, float(omega), None, 1, origin), sim
