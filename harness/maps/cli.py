"""Arguments of ``python -m harness map`` and the plan they make (parsing only)."""

from __future__ import annotations

import argparse

from harness.maps.boundaries import trace_options
from harness.maps.plan import MapPlan
from harness.sweeps.options import add_fmu_argument

#: the default map: the reference set's contact-loss tongue of s2b[2] and the fold wedge beside
#: it, a box a default run covers within a minute or two on one core
DEFAULT_VARY = ("te_amplitude", "0.05e-6", "3e-6")
DEFAULT_OMEGA = (0.45, 0.65)


def add_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("map")
    g.add_argument(
        "--vary",
        nargs=3,
        metavar=("KEY", "LOW", "HIGH"),
        default=list(DEFAULT_VARY),
        help="the scalar design field on the vertical axis and its range, SI "
        f"(default {' '.join(DEFAULT_VARY)})",
    )
    g.add_argument(
        "--omega",
        nargs=2,
        type=float,
        metavar=("LOW", "HIGH"),
        default=list(DEFAULT_OMEGA),
        help=f"Omega box (default {DEFAULT_OMEGA[0]:g} {DEFAULT_OMEGA[1]:g}: the reference set's "
        "contact-loss tongue and jump at 0.55; the whole range 0.2 1.6 takes minutes)",
    )
    g.add_argument(
        "--harmonics",
        type=int,
        default=5,
        help="H of the harmonic balance (default 5; 3 is faster but puts folds up to 0.004 off)",
    )
    g.add_argument("--seeds", type=int, default=3, help="one-parameter seed lines (top of the range down)")
    g.add_argument(
        "--doublings", action="store_true", help="period-doubling curves (Floquet on the seed lines)"
    )
    g.add_argument("--max-points", type=int, default=200, help="points per boundary and direction")
    g.add_argument("--max-boundaries", type=int, default=12, help="boundaries at most")
    g.add_argument(
        "--boundaries", nargs="+", default=["grazing", "fold"], help="boundaries to continue: grazing, fold"
    )
    g.add_argument("--verify", type=int, default=0, metavar="N", help="check against an N x N FMU grid")
    add_fmu_argument(g)
    g.add_argument("--out", default="results/map", help="output folder")
    g.add_argument("--overwrite", action="store_true", help="replace the files already in --out")
    g.add_argument(
        "--resume", action="store_true", help="continue an interrupted map in --out from its boundary files"
    )


def plan_from_args(args: argparse.Namespace, design: object) -> MapPlan:
    from gearset.errors import ParameterError

    key, low, high = args.vary
    problems = []
    values = []
    for name, text in (("LOW", low), ("HIGH", high)):
        try:
            values.append(float(text))
        except ValueError:
            problems.append(f"--vary {key} {name} = {text!r}: not a number")
    if problems:
        raise ParameterError(problems, "map")
    plan = MapPlan(
        design,
        key,
        values[0],
        values[1],
        args.omega[0],
        args.omega[1],
        harmonics=args.harmonics,
        seeds=args.seeds,
        doublings=args.doublings,
        trace=trace_options(max_points=args.max_points),
        max_boundaries=args.max_boundaries,
        verify=args.verify,
        kinds=tuple(args.boundaries),
        name=args.params or args.preset,
        fmu=args.fmu,
    )
    plan.check()
    return plan
