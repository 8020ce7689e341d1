"""``python -m harness hbm``: frequency response of a design by harmonic balance.

Import-light: only argparse at import time; the solver is imported in ``run``.
"""

from __future__ import annotations

import argparse


def add_arguments(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("harmonic balance")
    g.add_argument(
        "--method", default="aft", help="aft (multi-harmonic) or df (paper's describing functions)"
    )
    g.add_argument("--harmonics", type=int, default=None, help="H (default 10 for aft, 1 for df)")
    g.add_argument("--samples", type=int, default=None, help="AFT time samples per period (default 32 H)")
    g.add_argument("--corrector", default="newton", help="newton or broyden (paper's inverse update)")
    g.add_argument("--omega-min", type=float, default=0.1, help="dimensionless Omega_min")
    g.add_argument("--omega-max", type=float, default=2.0, help="dimensionless Omega_max")
    g.add_argument("--mode", default="continuation", help="continuation or sweep")
    g.add_argument("--sweep-step", type=float, default=0.01, help="Omega increment in sweep mode")
    g.add_argument("--step", type=float, default=0.02, help="initial arclength step (continuation)")
    g.add_argument("--max-step", type=float, default=20.0, help="largest arclength step (continuation)")
    g.add_argument("--target-angle", type=float, default=0.12,
                   help="tangent turn per step (rad) the step control aims at (continuation)")  # fmt: skip
    g.add_argument("--max-omega-step", type=float, default=0.02, help="largest Omega change per step")
    g.add_argument("--max-points", type=int, default=5000, help="stop a branch after this many points")
    g.add_argument("--no-stability", action="store_true", help="skip the Floquet stability (monodromy) per point")
    g.add_argument("--out", default="results/hbm", help="output folder")
    for name, what in (("b", "backlash"), ("ck", "stiffness ratio C_k"), ("em", "mean TE"),
                       ("ea", "TE amplitude")):  # fmt: skip
        g.add_argument(f"--{name}", type=float, default=None, help=f"dimensionless {what} (paper's study)")


def run(args: argparse.Namespace, design) -> int:
    import dataclasses
    import json
    import sys
    import time
    from pathlib import Path

    import gearset
    from gearset.presets import with_dimensionless
    from harness.results import write_metadata

    from .gear_problem import GearHarmonicBalance
    from .options import ContinuationOptions, HarmonicOptions, NewtonOptions
    from .output import REGIME_CODES, CsvAppender, column_names, row
    from .solve import ResponseOptions, frequency_response

    try:
        h = args.harmonics if args.harmonics is not None else (1 if args.method == "df" else 10)
        harmonic = HarmonicOptions(method=args.method, harmonics=h, samples=args.samples)
        newton = NewtonOptions(method=args.corrector)
        cont = ContinuationOptions(
            step=args.step, max_step=args.max_step, max_points=args.max_points,
            target_angle=args.target_angle, max_parameter_step=args.max_omega_step,
            newton=dataclasses.replace(newton, max_iterations=12),
        )  # fmt: skip
        response = ResponseOptions(
            omega_min=args.omega_min, omega_max=args.omega_max, mode=args.mode,
            sweep_step=args.sweep_step, stability=not args.no_stability, continuation=cont, newton=newton,
        )  # fmt: skip
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    design = with_dimensionless(design, backlash=args.b, stiffness_ratio=args.ck, te_mean=args.em,
                                te_amplitude=args.ea)  # fmt: skip
    problem = GearHarmonicBalance(gearset.assemble(design.network()), harmonic)
    out = Path(args.out)
    csv = CsvAppender(out / "hbm.csv", column_names(problem))
    meta = {
        "harmonic_balance": dataclasses.asdict(harmonic) | {"samples": harmonic.n_samples},
        "response": dataclasses.asdict(response),
        "units": {"omega": "w / w_d", "length_scale_m": problem.scales.length,
                  "frequency_scale_rad_per_s": problem.scales.frequency, "mesh": "m", "q": "rad"},
        "regime_codes": REGIME_CODES,
        "layout": "per coordinate [a0, a1, b1, ..., aH, bH], x = a0 + sum a_h cos(h w t) + b_h sin(h w t)",
    }  # fmt: skip
    write_metadata(out / "hbm.json", design, **meta, status="running")
    t0 = time.perf_counter()
    result = frequency_response(problem, response, on_point=lambda rec: csv.append(row(problem, rec)))
    elapsed = time.perf_counter() - t0
    bifs = [{"kind": b.kind, "omega": b.lam, "after_point": b.index} for b in result.bifurcations]
    write_metadata(out / "hbm.json", design, **meta, status=result.status, message=result.message,
                   points=len(result.points), converged=len(result.converged()), bifurcations=bifs,
                   elapsed_s=elapsed)  # fmt: skip
    summary = {"status": result.status, "message": result.message, "points": len(result.points),
               "bifurcations": bifs, "elapsed_s": round(elapsed, 3), "csv": str(csv.path)}  # fmt: skip
    print(json.dumps(summary, indent=2))
    return 0 if result.status in ("reached_end", "ok") else 1
