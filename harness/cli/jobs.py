"""The study commands: compare (the main job) and figures (the paper's figures and claims), both
consumers of ``harness.comparison.pipeline``."""

from __future__ import annotations

import argparse
import sys

from harness.cli.common import add_output_options, add_parallel_options, client
from harness.cli_checks import MAX_POINTS, check_output_folder, check_workers


def cmd_compare(args: argparse.Namespace) -> int:
    from harness.comparison.job import compare_options, run_compare

    check_workers(args)
    options = compare_options(
        args.study, args.omega_step, args.hbm_harmonics, args.hbm_points, args.perturb, args.force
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
    from harness.paper.figures import figure_options, plan, run_figures

    check_workers(args)
    given = {
        "omega_min": args.omega_min,
        "omega_max": args.omega_max,
        "step": args.omega_step,
        "fine_step": args.fine_step,
        "hbm_harmonics": args.hbm_harmonics,
        "hbm_points": args.hbm_points,
        "df_points": args.df_points,
    }
    options = figure_options(given, args.figure, fit=not args.no_fit)
    check_output_folder(args.out, args.resume, args.overwrite)
    print(plan(options), file=sys.stderr)
    with client(args) as c:
        result = run_figures(options, args.out, c, resume=args.resume)
    print(figures_report(result))
    return 0


def _add_compare_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("compare")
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


def _add_figures_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("figures")
    g.add_argument(
        "--omega-min", type=float, default=None, help="dimensionless Omega_min of every method (default 0.05)"
    )
    g.add_argument("--omega-max", type=float, default=None, help="dimensionless Omega_max (default 2)")
    g.add_argument(
        "--omega-step",
        type=float,
        default=None,
        help="FMU sweep step outside the paper's ranges (default 0.05)",
    )
    g.add_argument(
        "--fine-step",
        type=float,
        default=None,
        help="FMU sweep step within 0.05 of each range the paper gives (default 0.005)",
    )
    g.add_argument(
        "--hbm-harmonics", type=int, default=None, help="harmonics H of the converged HBM (default 8)"
    )
    g.add_argument(
        "--hbm-points", type=int, default=None, help="points per HBM branch from the range ends (default 100)"
    )
    g.add_argument(
        "--df-points",
        type=int,
        default=None,
        help="points per describing-function branch at most (default 1000)",
    )
    g.add_argument(
        "--figure",
        action="append",
        choices=("fig4", "fig5", "fig6", "fig7", "fig8"),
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
