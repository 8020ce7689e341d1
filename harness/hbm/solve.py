"""Frequency-response driver: continuation or sweeps of a GearHarmonicBalance over an Omega
range, with Floquet stability per point, bifurcations and the period-doubling branches,
handed to a callback point by point (the CLI writes them to files as it goes)."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from harness.hbm.branching import (
    BranchStart,
    locate_period_doubling,
    simulate_steady_state,
    switch_at_doubling,
)
from harness.hbm.continuation import (
    CLOSED,
    REACHED_END,
    REJOINED,
    START_FAILED,
    Arclength,
    Point,
    correct,
    iter_sweep,
    refine_fold,
)
from harness.hbm.fourier import resize
from harness.hbm.gear_problem import GearHarmonicBalance
from harness.hbm.options import MODES, ContinuationOptions, HarmonicOptions, NewtonOptions, range_problems
from harness.hbm.output import PointRecord, record
from harness.hbm.stability import FOLD, PERIOD_DOUBLING, Bifurcation, detect, floquet
from harness.hbm.threads import single_threaded_blas

UP, DOWN = 0, 1  # sweep branch indices


@dataclass(frozen=True)
class ResponseOptions:
    """omega_min / omega_max: dimensionless range (w / w_d). mode: 'continuation' (whole
    multivalued curve) or 'sweep' (natural-parameter stepping up then down, warm-started).
    sweep_step: Omega increment of a sweep. stability: Floquet multipliers per point.
    doublings: levels of period-doubling cascade to follow in continuation mode (0: none; 1:
    switch onto the period-2 branch at every period doubling of a period-1 branch; 2: also
    period 4 from period 2, ...). Needs stability. locate_doublings: localise each period
    doubling on the branch (always when following them; otherwise the crossing of -1 is
    interpolated between the two points around it). max_branches: at most this many branches in
    all (the first included): with ``continuation.max_points`` a budget in points that makes the
    run end by rule."""

    omega_min: float = 0.1
    omega_max: float = 2.0
    mode: str = "continuation"
    sweep_step: float = 0.01
    stability: bool = True
    doublings: int = 0
    locate_doublings: bool = True
    max_branches: int = 8
    continuation: ContinuationOptions = field(default_factory=ContinuationOptions)
    newton: NewtonOptions = field(default_factory=NewtonOptions)

    def __post_init__(self) -> None:
        problems = range_problems(self.omega_min, self.omega_max, positive=True)
        if self.mode not in MODES:
            problems.append(f"mode = {self.mode!r}: choose from {', '.join(MODES)}")
        if not self.sweep_step > 0:
            problems.append(f"sweep_step = {self.sweep_step}: must be positive")
        if self.doublings < 0:
            problems.append(f"doublings = {self.doublings}: must be >= 0")
        if self.max_branches < 1:
            problems.append(f"max_branches = {self.max_branches}: must be >= 1")
        if self.doublings and not self.locate_doublings:
            problems.append(f"doublings = {self.doublings}: following them needs locate_doublings")
        if self.doublings and not self.stability:
            problems.append(f"doublings = {self.doublings}: following them needs stability (the multipliers)")
        if problems:
            from gearset.errors import ParameterError

            raise ParameterError(problems, "frequency-response options")

    def sweep_grid(self) -> np.ndarray:
        n = max(2, int(math.floor((self.omega_max - self.omega_min) / self.sweep_step + 1e-9)) + 1)
        return np.linspace(self.omega_min, self.omega_min + (n - 1) * self.sweep_step, n)


@dataclass(frozen=True)
class BranchSummary:
    """One traced branch: index, period, how it started and how it ended. records: indices of
    its points in ``FrequencyResponse.points`` in arclength order, and arclengths: theirs
    (signed, 0 at the start, negative on the way back from an interior start)."""

    index: int
    period: int
    origin: str
    status: str
    message: str
    points: int
    records: tuple[int, ...] = ()
    arclengths: tuple[float, ...] = ()


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """points: every attempt, in computation order. bifurcations: per branch (continuation:
    folds, period doubling, Neimark-Sacker; sweep: the latter two). status / message: how the
    first branch ended (continuation: e.g. 'reached_end', 'closed' or 'min_step'); branches:
    every branch traced."""

    points: tuple[PointRecord, ...]
    bifurcations: tuple[Bifurcation, ...]
    status: str
    message: str
    branches: tuple[BranchSummary, ...] = ()

    def converged(self) -> list[PointRecord]:
        return [p for p in self.points if p.converged]

    def branch(self, index: int) -> list[PointRecord]:
        return [p for p in self.points if p.branch == index]


def frequency_response(
    problem: GearHarmonicBalance,
    options: ResponseOptions = ResponseOptions(),
    start: np.ndarray | BranchStart | None = None,
    start_omega: float | None = None,
    on_point: Callable[[PointRecord], None] | None = None,
) -> FrequencyResponse:
    """Trace the response. ``start`` (scaled unknowns, e.g. from ``from_time_signal``) at
    ``start_omega`` hops onto a given branch, traced both ways; a ``BranchStart`` (e.g. from a
    simulated period-n state) carries its own problem and Omega. By default the static state at
    omega_min. Dense linear algebra runs single-threaded (see ``threads``)."""
    if problem.method == "df" and options.doublings:
        raise ValueError(
            "the describing-function method has period-1 solutions only: it cannot follow period "
            f"doublings (doublings = {options.doublings}; use 0)"
        )
    with single_threaded_blas():
        return _Tracer(problem, options, on_point).run(start, start_omega)


class _Tracer:
    """Traces branches one after another, numbering them, and switches at period doublings."""

    def __init__(
        self,
        problem: GearHarmonicBalance,
        options: ResponseOptions,
        on_point: Callable[[PointRecord], None] | None,
    ) -> None:
        self.problem, self.options, self.on_point = problem, options, on_point
        self.records: list[PointRecord] = []
        self.bifurcations: list[Bifurcation] = []
        self.branches: list[BranchSummary] = []
        self.rejoined: list[tuple[int, float, float]] = []  # (period, lam range of the last step)

    def keep(self, problem: GearHarmonicBalance, pt: Point, branch: int) -> PointRecord:
        stab = floquet(problem.monodromy(pt.x, pt.lam)) if (self.options.stability and pt.converged) else None
        rec = record(problem, pt, stab, branch)
        self.records.append(rec)
        if self.on_point is not None:
            self.on_point(rec)
        return rec

    def run(self, start: np.ndarray | BranchStart | None, start_omega: float | None) -> FrequencyResponse:
        opt, problem = self.options, self.problem
        if opt.mode == "sweep":
            return self._sweeps(start)
        if isinstance(start, BranchStart):
            starts = [start]
        elif start is None:
            starts = [self._bound_start(opt.omega_min, 1)]
        else:
            lam0 = opt.omega_min if start_omega is None else float(start_omega)
            starts = [BranchStart(problem, np.asarray(start, dtype=float), lam0, None, 1, "given start")]
        pending = [(b, 0) for b in starts]
        while pending and len(self.branches) < opt.max_branches:
            begin, level = pending.pop(0)
            if _covered(begin, self.rejoined):
                continue
            found = self._trace(begin)
            if level < opt.doublings:
                pending += [(b, level + 1) for b in found]
            if start is None and len(self.branches) == 1 and not self._reached(opt.omega_max):
                # the branch from omega_min closed or turned back: trace down from omega_max too
                pending.insert(0, (self._bound_start(opt.omega_max, -1), 0))
        first_branch = self.branches[0]
        return FrequencyResponse(
            tuple(self.records),
            tuple(self.bifurcations),
            first_branch.status,
            first_branch.message,
            tuple(self.branches),
        )

    def _bound_start(self, omega: float, direction: int) -> BranchStart:
        where = "omega_min" if direction > 0 else "omega_max"
        x0 = _default_start(self.problem, omega, self.options.newton)
        return BranchStart(self.problem, x0, omega, None, 1, f"static state at {where}", (direction,))

    def _reached(self, omega: float) -> bool:
        return any(
            r.converged and r.period == 1 and abs(r.omega - omega) <= 1e-12 * abs(omega) for r in self.records
        )

    def _trace(self, begin: BranchStart) -> list[BranchStart]:
        """Trace one branch (both ways from an interior start); return the period-doubling
        branch starts found on it."""
        opt, prob = self.options, begin.problem
        index = len(self.branches)
        mask = prob.subharmonic_mask(begin.parent) if prob.period > 1 else None
        symmetry = (lambda x: x[mask]) if mask is not None else None  # noqa: E731
        equivalents = prob.images(begin.x) if begin.tangent is None else []
        statuses: list[tuple[str, str]] = []
        parts: list[tuple[list[Point], list[int]]] = []
        for k, direction in enumerate(begin.directions):
            cont = Arclength(
                prob,
                begin.x,
                begin.lam,
                (opt.omega_min, opt.omega_max),
                opt.continuation,
                direction,
                start_tangent=begin.tangent,
                equivalents=equivalents,
                symmetry_breaking=symmetry,
            )
            part, where = [], []
            for i, pt in enumerate(cont):
                if i == 0 and (k > 0 or begin.tangent is not None):
                    continue  # the way back starts from the same point; a switch point is not new
                self.keep(prob, pt, index)
                part.append(pt)
                where.append(len(self.records) - 1)
            statuses.append((cont.status, cont.message))
            parts.append((part, where))
            if cont.status == REJOINED and cont.last_step is not None:
                self.rejoined.append((prob.period, *sorted(z[-1] for z in cont.last_step)))
            if cont.status in (CLOSED, START_FAILED):
                break
        raw, where = parts[0]
        if len(parts) == 2:  # in arclength order along the first way: the way back reversed first
            back = [dataclasses.replace(p, tangent=-p.tangent, arclength=-p.arclength) for p in parts[1][0]]
            raw, where = back[::-1] + raw, parts[1][1][::-1] + where
        bad = [st for st in statuses if st[0] != REACHED_END]
        status, message = bad[0] if bad else statuses[0]
        self.branches.append(
            BranchSummary(
                index,
                prob.period,
                begin.origin,
                status,
                message,
                len(raw),
                tuple(where),
                tuple(p.arclength for p in raw),
            )
        )
        recs = [self.records[i] for i in where]
        out, seen = [], []
        for b in _bifurcations(recs, raw, 0):
            i = b.index
            if b.kind == FOLD and i + 1 < len(raw):
                b = Bifurcation(FOLD, refine_fold(prob, raw[i], raw[i + 1], opt.continuation), i)
            elif b.kind == PERIOD_DOUBLING and i + 1 < len(raw) and opt.locate_doublings:
                at = locate_period_doubling(prob, raw[i], raw[i + 1], opt.continuation)
                b = Bifurcation(PERIOD_DOUBLING, at.lam, i)
                if opt.doublings:
                    out.append(switch_at_doubling(prob, at))
            # two crossings localised onto one point (a fold pair closer than the corrector's
            # accuracy) are one bifurcation, recorded once
            if any(k == b.kind and abs(lam - b.lam) <= 1e-9 * max(1.0, abs(lam)) for k, lam in seen):
                continue
            seen.append((b.kind, b.lam))
            self.bifurcations.append(
                Bifurcation(b.kind, b.lam, where[b.index], index, prob.period, raw[b.index].arclength)
            )
        return out

    def _sweeps(self, start: np.ndarray | BranchStart | None) -> FrequencyResponse:
        opt, problem = self.options, self.problem
        grid = opt.sweep_grid()
        accept = (lambda x, lam: floquet(problem.monodromy(x, lam)).stable) if opt.stability else None
        x_start = (
            _default_start(problem, opt.omega_min, opt.newton)
            if start is None
            else np.asarray(start, dtype=float)
        )
        raw: list[Point] = []
        for branch, lams in ((UP, grid), (DOWN, grid[::-1])):
            n0 = len(self.records)
            # the down sweep starts where the up sweep ended, as a physical sweep would
            for pt in iter_sweep(problem, x_start, lams, opt.newton, jump=opt.continuation, accept=accept):
                self.keep(problem, pt, branch)
                raw.append(pt)
                x_start = pt.x if pt.converged else x_start
            self.bifurcations.extend(_bifurcations(self.records[n0:], raw[n0:], n0, with_folds=False))
        failed = sum(not r.converged for r in self.records)
        status = "ok" if not failed else "some_points_failed"
        return FrequencyResponse(
            tuple(self.records),
            tuple(self.bifurcations),
            status,
            f"{failed} of {len(self.records)} points failed",
        )


def _covered(start: BranchStart, rejoined: list[tuple[int, float, float]]) -> bool:
    """A period doubling where an already traced doubled branch came back: the same branch.
    (The doubled branch rejoins where its harmonic balance is singular, which differs from the
    multiplier's crossing of -1 by the truncation error: hence the tolerance.)"""
    tol = 1e-3 * max(1.0, abs(start.lam))
    return any(p == start.problem.period and lo - tol <= start.lam <= hi + tol for p, lo, hi in rejoined)


def _default_start(problem: GearHarmonicBalance, omega: float, newton: NewtonOptions) -> np.ndarray:
    """A solution guess at Omega: the static state, improved by a single-harmonic solve when
    H > 1 (Newton from the bare static guess can fail where many harmonics and impacts
    interact), or else the harmonics of a simulated steady state."""
    guess = problem.static_guess()
    if problem.harmonics > 1:
        one = GearHarmonicBalance(problem.system, HarmonicOptions(harmonics=1))
        pt = correct(one, one.static_guess(), omega, newton)
        if pt.converged:
            guess = problem.pack(resize(one.coefficients(pt.x), problem.harmonics))
    if correct(problem, guess, omega, newton).converged:
        return guess
    return problem.from_time_signal(simulate_steady_state(problem, omega, 1).rotations)


def _bifurcations(
    recs: list[PointRecord], pts: list[Point], offset: int, with_folds: bool = True
) -> list[Bifurcation]:
    """Bifurcations between consecutive converged points, one record per crossing."""
    ok = [i for i, r in enumerate(recs) if r.converged]
    if len(ok) < 2:
        return []
    tangents = [pts[i].tangent for i in ok] if with_folds else None
    arcs = [pts[i].arclength for i in ok] if with_folds else None
    stab = [recs[i].stability for i in ok]
    stab = stab if all(f is not None for f in stab) else []
    found = detect([recs[i].omega for i in ok], tangents, stab, arcs)
    return [Bifurcation(b.kind, b.lam, offset + ok[b.index]) for b in found]
