"""Frequency-response driver: continuation or sweeps of a GearHarmonicBalance over an Omega
range, with Hill stability per point and bifurcations, written to files as it goes."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

import numpy as np

from .continuation import REACHED_END, Arclength, Point, correct, iter_sweep, refine_fold
from .fourier import resize
from .gear_problem import GearHarmonicBalance
from .options import MODES, ContinuationOptions, HarmonicOptions, NewtonOptions, check_range
from .output import PointRecord, record
from .stability import FOLD, Bifurcation, detect, floquet
from .threads import single_threaded_blas

UP, DOWN = 0, 1  # sweep branch indices


@dataclass(frozen=True)
class ResponseOptions:
    """omega_min / omega_max: dimensionless range (w / w_d). mode: 'continuation' (whole
    multivalued curve) or 'sweep' (natural-parameter stepping up then down, warm-started).
    sweep_step: Omega increment of a sweep. stability: run Hill's method per point."""

    omega_min: float = 0.1
    omega_max: float = 2.0
    mode: str = "continuation"
    sweep_step: float = 0.01
    stability: bool = True
    continuation: ContinuationOptions = field(default_factory=ContinuationOptions)
    newton: NewtonOptions = field(default_factory=NewtonOptions)

    def __post_init__(self) -> None:
        check_range(self.omega_min, self.omega_max, positive=True)
        if self.mode not in MODES:
            raise ValueError(f"unknown mode {self.mode!r}; choose from {', '.join(MODES)}")
        if not self.sweep_step > 0:
            raise ValueError(f"sweep_step must be positive, got {self.sweep_step}")

    def sweep_grid(self) -> np.ndarray:
        n = max(2, int(math.floor((self.omega_max - self.omega_min) / self.sweep_step + 1e-9)) + 1)
        return np.linspace(self.omega_min, self.omega_min + (n - 1) * self.sweep_step, n)


@dataclass(frozen=True, eq=False)
class FrequencyResponse:
    """points: every attempt, in computation order. bifurcations: per branch (continuation:
    folds, period doubling, Neimark-Sacker; sweep: the latter two). status / message: how the
    run ended (continuation: the branch end state, e.g. 'reached_end' or 'min_step')."""

    points: tuple[PointRecord, ...]
    bifurcations: tuple[Bifurcation, ...]
    status: str
    message: str

    def converged(self) -> list[PointRecord]:
        return [p for p in self.points if p.converged]

    def branch(self, index: int) -> list[PointRecord]:
        return [p for p in self.points if p.branch == index]


def frequency_response(
    problem: GearHarmonicBalance, options: ResponseOptions = ResponseOptions(),
    start: np.ndarray | None = None, start_omega: float | None = None,
    on_point: Callable[[PointRecord], None] | None = None,
) -> FrequencyResponse:  # fmt: skip
    """Trace the response. ``start`` (scaled unknowns, e.g. from ``from_time_signal``) at
    ``start_omega`` hops onto a given branch; by default the static state at omega_min.
    Dense linear algebra runs single-threaded (see ``threads``)."""
    with single_threaded_blas():
        return _frequency_response(problem, options, start, start_omega, on_point)


def _frequency_response(
    problem: GearHarmonicBalance, options: ResponseOptions, start: np.ndarray | None,
    start_omega: float | None, on_point: Callable[[PointRecord], None] | None,
) -> FrequencyResponse:  # fmt: skip
    x0 = _default_start(problem, options) if start is None else np.asarray(start, dtype=float)
    lam0 = options.omega_min if start_omega is None else float(start_omega)
    records: list[PointRecord] = []
    raw: list[Point] = []

    def keep(pt: Point, branch: int) -> None:
        stab = floquet(problem.hill_matrices(pt.x, pt.lam)) if (options.stability and pt.converged) else None
        rec = record(problem, pt, stab, branch)
        records.append(rec)
        raw.append(pt)
        if on_point is not None:
            on_point(rec)

    bifs: list[Bifurcation] = []
    if options.mode == "continuation":
        statuses = []
        # from a point inside the range, trace both ways so the whole branch is covered
        directions = (1,) if start is None else (1, -1)
        for branch, direction in enumerate(directions):
            cont = Arclength(problem, x0, lam0, (options.omega_min, options.omega_max),
                             options.continuation, direction)  # fmt: skip
            n0 = len(records)
            for pt in _skip_first(cont, branch > 0):
                keep(pt, branch)
            statuses.append((cont.status, cont.message))
            bifs += [_refined(problem, b, raw, options) for b in _bifurcations(records[n0:], raw[n0:], n0)]
        bad = [s for s in statuses if s[0] != REACHED_END]
        status, message = bad[0] if bad else statuses[0]
        return FrequencyResponse(tuple(records), tuple(bifs), status, message)
    grid = options.sweep_grid()
    accept = (lambda x, lam: floquet(problem.hill_matrices(x, lam)).stable) if options.stability else None
    x_start = x0
    for branch, lams in ((UP, grid), (DOWN, grid[::-1])):
        n0 = len(records)
        # the down sweep starts where the up sweep ended, as a physical sweep would
        for pt in iter_sweep(
            problem, x_start, lams, options.newton, jump=options.continuation, accept=accept
        ):
            keep(pt, branch)
            x_start = pt.x if pt.converged else x_start
        bifs += _bifurcations(records[n0:], raw[n0:], n0, with_folds=False)
    failed = sum(not r.converged for r in records)
    status = "ok" if not failed else "some_points_failed"
    return FrequencyResponse(tuple(records), tuple(bifs), status, f"{failed} of {len(records)} points failed")


def _default_start(problem: GearHarmonicBalance, options: ResponseOptions) -> np.ndarray:
    """Static state, improved by a single-harmonic solve at omega_min when H > 1: Newton from
    the bare static guess can fail where many harmonics and impacts interact."""
    if problem.harmonics == 1:
        return problem.static_guess()
    one = GearHarmonicBalance(problem.system, HarmonicOptions(harmonics=1))
    pt = correct(one, one.static_guess(), options.omega_min, options.newton)
    if not pt.converged:
        return problem.static_guess()
    return problem.pack(resize(one.coefficients(pt.x), problem.harmonics))


def _refined(
    problem: GearHarmonicBalance, b: Bifurcation, raw: list[Point], options: ResponseOptions
) -> Bifurcation:
    """Folds are localised by bisection along the branch (the parabola estimate is only a start)."""
    if b.kind != FOLD or b.index + 1 >= len(raw):
        return b
    return Bifurcation(
        FOLD, refine_fold(problem, raw[b.index], raw[b.index + 1], options.continuation), b.index
    )


def _skip_first(points: Iterator[Point], skip: bool) -> Iterator[Point]:
    """The second direction starts from the same corrected point: do not store it twice."""
    for i, pt in enumerate(points):
        if i == 0 and skip:
            continue
        yield pt


def _bifurcations(
    recs: list[PointRecord], pts: list[Point], offset: int, with_folds: bool = True
) -> list[Bifurcation]:
    ok = [i for i, r in enumerate(recs) if r.converged]
    if len(ok) < 2:
        return []
    tangents = [pts[i].tangent for i in ok] if with_folds else None
    arcs = [pts[i].arclength for i in ok] if with_folds else None
    stab = [recs[i].stability for i in ok]
    stab = stab if all(f is not None for f in stab) else []
    found = detect([recs[i].omega for i in ok], tangents, stab, arcs)
    return [Bifurcation(b.kind, b.lam, offset + ok[b.index]) for b in found]
