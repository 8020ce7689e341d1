"""The study commands: compare (the main job) and figures (the paper's figures and claims), both
consumers of ``harness.comparison.pipeline``."""

from __future__ import annotations

import argparse
import sys

from harness.cli.common import add_output_options, add_parallel_options, client
from harness.cli_checks import MAX_POINTS, check_output_folder, check_workers
from harness.sweeps.options import add_fmu_argument


def cmd_compare(args: argparse.Namespace) -> int:
    from harness.comparison.job import compare_options, run_compare

    check_workers(args)
    options = compare_options(
        args.study, args.omega_step, args.hbm_harmonics, args.hbm_points, args.perturb, args.force, args.fmu
    )
    check_output_folder(args.out, args.resume, args.overwrite)
    with client(args) as c:
        result = run_compare(options, args.out, c, resume=args.resume, overwrite=args.overwrite)
    print(result["table"])
    print(
        f"wrote {result['out']}/ (summary.txt/json; per study: compare.png, sweep_*.csv, hbm_*.csv, "
        f"metrics.txt/json, compare.json)"
    )
    print("time: " + ", ".join(f"{k} {v:.1f} s" for k, v in result["timings_s"].items()))
    return 0


def cmd_figures(args: argparse.Namespace) -> int:
    from harness.paper.claims_table import figures_report
    from harness.paper.figure_options import plan
    from harness.paper.figures import run_figures

    check_workers(args)
    options = figures_options_from(args)
    check_output_folder(args.out, args.resume, args.overwrite)
    print(plan(options), file=sys.stderr)
    with client(args) as c:
        result = run_figures(options, args.out, c, resume=args.resume)
    print(figures_report(result))
    return 0


def figures_options_from(args: argparse.Namespace):
    """The figures run the arguments ask for (an option not given: the library's default)."""
    from harness.paper.figure_options import figure_options

    given = {name: getattr(args, name) for _, name, _, _ in FIGURE_VALUES}
    return figure_options(given, args.figure, fit=not args.no_fit, fmu=args.fmu)


def _add_compare_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("compare")
    add_fmu_argument(g)
    g.add_argument(
        "--study",
        action="append",
        metavar="NAME",
        help="paper (the paper's base study) or showcase (ours); repeatable, default both",
    )
    g.add_argument(
        "--omega-step", type=float, default=None, help="Omega step of the sweeps (default: the study's)"
    )
    g.add_argument("--force", action="store_true", help=f"allow more than {MAX_POINTS} points per direction")
    g.add_argument(
        "--hbm-harmonics", type=int, default=8, help="harmonics H of the HBM reference (>= 5 advised)"
    )
    g.add_argument(
        "--hbm-points",
        type=int,
        default=150,
        help="points per HBM branch from the range ends at most (half that per seeded branch)",
    )
    g.add_argument(
        "--perturb",
        type=float,
        default=0.0,
        metavar="REL",
        help="change every study's input torque by REL relative (shows what turns on the last bits)",
    )
    add_output_options(g, "results/compare")
    add_parallel_options(p)


#: figures options that override a FigureOptions field: flag, field, type, meaning
FIGURE_VALUES = (
    ("--omega-min", "omega_min", float, "dimensionless Omega_min of every method"),
    ("--omega-max", "omega_max", float, "dimensionless Omega_max"),
    ("--omega-step", "step", float, "FMU sweep step outside the paper's ranges"),
    ("--fine-step", "fine_step", float, "FMU sweep step near each range the paper gives"),
    ("--hbm-harmonics", "hbm_harmonics", int, "harmonics H of the converged HBM"),
    ("--hbm-points", "hbm_points", int, "points per HBM branch from the range ends"),
    ("--df-points", "df_points", int, "points per describing-function branch at most"),
)


def _add_figures_options(p: argparse.ArgumentParser) -> None:
    from harness.paper.figure_options import ALL_FIGURES, FigureOptions

    g = p.add_argument_group("figures")
    add_fmu_argument(g)
    for flag, name, kind, what in FIGURE_VALUES:
        g.add_argument(
            flag,
            dest=name,
            type=kind,
            default=None,
            help=f"{what} (default {getattr(FigureOptions, name):g})",
        )
    g.add_argument(
        "--figure",
        action="append",
        choices=ALL_FIGURES,
        help="make only this figure (repeatable; default all; the claims need all)",
    )
    g.add_argument("--no-fit", action="store_true", help="skip the scan and fit of the open parameters")
    add_output_options(g, "results/figures", "the figures")
    add_parallel_options(p)


def add_commands(sub) -> None:
    p = sub.add_parser(
        "compare",
        help="the main job: FMU sweeps of the paper's and the showcase study against "
        "the seeded multi-harmonic HBM, figures and metrics",
    )
    _add_compare_options(p)
    p.set_defaults(func=cmd_compare)
    # no design options: the figures are the paper's studies on the reconstructed reference set
    p = sub.add_parser(
        "figures", help="the paper's Figs. 4-8 for the reference set, every claim judged three ways"
    )
    _add_figures_options(p)
    p.set_defaults(func=cmd_figures)


__all__ = ["add_commands"]
