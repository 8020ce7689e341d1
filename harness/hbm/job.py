"""A harmonic-balance run of one design: its options from plain values (every problem listed),
the frequency response written point by point (``hbm.csv``, ``hbm_period<n>.csv``) with its
metadata (``hbm.json``), and a summary of what was traced."""

from __future__ import annotations

import dataclasses
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from harness.hbm.options import ContinuationOptions, HarmonicOptions, NewtonOptions
from harness.hbm.solve import ResponseOptions


@dataclass(frozen=True)
class HbmRun:
    """harmonic / response: the solver's options. start_omega: Omega of a time-integrated
    steady state to start from (None: from the static state at the range ends), of period
    start_period (mesh periods)."""

    harmonic: HarmonicOptions
    response: ResponseOptions
    start_omega: float | None = None
    start_period: int = 1


def _collect(problems: list[str], make):
    """``make()``, or None with its problems added to ``problems``."""
    from gearset.errors import ParameterError

    try:
        return make()
    except ParameterError as exc:
        problems.extend(exc.problems)
        return None


def hbm_run(
    method: str = "aft",
    harmonics: int | None = None,
    samples: int | None = None,
    corrector: str = "newton",
    omega_min: float = 0.1,
    omega_max: float = 2.0,
    mode: str = "continuation",
    sweep_step: float = 0.01,
    step: float = 0.02,
    max_step: float = 20.0,
    target_angle: float = 0.12,
    max_omega_step: float = 0.02,
    max_points: int = 400,
    max_branches: int = 4,
    doublings: int | None = None,
    stability: bool = True,
    start_omega: float | None = None,
    start_period: int = 1,
) -> HbmRun:
    """The run's options from plain values: harmonics default to 10 (aft) or 1 (df), doublings
    to 1 (aft) or 0 (df, period-1 solutions only; none without stability). Raises
    ParameterError listing every problem."""
    from gearset.errors import ParameterError

    problems: list[str] = []
    h = harmonics if harmonics is not None else (1 if method == "df" else 10)
    levels = doublings if doublings is not None else (0 if method == "df" else 1)
    if method == "df" and levels:
        problems.append(
            f"doublings = {levels}: the describing-function method has period-1 solutions only "
            "(use doublings 0, or method aft)"
        )
    harmonic = _collect(problems, lambda: HarmonicOptions(method=method, harmonics=h, samples=samples))
    newton = _collect(problems, lambda: NewtonOptions(method=corrector))
    arc = dict(step=step, max_step=max_step, max_points=max_points, target_angle=target_angle)
    corrector_12 = dataclasses.replace(newton or NewtonOptions(), max_iterations=12)
    cont = _collect(
        problems, lambda: ContinuationOptions(**arc, max_parameter_step=max_omega_step, newton=corrector_12)
    )
    span = dict(omega_min=omega_min, omega_max=omega_max, mode=mode, sweep_step=sweep_step)
    budget = dict(doublings=levels if stability else 0, max_branches=max_branches, stability=stability)
    response = _collect(
        problems,
        lambda: ResponseOptions(
            **span, **budget, continuation=cont or ContinuationOptions(), newton=newton or NewtonOptions()
        ),
    )
    if start_period < 1:
        problems.append(f"start_period = {start_period}: must be >= 1")
    if start_omega is not None and not omega_min <= start_omega <= omega_max:
        problems.append(f"start_omega = {start_omega}: outside [{omega_min}, {omega_max}]")
    if problems:
        raise ParameterError(problems, "harmonic-balance run")
    return HbmRun(harmonic, response, start_omega, start_period)


def describe(run: HbmRun) -> str:
    """One line of what the run will do."""
    harmonic, response = run.harmonic, run.response
    cont = response.continuation
    what = f"{harmonic.method} H = {harmonic.harmonics}" + (
        f", N = {harmonic.n_samples} samples per mesh period" if harmonic.method == "aft" else ""
    )
    stab = "Floquet stability per point" if response.stability else "no stability"
    if response.mode == "sweep":
        return f"hbm: {what}, {stab}; sweeps up and down Omega {response.omega_min:g}..{response.omega_max:g}"
    start = "from the static state at Omega_min (and Omega_max if the first branch does not reach it)"
    if run.start_omega is not None:
        start = (
            f"from a time-integrated period-{run.start_period} steady state at Omega = {run.start_omega:g}"
        )
    return (
        f"hbm: {what}, {stab}; {start}; Omega {response.omega_min:g}..{response.omega_max:g}; budget "
        f"{cont.max_points} points per branch, {response.max_branches} branches, "
        f"{response.doublings} period-doubling level(s). A branch ends at the range, on closing on "
        "itself, on rejoining its parent, or at the budget; each point is written as it is found."
    )


def covered(result, period: int) -> list[list[float]]:
    """The Omega intervals the branches of one period cover (their union, ascending)."""
    from harness.intervals import merge

    return merge(
        (min(om), max(om))
        for b in result.branches
        if b.period == period and (om := [p.omega for p in result.branch(b.index) if p.converged])
    )


class _PointFiles:
    """The run's CSV files, one per period (hbm.csv, hbm_period<n>.csv), each opened when its
    first point arrives."""

    def __init__(self, out: Path, problem) -> None:
        self.out, self.problems, self.files = out, {1: problem}, {}

    def append(self, rec) -> None:
        from harness.hbm.output import column_names, row
        from harness.results import CsvAppender

        period = rec.period
        if period not in self.files:
            problem = self.problems.setdefault(period, self.problems[1].with_period(period))
            name = "hbm.csv" if period == 1 else f"hbm_period{period}.csv"
            self.files[period] = CsvAppender(self.out / name, column_names(problem))
        self.files[period].append(row(self.problems[period], rec))

    def paths(self) -> list[str]:
        return sorted(str(f.path) for f in self.files.values())


def _metadata(harmonic, response, problem) -> dict[str, Any]:
    """What hbm.json says of the run besides its result."""
    from harness.hbm.output import REGIME_CODES

    return {
        "harmonic_balance": dataclasses.asdict(harmonic) | {"samples": harmonic.n_samples},
        "response": dataclasses.asdict(response),
        "units": {
            "omega": "w / w_d",
            "length_scale_m": problem.scales.length,
            "frequency_scale_rad_per_s": problem.scales.frequency,
            "mesh": "m",
            "q": "rad",
        },
        "regime_codes": REGIME_CODES,
        "layout": "per coordinate [a0, a1, b1, ..., aK, bK] in the base phase theta = w t / period: "
        "x = a0 + sum a_k cos(k theta) + b_k sin(k theta); files hbm_period<n>.csv hold "
        "period-n branches",
    }


def _summary(result, branches: list[dict], files: list[str], elapsed: float) -> dict[str, Any]:
    """The run's summary: branches, points, Omega covered per period, bifurcations, files."""
    counts: dict[str, int] = {}
    for b in result.bifurcations:
        key = f"{b.kind} (period {b.period})"
        counts[key] = counts.get(key, 0) + 1
    return {
        "branches": [{k: b[k] for k in ("index", "period", "origin", "status", "points")} for b in branches],
        "points": len(result.points),
        "omega_covered": {
            f"period {n}": covered(result, n) for n in sorted({b.period for b in result.branches})
        },
        "bifurcations": counts,
        "elapsed_s": round(elapsed, 3),
        "files": files,
        "status": result.status,
    }


def run_hbm(design, run: HbmRun, out: str | Path, log: TextIO | None = None) -> dict[str, Any]:
    """Trace the design's frequency response, writing every point as it is found; returns the
    summary (branches, points, Omega covered per period, bifurcations, files, status)."""
    import gearset
    from harness.hbm.branching import start_from_simulation
    from harness.hbm.gear_problem import GearHarmonicBalance
    from harness.hbm.solve import frequency_response
    from harness.progress import Progress
    from harness.results import write_metadata

    log = log if log is not None else sys.stderr
    harmonic, response = run.harmonic, run.response
    problem = GearHarmonicBalance(gearset.assemble(design.network()), harmonic)
    print(describe(run), file=log)
    start = None
    if run.start_omega is not None:
        start, sim = start_from_simulation(problem, run.start_omega, run.start_period)
        print(
            f"hbm: time integration at Omega = {run.start_omega:g}: once-per-{run.start_period}-"
            f"period spread {sim.spread:.2g} (0 for an exactly period-{run.start_period} motion)",
            file=log,
        )
    out = Path(out)
    files = _PointFiles(out, problem)
    bar = Progress(response.continuation.max_points * response.max_branches, "HBM points (upper bound)")

    def on_point(rec) -> None:
        files.append(rec)
        bar.advance()

    meta = _metadata(harmonic, response, problem)
    write_metadata(out / "hbm.json", design, **meta, status="running")
    t0 = time.perf_counter()
    result = frequency_response(problem, response, start=start, on_point=on_point)
    bar.close()
    elapsed = time.perf_counter() - t0
    bifs = [
        {"kind": b.kind, "omega": b.lam, "branch": b.branch, "period": b.period, "after_point": b.index}
        for b in result.bifurcations
    ]
    branches = [
        {k: v for k, v in dataclasses.asdict(b).items() if k not in ("records", "arclengths")}
        for b in result.branches
    ]
    write_metadata(
        out / "hbm.json",
        design,
        **meta,
        status=result.status,
        message=result.message,
        points=len(result.points),
        converged=len(result.converged()),
        branches=branches,
        bifurcations=bifs,
        elapsed_s=elapsed,
    )
    return _summary(result, branches, files.paths() + [str(out / "hbm.json")], elapsed)
