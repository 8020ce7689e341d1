"""The sweep commands: sweep (one design), grid (a parameter grid of sweeps) and map (regime
boundaries over Omega and one design field)."""

from __future__ import annotations

import argparse
import contextlib
import json

from harness.cli.common import (
    STUDY_VALUES,
    add_design_options,
    add_parallel_options,
    add_study_options,
    add_sweep_options,
    client,
    design,
    study_design,
    sweep_options,
)
from harness.cli_checks import check_output_folder


def cmd_sweep(args: argparse.Namespace) -> int:
    from harness.sweeps.job import run_sweep_job

    d, options = study_design(args), sweep_options(args)
    out = check_output_folder(args.out, args.resume, args.overwrite)
    with client(args) as c:  # a cluster that cannot serve fails here, before any output
        result = run_sweep_job(d, options, out, c, args.resume)
    print(json.dumps(result, indent=2))
    return 0


def cmd_grid(args: argparse.Namespace) -> int:
    from harness.sweeps.grid import combinations, parse_grid, run_grid

    values = {"b": args.b, "ck": args.ck, "em": args.em, "ea": args.ea}
    combos = combinations(values, parse_grid(args.grid))
    d, options = design(args), sweep_options(args)
    check_output_folder(args.out, args.resume, args.overwrite)
    with client(args) as c:
        result = run_grid(d, combos, options, args.out, c, resume=args.resume)
    print(json.dumps(result, indent=2))
    return 0


def cmd_map(args: argparse.Namespace) -> int:
    from harness.maps.cli import plan_from_args
    from harness.maps.run import run_map

    plan = plan_from_args(args, design(args))
    check_output_folder(args.out, args.resume, args.overwrite)
    with contextlib.ExitStack() as stack:
        c = stack.enter_context(client(args)) if plan.verify else None
        result = run_map(plan, args.out, client=c, resume=args.resume)
    print(json.dumps(result, indent=2))
    return 0


def _add_grid_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("grid (crossed; dimensionless values in b_d, applied after --set)")
    for name, what in STUDY_VALUES:
        g.add_argument(f"--{name}", type=float, nargs="+", default=None, help=f"dimensionless {what} values")
    g.add_argument(
        "--grid",
        action="append",
        metavar="KEY=V1,V2,...",
        help="SI design-field values to cross, e.g. damping_ratio=0.05,0.1",
    )


def add_commands(sub) -> None:
    p = sub.add_parser("sweep", help="stepped-sine (or independent-point) FMU frequency sweep")
    add_design_options(p)
    add_study_options(p)
    add_sweep_options(p, "results/sweep")
    p.set_defaults(func=cmd_sweep)
    p = sub.add_parser(
        "grid",
        aliases=["study"],
        help="parameter grid (e.g. b x C_k x e_a) of FMU sweeps into one tidy table",
    )
    add_design_options(p)
    _add_grid_options(p)
    add_sweep_options(p, "results/grid")
    p.set_defaults(func=cmd_grid)
    p = sub.add_parser(
        "map", help="rattle and stability map: regime boundaries over Omega and one design field"
    )
    add_design_options(p)
    from harness.maps.cli import add_arguments as add_map_arguments

    add_map_arguments(p)
    add_parallel_options(p)
    p.set_defaults(func=cmd_map)


__all__ = ["add_commands"]
