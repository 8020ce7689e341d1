"""Command line: each command parses and checks its arguments, calls one library function and
prints what it returns (imports are lazy, per command)."""

from __future__ import annotations

import argparse
import contextlib
import json
import signal
import sys
import threading
from pathlib import Path

from harness.cli_checks import (
    MAX_POINTS,
    check_output_folder,
    check_point_count,
    check_workers,
    interrupted_message,
)


def _design(args: argparse.Namespace):
    from gearset.errors import ParameterError
    from gearset.params_io import apply_overrides, load_design
    from gearset.presets import PRESETS, preset
    from gearset_fmu.interface import design_field_names

    if not args.params and args.preset not in PRESETS:
        raise ParameterError(
            [f"--preset {args.preset!r} is unknown; choose from {', '.join(PRESETS)}"], "preset"
        )
    aliases = design_field_names()  # the FMU's names are accepted too
    design = load_design(args.params, aliases) if args.params else preset(args.preset)
    return apply_overrides(design, args.set or [], aliases)


def _add_design_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--preset", default="ravigneaux_reference", help="named parameter set")
    p.add_argument("--params", help="parameter JSON file (instead of --preset)")
    p.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a design parameter in SI units, by its design field or its FMU name: "
        "backlash=1e-4 or mesh.backlash=1e-4",
    )


def cmd_params(args: argparse.Namespace) -> int:
    from gearset.report import describe

    design = _design(args)
    report = describe(design)
    if args.tongues:
        report["tongues"] = _tongues(design, *args.tongues)
    if args.json:
        json.dump(report, sys.stdout, indent=2)
        print()
        return 0
    for key, value in report["parameters"].items():
        print(f"{key:>20s} = {value}")
    d = report["derived"]
    print(f"{'w_d':>20s} = {d['w_d_rad_per_s']:.6g} rad/s, b_d = {d['b_d_m']:.3g} m")
    freqs = ", ".join(
        f"{w:.4f}{'*' if ip else ''}"
        for w, ip in zip(d["natural_frequencies_dimensionless"], d["in_phase_excited"])
    )
    print(f"{'Omega_n':>20s} = {freqs}   (* driven by in-phase excitation)")
    if args.tongues:
        t = report["tongues"]
        print(
            f"in-contact parametric instability over Omega {t['omega_min']:g}-{t['omega_max']:g} "
            f"(step {t['step']:g}; every mesh in contact: a motion large against the gap "
            "grows there):"
        )
        for span in t["spans"] or [None]:
            print(
                "  none"
                if span is None
                else f"  {span['omega_first']:.4g}-{span['omega_last']:.4g}: |mu| up to "
                f"{span['largest_multiplier']:.4g} per mesh period"
            )
    return 0


def _tongues(design, omega_min: float, omega_max: float, step: float) -> dict:
    import numpy as np

    from gearset.errors import ParameterError
    from gearset.parametric import tongues

    problems = []
    if not omega_min > 0:
        problems.append(f"--tongues MIN = {omega_min!r}: must be > 0")
    if not omega_max > omega_min:
        problems.append(f"--tongues MAX = {omega_max!r}: must be above MIN = {omega_min!r}")
    if not step > 0:
        problems.append(f"--tongues STEP = {step!r}: must be > 0")
    elif omega_max > omega_min and (omega_max - omega_min) / step > MAX_POINTS:
        problems.append(f"--tongues: {(omega_max - omega_min) / step:.0f} frequencies (at most {MAX_POINTS})")
    if problems:
        raise ParameterError(problems, "--tongues")
    omegas = omega_min + step * np.arange(round((omega_max - omega_min) / step) + 1)
    spans = tongues(design.network(), omegas)
    return {"omega_min": omega_min, "omega_max": omega_max, "step": step, "spans": spans}


def cmd_bench(args: argparse.Namespace) -> int:
    from harness.bench import run_benchmarks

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
    json.dump(report, sys.stdout, indent=2)
    print()
    return 0


def cmd_host_env(args: argparse.Namespace) -> int:
    from harness.fmi.host_env import host_environment

    env = host_environment()
    print("# environment for a host without Python (a C master, Simulink, Dymola, OpenModelica)")
    print("\n".join(env.lines()))
    for problem in env.problems:
        print(f"error: {problem}", file=sys.stderr)
    return 1 if env.problems else 0


def cmd_drivetrain(args: argparse.Namespace) -> int:
    from harness.drivetrain.cli import run

    return run(args)


def cmd_demo(args: argparse.Namespace) -> int:
    from harness.paper.demo import run_demo

    run_demo(_design(args), args.out, args.omega)
    return 0


def cmd_hbm(args: argparse.Namespace) -> int:
    from harness.hbm.cli import run

    return run(args, _design(args))


#: the paper's dimensionless study values: option name and meaning
STUDY_VALUES = (
    ("b", "backlash b"),
    ("ck", "stiffness ratio C_k"),
    ("em", "mean TE e_m"),
    ("ea", "TE amplitude e_a"),
)


def _add_study_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("dimensionless study values (the paper's; lengths in b_d, override --set)")
    for name, what in STUDY_VALUES:
        g.add_argument(f"--{name}", type=float, default=None, help=f"dimensionless {what}")


def _study_design(args: argparse.Namespace):
    from gearset.presets import with_dimensionless

    design = with_dimensionless(
        _design(args), backlash=args.b, stiffness_ratio=args.ck, te_mean=args.em, te_amplitude=args.ea
    )
    design.network()  # validate now: one clear message for out-of-range values
    from gearset_fmu.interface import fmu_start_values

    fmu_start_values(design)  # and one for a design the FMU does not model
    return design


def _add_sweep_options(p: argparse.ArgumentParser, out: str) -> None:
    g = p.add_argument_group("sweep")
    g.add_argument("--omega-min", type=float, default=0.1, help="dimensionless Omega_min (w / w_d)")
    g.add_argument("--omega-max", type=float, default=2.0, help="dimensionless Omega_max")
    g.add_argument("--omega-step", type=float, default=0.02, help="Omega increment between points")
    g.add_argument("--mode", default="stepped", help="stepped (warm-started up and down) or independent")
    g.add_argument(
        "--mesh",
        action="append",
        help="mesh to record, e.g. s2b[1], or 'all' (default: one of each kind, planet 1)",
    )
    g.add_argument(
        "--samples",
        action="store_true",
        help="detect steady states on communication samples (--samples-per-period per mesh period) "
        "instead of the FMU's per-mesh-cycle outputs (one doStep per mesh period)",
    )
    g.add_argument("--samples-per-period", type=int, default=32, help="communication steps per mesh period")
    g.add_argument("--min-periods", type=int, default=20, help="mesh periods before testing for steady state")
    g.add_argument("--max-periods", type=int, default=120, help="mesh periods before giving a point up")
    g.add_argument("--tolerance", type=float, default=1e-3, help="steady-state tolerance, in b_d")
    g.add_argument("--max-order", type=int, default=8, help="largest n tried for period-n motion")
    g.add_argument("--resume", action="store_true", help="continue an interrupted run in --out")
    g.add_argument("--overwrite", action="store_true", help="replace the results already in --out")
    g.add_argument("--force", action="store_true", help=f"allow more than {MAX_POINTS} points per direction")
    g.add_argument("--out", default=out, help="output folder")
    _add_parallel_options(p)


def _sweep_options(args: argparse.Namespace):
    from harness.sweeps.steady import SteadyOptions
    from harness.sweeps.sweep import PLANET_1_MESHES, SweepOptions

    check_workers(args)
    check_point_count(args.omega_min, args.omega_max, args.omega_step, args.force)

    steady = SteadyOptions(
        samples_per_period=args.samples_per_period,
        tolerance=args.tolerance,
        min_periods=args.min_periods,
        max_periods=args.max_periods,
        max_order=args.max_order,
    )
    meshes = tuple(args.mesh) if args.mesh else PLANET_1_MESHES
    if args.mesh == ["all"]:  # every mesh of the FMU, from its own variables
        from harness.fmi.fmu_runner import ensure_fmu, mesh_names

        meshes = mesh_names(ensure_fmu())
    return SweepOptions(
        omega_min=args.omega_min,
        omega_max=args.omega_max,
        step=args.omega_step,
        mode=args.mode,
        meshes=meshes,
        steady=steady,
        source="samples" if args.samples else "cycles",
    )


def _client(args: argparse.Namespace):
    from contextlib import nullcontext

    from harness.cluster.local import dask_client

    if args.serial and not args.scheduler:
        return nullcontext(None)
    return dask_client(args.scheduler, args.workers)


def cmd_build(args: argparse.Namespace) -> int:
    from pathlib import Path

    from gearset_fmu.build import FMU_NAME
    from harness.fmi.fmu_runner import ensure_fmu

    print(ensure_fmu(Path(args.out) / FMU_NAME if args.out else None))
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from harness.results import write_metadata
    from harness.sweeps.point_stream import DirectionJob, run_directions
    from harness.sweeps.sweep import fmu_model, sweep_metadata

    design = _study_design(args)
    options = _sweep_options(args)
    out = check_output_folder(args.out, args.resume, args.overwrite)
    model = fmu_model(design)
    from harness.progress import FileProgress
    from harness.sweeps.sweep import csv_path

    jobs = [DirectionJob(model, options, d, str(out)) for d in options.directions]
    with _client(args) as client:  # a cluster that cannot serve fails here, before any output
        watcher = FileProgress(
            [csv_path(out, d) for d in options.directions], len(options.grid()) * len(options.directions)
        )
        try:
            results = run_directions(jobs, client, args.resume)
        finally:
            watcher.stop()
    summary = {
        "model_hash": results[0]["model_hash"],
        "elapsed_s": {r["direction"]: r["elapsed_s"] for r in results},
        "resumed_points": {r["direction"]: r["resumed_points"] for r in results},
    }
    write_metadata(out / "sweep.json", design, **sweep_metadata(options, model, summary))
    print(json.dumps(summary | {"out": str(out)}, indent=2))
    return 0


def _study_names(args: argparse.Namespace) -> tuple[str, ...]:
    """The --study names (default: every study), each checked."""
    from gearset.errors import ParameterError
    from harness.comparison.studies import STUDIES

    names = tuple(args.study or STUDIES)
    unknown = [n for n in names if n not in STUDIES]
    if unknown:
        raise ParameterError([f"--study {', '.join(unknown)}: choose from {', '.join(STUDIES)}"], "study")
    return names


def cmd_compare(args: argparse.Namespace) -> int:
    from harness.comparison.hbm_reference import ReferenceSpec
    from harness.comparison.job import CompareOptions, remove_previous_results, run_compare
    from harness.comparison.studies import STUDIES

    check_workers(args)
    names = _study_names(args)
    spec = ReferenceSpec.with_budget(args.hbm_harmonics, args.hbm_points)
    options = CompareOptions(studies=names, step=args.omega_step, reference=spec, perturbation=args.perturb)
    if args.omega_step is not None:
        for n in names:
            check_point_count(STUDIES[n].omega_min, STUDIES[n].omega_max, args.omega_step, args.force)
    check_output_folder(args.out, args.resume, args.overwrite)
    if args.overwrite:
        remove_previous_results(args.out)
    with _client(args) as client:
        result = run_compare(options, args.out, client, resume=args.resume)
    print(result["table"])
    t = result["timings_s"]
    print(
        f"wrote {result['out']}/ (summary.txt/json; per study: compare.png, sweep_*.csv, hbm_*.csv, "
        f"metrics.txt/json, compare.json)"
    )
    print("time: " + ", ".join(f"{k} {v:.1f} s" for k, v in t.items()))
    return 0


def _add_parallel_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("parallel work")
    g.add_argument("--serial", action="store_true", help="run in this process (no Dask)")
    g.add_argument("--workers", type=int, default=2, help="local Dask worker processes")
    g.add_argument("--scheduler", help="tcp://HOST:PORT of an existing Dask cluster")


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
    g.add_argument("--resume", action="store_true", help="continue an interrupted run in --out")
    g.add_argument("--overwrite", action="store_true", help="replace the results already in --out")
    g.add_argument("--out", default="results/compare", help="output folder")
    _add_parallel_options(p)


def cmd_figures(args: argparse.Namespace) -> int:
    from gearset.errors import ParameterError
    from harness.paper.figures import FigureOptions, plan, run_figures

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
    options = FigureOptions(
        **{k: v for k, v in given.items() if v is not None},
        figures=tuple(args.figure or FigureOptions.figures),
        fit=not args.no_fit,
    )
    from harness.paper.designs import figure_designs

    most = max(len(options.sweep_options(p).grid()) for p in figure_designs(options.figures))
    if most > MAX_POINTS:
        raise ParameterError(
            [f"--omega-step / --fine-step plan {most} points per sweep direction (more than {MAX_POINTS})"],
            "figures options",
        )
    check_output_folder(args.out, args.resume, args.overwrite)
    print(plan(options), file=sys.stderr)
    with _client(args) as client:
        result = run_figures(options, args.out, client, resume=args.resume)
    from harness.paper.claims_table import figures_report

    print(figures_report(result))
    return 0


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
    g.add_argument("--resume", action="store_true", help="continue an interrupted run in --out")
    g.add_argument("--out", default="results/figures", help="output folder")
    g.add_argument("--overwrite", action="store_true", help="replace the figures already in --out")
    _add_parallel_options(p)


def cmd_grid(args: argparse.Namespace) -> int:
    from harness.sweeps.grid import combinations, parse_grid, run_grid

    values = {"b": args.b, "ck": args.ck, "em": args.em, "ea": args.ea}
    combos = combinations(values, parse_grid(args.grid))
    design, options = _design(args), _sweep_options(args)
    check_output_folder(args.out, args.resume, args.overwrite)
    with _client(args) as client:
        result = run_grid(design, combos, options, args.out, client, resume=args.resume)
    print(json.dumps(result, indent=2))
    return 0


def cmd_map(args: argparse.Namespace) -> int:
    from harness.maps.cli import plan_from_args
    from harness.maps.run import run_map

    plan = plan_from_args(args, _design(args))
    check_output_folder(args.out, overwrite=args.overwrite, can_resume=False)
    with contextlib.ExitStack() as stack:
        client = stack.enter_context(_client(args)) if plan.verify else None
        result = run_map(plan, args.out, client=client)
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


def cmd_docs(args: argparse.Namespace) -> int:
    from harness.docs_pages import ROOT, import_figures, require_checkout, stale_pages, write_pages

    root = require_checkout(Path(args.root) if args.root else ROOT)
    if args.figures:
        for path in import_figures(Path(args.figures), root):
            print(f"copied {path}")
    if args.check:
        stale = stale_pages(root)
        for path in stale:
            print(f"stale: {path} (run python -m harness docs)")
        return 1 if stale else 0
    for path in write_pages(root):
        print(f"wrote {root / path}")
    return 0


def cmd_pictures(args: argparse.Namespace) -> int:
    from harness.doc_pictures import draw_all
    from harness.docs_pages import ROOT, require_checkout

    if not args.out:
        require_checkout(ROOT)
    for path in draw_all(Path(args.out) if args.out else None, compare_dir=Path(args.compare)):
        print(f"wrote {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m harness", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("params", help="print the resolved parameter set and derived quantities")
    _add_design_options(p)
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
    p.add_argument(
        "--no-map", action="store_true", help="skip the rattle map against an FMU grid (about 1 minute)"
    )
    p.set_defaults(func=cmd_bench)
    p = sub.add_parser("demo", help="time response of the model at a few mesh frequencies")
    _add_design_options(p)
    p.add_argument("--omega", type=float, action="append", help="dimensionless Omega")
    p.add_argument("--out", default="results/demo", help="output folder")
    p.set_defaults(func=cmd_demo)
    p = sub.add_parser("docs", help="rewrite the generated documentation pages (a checkout's docs/)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true", help="list the stale pages and exit 1; write nothing")
    p.add_argument("--root", default=None, help="the checkout whose pages to write (default: this one)")
    mode.add_argument(
        "--figures",
        metavar="DIR",
        help="first copy a figures run's claims.json, fit.json and figures into docs/paper/",
    )
    p.set_defaults(func=cmd_docs)
    p = sub.add_parser("pictures", help="draw the documentation's pictures into a checkout's docs/img/")
    p.add_argument("--out", default=None, help="output folder (default docs/img/ of the checkout)")
    p.add_argument(
        "--compare", default="results/compare", help="a compare run's folder (its showcase figure is copied)"
    )
    p.set_defaults(func=cmd_pictures)
    p = sub.add_parser("host-env", help="print the environment a host without Python needs for the FMU")
    p.set_defaults(func=cmd_host_env)
    p = sub.add_parser("build", help="build the FMU if it is missing or older than its sources")
    p.add_argument("--out", help="output folder (default build/)")
    p.set_defaults(func=cmd_build)
    p = sub.add_parser("sweep", help="stepped-sine (or independent-point) FMU frequency sweep")
    _add_design_options(p)
    _add_study_options(p)
    _add_sweep_options(p, "results/sweep")
    p.set_defaults(func=cmd_sweep)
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
    p = sub.add_parser(
        "grid",
        aliases=["study"],
        help="parameter grid (e.g. b x C_k x e_a) of FMU sweeps into one tidy table",
    )
    _add_design_options(p)
    _add_grid_options(p)
    _add_sweep_options(p, "results/grid")
    p.set_defaults(func=cmd_grid)
    p = sub.add_parser(
        "map", help="rattle and stability map: regime boundaries over Omega and one design field"
    )
    _add_design_options(p)
    from harness.maps.cli import add_arguments as add_map_arguments

    add_map_arguments(p)
    _add_parallel_options(p)
    p.set_defaults(func=cmd_map)
    p = sub.add_parser("hbm", help="harmonic-balance frequency response (reference solver)")
    _add_design_options(p)
    _add_study_options(p)
    _add_hbm_options(p)
    p.set_defaults(func=cmd_hbm)
    p = sub.add_parser("drivetrain", help="engine - gear set - vehicle run-up (SSP) and its order analysis")
    from harness.drivetrain.cli import add_arguments as add_drivetrain_arguments

    add_drivetrain_arguments(p)
    p.set_defaults(func=cmd_drivetrain)
    return parser


def _add_hbm_options(p: argparse.ArgumentParser) -> None:
    from harness.hbm.cli import add_arguments

    add_arguments(p)


class Terminated(KeyboardInterrupt):
    """SIGTERM (a batch scheduler, a container runtime, a CI timeout): answered as Ctrl-C is,
    so the run stops its workers, says what is saved, and leaves nothing behind."""


def _raise_terminated(signum, frame) -> None:
    raise Terminated()


@contextlib.contextmanager
def _sigterm_as_interrupt():
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def main(argv: list[str] | None = None) -> int:
    from gearset.errors import ParameterError, SimulationError
    from gearset.kernel import HAVE_NUMBA, INTERPRETED_WARNING

    args = build_parser().parse_args(argv)
    if not HAVE_NUMBA:
        print(f"warning: {INTERPRETED_WARNING}", file=sys.stderr)
    try:
        with _sigterm_as_interrupt():
            return args.func(args)
    except ParameterError as exc:
        print(f"error: invalid {exc.context}: {'; '.join(exc.problems)}", file=sys.stderr)
        return 2
    except SimulationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        print(interrupted_message(getattr(args, "out", None), hasattr(args, "resume")), file=sys.stderr)
        return 128 + (signal.SIGTERM if isinstance(exc, Terminated) else signal.SIGINT)
