"""The harmonic-balance reference of a comparison, as typed results.

Two kinds of branches, all with Floquet stability and all ending by rule (points, not seconds):

- from the ends of the Omega range (and the period-doubling branches found on them);
- seeded by the FMU itself: every steady FMU point (period n <= ``max_period``) is corrected
  into the period-n harmonic balance from its own state (its projection). A projection that
  lies on no branch traced so far starts a new branch, traced both ways, so the branch a sweep
  was on is in the reference even where the global curve is a fold cascade.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import gearset
from harness.comparison.types import Bifurcation, HbmBranch, HbmPoint, HbmReference, Projection
from harness.hbm.branching import BranchStart
from harness.hbm.continuation import correct
from harness.hbm.fourier import resize
from harness.hbm.gear_problem import GearHarmonicBalance
from harness.hbm.options import ContinuationOptions, HarmonicOptions
from harness.hbm.output import summarise
from harness.hbm.solve import FrequencyResponse, ResponseOptions, frequency_response
from harness.hbm.stability import floquet
from harness.hbm.threads import single_threaded_blas


@dataclass(frozen=True)
class ReferenceSpec:
    """What the harmonic-balance reference traces, and its budget in points."""

    harmonics: int = 8
    """H per mesh frequency (a period-n branch gets n H base harmonics)."""
    max_points: int = 150
    """Points per branch traced from a range end."""
    seeded_points: int = 75
    """Points per branch traced from an FMU state."""
    max_seeded_branches: int = 8
    """Branches traced from FMU states, at most."""
    doublings: int = 0
    """Period-doubling levels followed from the range-end branches."""
    max_period: int = 4
    """FMU steady states of a longer period are not projected."""
    on_branch: float = 0.02
    """A projection lies on a traced branch when its rotation harmonics differ from the
    branch's (interpolated at its Omega, any time shift) by less than this fraction, -."""
    mesh: str = "s2b[1]"
    """The mesh whose amplitude is compared."""
    max_guess_branches: int = 0
    """Branches traced from guesses, at most (e.g. describing-function solutions where the
    FMU's motion is not periodic, so no FMU state can seed a branch)."""

    def __post_init__(self) -> None:
        problems = []
        if self.harmonics < 1:
            problems.append(f"harmonics = {self.harmonics}: must be >= 1")
        for name in ("max_points", "seeded_points", "max_period"):
            if getattr(self, name) < 1:
                problems.append(f"{name} = {getattr(self, name)}: must be >= 1")
        if self.max_seeded_branches < 0 or self.doublings < 0 or self.max_guess_branches < 0:
            problems.append("max_seeded_branches, max_guess_branches and doublings must be >= 0")
        if not 0 < self.on_branch < 1:
            problems.append(f"on_branch = {self.on_branch}: must lie in (0, 1)")
        if problems:
            from gearset.errors import ParameterError

            raise ParameterError(problems, "harmonic-balance reference")

    @classmethod
    def with_budget(cls, harmonics: int, max_points: int) -> ReferenceSpec:
        """The default reference with H = ``harmonics`` and ``max_points`` per branch from the
        range ends; a branch traced from an FMU state gets half that (it starts inside the range)."""
        return cls(harmonics=harmonics, max_points=max_points, seeded_points=max(1, max_points // 2))


@dataclass(frozen=True)
class Seed:
    """A steady FMU state: sweep direction and index, Omega, period n, and the model's state
    [q, q', phi] (SI) at the end of the point, on a whole mesh period."""

    direction: str
    index: int
    omega: float
    period: int
    state: tuple[float, ...]


class _Traced:
    """Branches traced so far, with the rotation harmonics needed to place a projection."""

    def __init__(self, mesh: int, b_d: float) -> None:
        self.mesh, self.b_d = mesh, b_d
        self.branches: list[HbmBranch] = []
        self.rotations: dict[int, list[np.ndarray]] = {}
        self.points = 0

    def add(self, result: FrequencyResponse) -> list[int]:
        """Add every branch of a response; return their new indices."""
        added = []
        for b in result.branches:
            index = len(self.branches)
            recs = [result.points[i] for i in b.records]
            pts = tuple(
                HbmPoint(
                    r.omega,
                    float(r.meshes.amplitude[self.mesh] / self.b_d),
                    None if r.stability is None else bool(r.stability.stable),
                    s,
                    float(r.meshes.minimum[self.mesh] / self.b_d),
                    float(r.meshes.maximum[self.mesh] / self.b_d),
                )
                for r, s in zip(recs, b.arclengths)
            )
            bifs = tuple(
                Bifurcation(f.kind, f.lam, f.arclength) for f in result.bifurcations if f.branch == b.index
            )
            self.branches.append(HbmBranch(index, b.period, b.origin, b.status, pts, bifs))
            self.rotations[index] = [r.rotation for r in recs]
            self.points += len(recs)
            added.append(index)
        return added

    def locate(
        self, problem: GearHarmonicBalance, x: np.ndarray, omega: float, tol: float
    ) -> tuple[int, float] | None:
        """(branch, arclength) of a traced branch of the same period through solution x."""
        candidates = [problem.rotation_coefficients(y) for y in [x, *problem.images(x)]]
        scale = max(float(np.linalg.norm(candidates[0])), 1e-300)
        best = None
        for b in self.branches:
            if b.period != problem.period:
                continue
            rot = self.rotations[b.index]
            for k, (p, q) in enumerate(zip(b.points, b.points[1:])):
                lo, hi = sorted((p.omega, q.omega))
                if not (lo <= omega <= hi and hi > lo):
                    continue
                f = (omega - p.omega) / (q.omega - p.omega)
                on = rot[k] + f * (rot[k + 1] - rot[k])
                gap = min(float(np.linalg.norm(c - on)) for c in candidates) / scale
                if gap < tol and (best is None or gap < best[0]):
                    best = (gap, b.index, p.arclength + f * (q.arclength - p.arclength))
        return None if best is None else (best[1], best[2])


def run_reference(
    design,
    omega_min: float,
    omega_max: float,
    spec: ReferenceSpec = ReferenceSpec(),
    seeds: tuple[Seed, ...] = (),
    guesses: tuple[tuple[float, np.ndarray], ...] = (),
) -> HbmReference:
    """The reference for one design over [omega_min, omega_max] (see the module docstring).
    guesses: (Omega, rotation coefficients q, rad, n x (2h + 1) for any h) corrected into the
    balance after the seeds; one that lies on no traced branch starts a new one (at most
    ``spec.max_guess_branches``).
    All of it runs with one BLAS thread: a multithreaded BLAS sums in an order that depends on
    its thread count, so a seed's correction would differ in the last bits between a 2-core
    client, a Dask worker (one thread) and another machine."""
    with single_threaded_blas():
        return _reference(design, omega_min, omega_max, spec, seeds, guesses)


def _reference(
    design, omega_min: float, omega_max: float, spec: ReferenceSpec, seeds, guesses=()
) -> HbmReference:
    system = gearset.assemble(design.network())
    base = GearHarmonicBalance(system, HarmonicOptions(harmonics=spec.harmonics))
    traced = _Traced(system.mesh_index(spec.mesh), base.scales.length)
    global_options = ResponseOptions(
        omega_min,
        omega_max,
        locate_doublings=spec.doublings > 0,
        doublings=spec.doublings,
        max_branches=2 + 2 * spec.doublings,
        continuation=ContinuationOptions(max_points=spec.max_points),
    )
    traced.add(frequency_response(base, global_options))
    seeded_options = ResponseOptions(
        omega_min,
        omega_max,
        max_branches=1,
        locate_doublings=False,
        continuation=ContinuationOptions(max_points=spec.seeded_points),
    )
    problems = {1: base}
    projections, seeded, skipped = [], 0, 0
    for seed in sorted(seeds, key=lambda s: (s.direction, s.index)):
        if seed.period > spec.max_period:
            skipped += 1
            continue
        problem = problems.setdefault(seed.period, base.with_period(seed.period))
        pt = correct(problem, seed_unknowns(problem, seed), seed.omega)
        if not pt.converged:
            projections.append(Projection(seed.direction, seed.index, seed.omega, seed.period, False))
            continue
        place = traced.locate(problem, pt.x, seed.omega, spec.on_branch)
        if place is None and seeded < spec.max_seeded_branches:
            start = BranchStart(
                problem,
                pt.x,
                seed.omega,
                None,
                1,
                f"FMU {seed.direction} sweep point at Omega {seed.omega:g}",
            )
            index = traced.add(frequency_response(problem, seeded_options, start=start))[0]
            seeded += 1
            place = (index, 0.0)
        amplitude = summarise(problem, pt.x, seed.omega).amplitude[traced.mesh] / traced.b_d
        stable = bool(floquet(problem.monodromy(pt.x, seed.omega)).stable)
        branch, arclength = place if place is not None else (None, math.nan)
        projections.append(
            Projection(
                seed.direction,
                seed.index,
                seed.omega,
                seed.period,
                True,
                float(amplitude),
                stable,
                branch,
                arclength,
            )
        )
    guessed = 0
    for omega, rotation in guesses:
        if guessed >= spec.max_guess_branches:
            break
        elastic = np.linalg.lstsq(base.elastic_basis, np.atleast_2d(rotation), rcond=None)[0]
        pt = correct(base, base.pack(resize(elastic, base.harmonics)), float(omega))
        if not pt.converged or traced.locate(base, pt.x, float(omega), spec.on_branch) is not None:
            continue
        start = BranchStart(base, pt.x, float(omega), None, 1, f"a guess at Omega {float(omega):g}")
        traced.add(frequency_response(base, seeded_options, start=start))
        guessed += 1
    work = {
        "points": traced.points,
        "seeded_branches": seeded,
        "seeds": len(seeds),
        "seeds_above_max_period": skipped,
        "guessed_branches": guessed,
        "guesses": len(guesses),
    }
    return HbmReference(spec.harmonics, tuple(traced.branches), tuple(projections), work)


def seed_unknowns(problem: GearHarmonicBalance, seed: Seed) -> np.ndarray:
    """Harmonic-balance unknowns of a seed: the model integrated with the kernel from its state
    to the next whole mesh period (phase a multiple of 2 pi, where the balance's phase 0 is),
    then over ``period`` mesh periods, sampled uniformly and projected on the harmonics."""
    sim = problem.simulator
    w = problem.mesh_frequency(seed.omega)
    samples = problem.basis.samples
    per_step = max(1, math.ceil(problem.period_seconds(seed.omega) / samples / sim.max_step(w)))
    dt = problem.period_seconds(seed.omega) / (samples * per_step)
    y = np.array(seed.state, dtype=float)
    # the mesh phase advances at w (prescribed mode): run the rest of the current mesh period
    lag = (-y[-1]) % (2.0 * math.pi) / w
    if lag > 1e-12 * problem.period_seconds(seed.omega):
        n = max(1, math.ceil(lag / sim.max_step(w)))
        y, _ = sim.advance(y, 0.0, n, lag / n, w)
    y[-1] = 0.0  # a multiple of 2 pi up to rounding: the excitation repeats from here
    _, rec = sim.advance(y, 0.0, samples * per_step, dt, w, record_every=per_step)
    return problem.from_time_signal(rec[:-1, : problem.system.n_dof])


def branch_table(reference: HbmReference) -> dict[str, np.ndarray]:
    """The reference's branch points as CSV columns: branch, period, omega, amplitude (b_d),
    stable (1/0, NaN if not computed), arclength."""
    rows = [
        (
            b.index,
            b.period,
            p.omega,
            p.amplitude,
            np.nan if p.stable is None else float(p.stable),
            p.arclength,
        )
        for b in reference.branches
        for p in b.points
    ]
    names = ("branch", "period", "omega", "amplitude", "stable", "arclength")
    return {n: np.array([r[i] for r in rows], dtype=float) for i, n in enumerate(names)}
