"""The commands about one design and its tools: params, demo, hbm, drivetrain, build, host-env
and bench."""

from __future__ import annotations

import argparse
import json
import sys

from harness.cli.common import add_design_options, add_study_options, design


def cmd_params(args: argparse.Namespace) -> int:
    from harness.params_report import format_report, params_report

    report = params_report(design(args), args.tongues)
    print(json.dumps(report, indent=2) if args.json else format_report(report))
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    from harness.paper.demo import run_demo

    run_demo(design(args), args.out, args.omega)
    return 0


def cmd_hbm(args: argparse.Namespace) -> int:
    from harness.hbm.cli import run

    return run(args, design(args))


def cmd_drivetrain(args: argparse.Namespace) -> int:
    from harness.drivetrain.cli import run

    return run(args)


def cmd_build(args: argparse.Namespace) -> int:
    from pathlib import Path

    if args.native:
        from gearset_native.fmu import FMU_NAME, ensure_native

        print(ensure_native(Path(args.out) / FMU_NAME if args.out else None))
        return 0
    from gearset_fmu.build import FMU_NAME
    from harness.fmi.fmu_runner import ensure_fmu

    print(ensure_fmu(Path(args.out) / FMU_NAME if args.out else None))
    return 0


def cmd_host_env(args: argparse.Namespace) -> int:
    from harness.fmi.host_env import host_environment

    env = host_environment()
    print("# environment for a host without Python (a C master, Simulink, Dymola, OpenModelica)")
    print("\n".join(env.lines()))
    for problem in env.problems:
        print(f"error: {problem}", file=sys.stderr)
    return 1 if env.problems else 0


def cmd_bench(args: argparse.Namespace) -> int:
    from harness.bench import run_benchmarks

    parts = [
        ("kernel against solve_ivp", True, "1 min"),
        ("FMU per doStep and start-up", not args.no_fmu, "1 min"),
        ("HBM and pyHarm", not args.no_hbm, "2 min"),
        ("FMU sweep", not args.no_sweep, "1 min"),
        ("Dask cluster", not args.no_cluster, "1-2 min"),
        ("rattle map against its 51 x 51 FMU grid", not args.no_map, "8 min"),
        ("C host against fmpy", not args.no_c_host, "20 s"),
        ("native FMU against the kernel and the pythonfmu FMU", not args.no_native, "1 min"),
    ]
    covered = [f"{name} (~{cost})" for name, on, cost in parts if on]
    print("bench covers: " + "; ".join(covered) + " (times on 2 idle cores)", file=sys.stderr)
    report = run_benchmarks(periods=args.periods, fmu=not args.no_fmu)
    if not args.no_fmu:
        from harness.bench.startup import run_startup_benchmark

        report["fmu_startup"] = run_startup_benchmark()
    if not args.no_hbm:
        from harness.bench.hbm import run_hbm_benchmark
        from harness.bench.peer import run_peer_benchmark

        report["hbm"] = run_hbm_benchmark()
        report["hbm_peer"] = run_peer_benchmark()
        if "skipped" in report["hbm_peer"]:
            print(f"bench: hbm_peer skipped: {report['hbm_peer']['skipped']}", file=sys.stderr)
    if not args.no_sweep:
        from harness.bench.sweep import run_sweep_benchmark

        report["sweep"] = run_sweep_benchmark()
    if not args.no_cluster:
        from harness.bench.cluster import run_cluster_benchmark

        report["cluster"] = run_cluster_benchmark()
    if not args.no_map:
        from harness.bench.map import run_map_benchmark

        report["map"] = run_map_benchmark()
    if not args.no_c_host:
        from harness.bench.c_host import run_c_host_benchmark

        report["c_host"] = run_c_host_benchmark()
    if not args.no_native:
        from harness.bench.native import run_native_benchmark

        report["native"] = run_native_benchmark(periods=args.periods)
    json.dump(report, sys.stdout, indent=2)
    print()
    return 0


def add_commands(sub) -> None:
    p = sub.add_parser("params", help="print the resolved parameter set and derived quantities")
    add_design_options(p)
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument(
        "--tongues",
        nargs=3,
        type=float,
        metavar=("MIN", "MAX", "STEP"),
        help="also scan Omega for parametric instability of the in-contact system, e.g. 0.1 2.5 0.01",
    )
    p.set_defaults(func=cmd_params)
    p = sub.add_parser("bench", help="benchmark the kernel against scipy's solve_ivp")
    p.add_argument("--periods", type=int, default=100, help="mesh periods to integrate")
    p.add_argument("--no-fmu", action="store_true", help="skip the FMU benchmark")
    p.add_argument("--no-hbm", action="store_true", help="skip the HBM benchmark (about 2 minutes)")
    p.add_argument("--no-sweep", action="store_true", help="skip the FMU sweep benchmark (about 1 minute)")
    p.add_argument(
        "--no-cluster",
        action="store_true",
        help="skip the benchmark on a separately started Dask cluster (1-2 minutes)",
    )
    p.add_argument("--no-c-host", action="store_true", help="skip the C host against fmpy (about 20 s)")
    p.add_argument("--no-native", action="store_true", help="skip the native FMU benchmark (about 1 minute)")
    p.add_argument(
        "--no-map",
        action="store_true",
        help="skip the rattle map against its equal-precision FMU grid (about 8 minutes)",
    )
    p.set_defaults(func=cmd_bench)
    p = sub.add_parser("demo", help="time response of the model at a few mesh frequencies")
    add_design_options(p)
    p.add_argument("--omega", type=float, action="append", help="dimensionless Omega")
    p.add_argument("--out", default="results/demo", help="output folder")
    p.set_defaults(func=cmd_demo)
    p = sub.add_parser("host-env", help="print the environment a host without Python needs for the FMU")
    p.set_defaults(func=cmd_host_env)
    p = sub.add_parser("build", help="build the FMU if it is missing or older than its sources")
    p.add_argument("--out", help="output folder (default build/)")
    p.add_argument(
        "--native",
        action="store_true",
        help="the native FMU (RavigneauxGearset_native.fmu: compiled ahead of time, no Python on the host)",
    )
    p.set_defaults(func=cmd_build)
    p = sub.add_parser("hbm", help="harmonic-balance frequency response (reference solver)")
    add_design_options(p)
    add_study_options(p)
    from harness.hbm.cli import add_arguments as add_hbm_arguments

    add_hbm_arguments(p)
    p.set_defaults(func=cmd_hbm)
    p = sub.add_parser("drivetrain", help="engine - gear set - vehicle run-up (SSP) and its order analysis")
    from harness.drivetrain.cli import add_arguments as add_drivetrain_arguments

    add_drivetrain_arguments(p)
    p.set_defaults(func=cmd_drivetrain)


__all__ = ["add_commands"]
