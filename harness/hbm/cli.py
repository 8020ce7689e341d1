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


def run(args: argparse.Namespace, design) -> int:
    """Parse the options into a run, then run it (``harness.hbm.job``)."""
    import json

    from gearset.presets import with_dimensionless
    from harness.hbm.job import hbm_run, run_hbm

    plan = hbm_run(
        method=args.method,
        harmonics=args.harmonics,
        samples=args.samples,
        corrector=args.corrector,
        omega_min=args.omega_min,
        omega_max=args.omega_max,
        mode=args.mode,
        sweep_step=args.sweep_step,
        step=args.step,
        max_step=args.max_step,
        target_angle=args.target_angle,
        max_omega_step=args.max_omega_step,
        max_points=args.max_points,
        max_branches=args.max_branches,
        doublings=args.doublings,
        stability=not args.no_stability,
        start_omega=args.start_omega,
        start_period=args.start_period,
    )
    design = with_dimensionless(
        design, backlash=args.b, stiffness_ratio=args.ck, te_mean=args.em, te_amplitude=args.ea
    )
    summary = run_hbm(design, plan, args.out)
    print(json.dumps(summary, indent=2))
    return 0 if summary["status"] in ("reached_end", "closed", "ok", "max_points") else 1
