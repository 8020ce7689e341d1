"""``python -m harness hbm``: frequency response of a design by harmonic balance.

Import-light: only argparse at import time; the solver is imported in ``run``.
"""

from __future__ import annotations

import argparse

#: Points per branch and branches in all: the default run's budget, counted in points.
DEFAULT_MAX_POINTS = 400
DEFAULT_MAX_BRANCHES = 4


def add_arguments(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("harmonic balance")
    g.add_argument(
        "--method", default="aft", help="aft (multi-harmonic) or df (paper's describing functions)"
    )
    g.add_argument(
        "--harmonics",
        type=int,
        default=None,
        help="H harmonics of the mesh frequency (default 10 for aft, 1 for df)",
    )
    g.add_argument(
        "--samples", type=int, default=None, help="AFT time samples per mesh period (default 32 H)"
    )
    g.add_argument("--corrector", default="newton", help="newton or broyden (paper's inverse update)")
    g.add_argument("--omega-min", type=float, default=0.1, help="dimensionless Omega_min")
    g.add_argument("--omega-max", type=float, default=2.0, help="dimensionless Omega_max")
    g.add_argument("--mode", default="continuation", help="continuation or sweep")
    g.add_argument("--sweep-step", type=float, default=0.01, help="Omega increment in sweep mode")
    g.add_argument("--step", type=float, default=0.02, help="initial arclength step (continuation)")
    g.add_argument("--max-step", type=float, default=20.0, help="largest arclength step (continuation)")
    g.add_argument(
        "--target-angle",
        type=float,
        default=0.12,
        help="tangent turn per step (rad) the step control aims at (continuation)",
    )
    g.add_argument("--max-omega-step", type=float, default=0.02, help="largest Omega change per step")
    g.add_argument("--max-points", type=int, default=DEFAULT_MAX_POINTS, help="points per branch at most")
    g.add_argument(
        "--max-branches",
        type=int,
        default=DEFAULT_MAX_BRANCHES,
        help="branches at most (from the range ends, period doublings, a start)",
    )
    g.add_argument(
        "--doublings",
        type=int,
        default=None,
        help="period-doubling levels to follow: 0 none, 1 period 2, 2 also period 4, ... (default 1 "
        "for aft; df has period-1 solutions only, so 0)",
    )
    g.add_argument(
        "--start-omega",
        type=float,
        default=None,
        help="start from a time-integrated steady state at this Omega (traced both ways)",
    )
    g.add_argument(
        "--start-period",
        type=int,
        default=1,
        help="the period (in mesh periods) of that steady state: 2 for a period-2 motion",
    )
    g.add_argument(
        "--no-stability", action="store_true", help="skip the Floquet stability (monodromy) per point"
    )
    g.add_argument("--out", default="results/hbm", help="output folder")


def _plan(harmonic, response, start: str) -> str:
    cont = response.continuation
    what = f"{harmonic.method} H = {harmonic.harmonics}" + (
        f", N = {harmonic.n_samples} samples per mesh period" if harmonic.method == "aft" else ""
    )
    stab = "Floquet stability per point" if response.stability else "no stability"
    if response.mode == "sweep":
        return f"hbm: {what}, {stab}; sweeps up and down Omega {response.omega_min:g}..{response.omega_max:g}"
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


def run(args: argparse.Namespace, design) -> int:
    import dataclasses
    import json
    import sys
    import time
    from pathlib import Path

    import gearset
    from gearset.presets import with_dimensionless
    from harness.hbm.branching import start_from_simulation
    from harness.hbm.gear_problem import GearHarmonicBalance
    from harness.hbm.options import ContinuationOptions, HarmonicOptions, NewtonOptions
    from harness.hbm.output import REGIME_CODES, column_names, row
    from harness.hbm.solve import ResponseOptions, frequency_response
    from harness.progress import Progress
    from harness.results import CsvAppender, write_metadata

    try:
        h = args.harmonics if args.harmonics is not None else (1 if args.method == "df" else 10)
        doublings = args.doublings if args.doublings is not None else (0 if args.method == "df" else 1)
        if args.method == "df" and doublings:
            raise ValueError(
                f"--doublings {doublings}: the describing-function method has period-1 solutions "
                "only, so it cannot follow period doublings (use --doublings 0, or --method aft)"
            )
        harmonic = HarmonicOptions(method=args.method, harmonics=h, samples=args.samples)
        newton = NewtonOptions(method=args.corrector)
        cont = ContinuationOptions(
            step=args.step,
            max_step=args.max_step,
            max_points=args.max_points,
            target_angle=args.target_angle,
            max_parameter_step=args.max_omega_step,
            newton=dataclasses.replace(newton, max_iterations=12),
        )
        response = ResponseOptions(
            omega_min=args.omega_min,
            omega_max=args.omega_max,
            mode=args.mode,
            sweep_step=args.sweep_step,
            stability=not args.no_stability,
            continuation=cont,
            newton=newton,
            doublings=0 if args.no_stability else doublings,
            max_branches=args.max_branches,
        )
        if args.start_period < 1:
            raise ValueError(f"--start-period must be >= 1, got {args.start_period}")
        if args.start_omega is not None and not args.omega_min <= args.start_omega <= args.omega_max:
            raise ValueError(
                f"--start-omega {args.start_omega} is outside [{args.omega_min}, {args.omega_max}]"
            )
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    design = with_dimensionless(
        design, backlash=args.b, stiffness_ratio=args.ck, te_mean=args.em, te_amplitude=args.ea
    )
    problem = GearHarmonicBalance(gearset.assemble(design.network()), harmonic)
    start = None
    plan_start = "from the static state at Omega_min (and Omega_max if the first branch does not reach it)"
    if args.start_omega is not None:
        plan_start = (
            f"from a time-integrated period-{args.start_period} steady state at Omega = {args.start_omega:g}"
        )
    print(_plan(harmonic, response, plan_start), file=sys.stderr)
    if args.start_omega is not None:
        start, sim = start_from_simulation(problem, args.start_omega, args.start_period)
        print(
            f"hbm: time integration at Omega = {args.start_omega:g}: once-per-{args.start_period}-"
            f"period spread {sim.spread:.2g} (0 for an exactly period-{args.start_period} motion)",
            file=sys.stderr,
        )
    out = Path(args.out)
    files: dict[int, CsvAppender] = {}
    problems = {1: problem}

    def csv_for(period: int) -> CsvAppender:
        if period not in files:
            problems.setdefault(period, problem.with_period(period))
            name = "hbm.csv" if period == 1 else f"hbm_period{period}.csv"
            files[period] = CsvAppender(out / name, column_names(problems[period]))
        return files[period]

    bar = Progress(cont.max_points * response.max_branches, "HBM points (upper bound)")

    def on_point(rec) -> None:
        csv_for(rec.period).append(row(problems[rec.period], rec))
        bar.advance()

    meta = {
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
    counts: dict[str, int] = {}
    for b in result.bifurcations:
        key = f"{b.kind} (period {b.period})"
        counts[key] = counts.get(key, 0) + 1
    summary = {
        "branches": [{k: b[k] for k in ("index", "period", "origin", "status", "points")} for b in branches],
        "points": len(result.points),
        "omega_covered": {
            f"period {n}": covered(result, n) for n in sorted({b.period for b in result.branches})
        },
        "bifurcations": counts,
        "elapsed_s": round(elapsed, 3),
        "files": sorted(str(f.path) for f in files.values()) + [str(out / "hbm.json")],
    }
    print(json.dumps(summary, indent=2))
    return 0 if result.status in ("reached_end", "closed", "ok", "max_points") else 1
