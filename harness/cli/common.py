"""The options several commands share, and what turns them into library objects: the design
(a preset or a JSON file, with overrides), the paper's dimensionless study values, a sweep's
options and the Dask client."""

from __future__ import annotations

import argparse

from harness.cli_checks import MAX_POINTS, check_point_count, check_workers

#: the paper's dimensionless study values: option name and meaning
STUDY_VALUES = (
    ("b", "backlash b"),
    ("ck", "stiffness ratio C_k"),
    ("em", "mean TE e_m"),
    ("ea", "TE amplitude e_a"),
)


def add_design_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--preset", default="ravigneaux_reference", help="named parameter set")
    p.add_argument("--params", help="parameter JSON file (instead of --preset)")
    p.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a design parameter in SI units, by its design field or its FMU name: "
        "backlash=1e-4 or mesh.backlash=1e-4",
    )


def design(args: argparse.Namespace):
    from gearset.errors import ParameterError
    from gearset.params_io import apply_overrides, load_design
    from gearset.presets import PRESETS, preset
    from gearset_fmu.interface import design_field_names

    if not args.params and args.preset not in PRESETS:
        raise ParameterError(
            [f"--preset {args.preset!r} is unknown; choose from {', '.join(PRESETS)}"], "preset"
        )
    aliases = design_field_names()  # the FMU's names are accepted too
    d = load_design(args.params, aliases) if args.params else preset(args.preset)
    return apply_overrides(d, args.set or [], aliases)


def add_study_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("dimensionless study values (the paper's; lengths in b_d, override --set)")
    for name, what in STUDY_VALUES:
        g.add_argument(f"--{name}", type=float, default=None, help=f"dimensionless {what}")


def study_design(args: argparse.Namespace):
    """The design with the dimensionless study values applied, checked for the FMU."""
    from gearset.presets import with_dimensionless
    from gearset_fmu.interface import fmu_start_values

    d = with_dimensionless(
        design(args), backlash=args.b, stiffness_ratio=args.ck, te_mean=args.em, te_amplitude=args.ea
    )
    d.network()  # validate now: one clear message for out-of-range values
    fmu_start_values(d)  # and one for a design the FMU does not model
    return d


def add_parallel_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("parallel work")
    g.add_argument("--serial", action="store_true", help="run in this process (no Dask)")
    g.add_argument("--workers", type=int, default=2, help="local Dask worker processes")
    g.add_argument("--scheduler", help="tcp://HOST:PORT of an existing Dask cluster")


def add_output_options(g, out: str, what: str = "the results") -> None:
    g.add_argument("--resume", action="store_true", help="continue an interrupted run in --out")
    g.add_argument("--overwrite", action="store_true", help=f"replace {what} already in --out")
    g.add_argument("--out", default=out, help="output folder")


def add_sweep_options(p: argparse.ArgumentParser, out: str) -> None:
    from harness.sweeps.options import add_fmu_argument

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
    g.add_argument("--force", action="store_true", help=f"allow more than {MAX_POINTS} points per direction")
    add_fmu_argument(g)
    add_output_options(g, out)
    add_parallel_options(p)


def sweep_options(args: argparse.Namespace):
    from harness.sweeps.steady import SteadyOptions
    from harness.sweeps.sweep import PLANET_1_MESHES, SweepOptions

    check_workers(args)
    check_point_count(args.omega_min, args.omega_max, args.omega_step, args.force)
    given = ("samples_per_period", "tolerance", "min_periods", "max_periods", "max_order")
    steady = SteadyOptions(**{name: getattr(args, name) for name in given})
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
        fmu=args.fmu,
    )


def client(args: argparse.Namespace):
    """A context giving the Dask client the options ask for (None: --serial)."""
    from contextlib import nullcontext

    from harness.cluster.local import dask_client

    if args.serial and not args.scheduler:
        return nullcontext(None)
    return dask_client(args.scheduler, args.workers)
