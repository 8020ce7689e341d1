"""Command line: a thin layer over library functions (lazy imports per command)."""

from __future__ import annotations

import argparse
import json
import sys


def _design(args: argparse.Namespace):
    from gearset.params_io import apply_overrides, load_design
    from gearset.presets import preset

    design = load_design(args.params) if args.params else preset(args.preset)
    return apply_overrides(design, args.set or [])


def _add_design_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--preset", default="ravigneaux_reference", help="named parameter set")
    p.add_argument("--params", help="parameter JSON file (instead of --preset)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE", help="override a parameter (SI)")


def cmd_params(args: argparse.Namespace) -> int:
    from gearset.report import describe

    report = describe(_design(args))
    if args.json:
        json.dump(report, sys.stdout, indent=2)
        print()
    else:
        for key, value in report["parameters"].items():
            print(f"{key:>20s} = {value}")
        d = report["derived"]
        print(f"{'w_d':>20s} = {d['w_d_rad_per_s']:.6g} rad/s, b_d = {d['b_d_m']:.3g} m")
        freqs = ", ".join(
            f"{w:.4f}{'*' if ip else ''}"
            for w, ip in zip(d["natural_frequencies_dimensionless"], d["in_phase_excited"])
        )
        print(f"{'Omega_n':>20s} = {freqs}   (* driven by in-phase excitation)")
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from .bench import run_benchmarks

    json.dump(run_benchmarks(periods=args.periods, fmu=not args.no_fmu), sys.stdout, indent=2)
    print()
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    from .demo import run_demo

    run_demo(_design(args), args.out, args.omega)
    return 0


def cmd_hbm(args: argparse.Namespace) -> int:
    from .hbm.cli import run

    return run(args, _design(args))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m harness", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("params", help="print the resolved parameter set and derived quantities")
    _add_design_options(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=cmd_params)
    p = sub.add_parser("bench", help="benchmark the kernel against scipy's solve_ivp")
    p.add_argument("--periods", type=int, default=100, help="mesh periods to integrate")
    p.add_argument("--no-fmu", action="store_true", help="skip the FMU benchmark")
    p.set_defaults(func=cmd_bench)
    p = sub.add_parser("demo", help="time response of the model at a few mesh frequencies")
    _add_design_options(p)
    p.add_argument("--omega", type=float, action="append", help="dimensionless Omega")
    p.add_argument("--out", default="results/demo", help="output folder")
    p.set_defaults(func=cmd_demo)
    p = sub.add_parser("hbm", help="harmonic-balance frequency response (reference solver)")
    _add_design_options(p)
    _add_hbm_options(p)
    p.set_defaults(func=cmd_hbm)
    return parser


def _add_hbm_options(p: argparse.ArgumentParser) -> None:
    try:
        from .hbm.cli import add_arguments
    except ImportError:  # the solver package is not there yet
        return
    add_arguments(p)


def main(argv: list[str] | None = None) -> int:
    from gearset.errors import ParameterError, SimulationError

    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ParameterError, SimulationError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
