"""The compare job: for each study, stepped FMU sweeps up and down (fmpy, on Dask workers), the
harmonic-balance reference seeded by the sweeps' steady states, the metrics and the figure,
written to one folder per study, and one summary of all studies.

Files per study (``<out>/<study>/``): sweep_up.csv, sweep_down.csv (the FMU points, with the
model state at each point's end), hbm_branches.csv, hbm_projections.csv, metrics.json,
metrics.txt, compare.png and compare.json (parameters, model hash, versions, command line,
timings). ``<out>/summary.json`` and ``summary.txt`` put the studies side by side.
"""

from __future__ import annotations

import io
import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from harness.comparison.hbm_reference import ReferenceSpec, Seed, branch_table, run_reference
from harness.comparison.metrics import MetricOptions, compare
from harness.comparison.plots import comparison_figure
from harness.comparison.studies import Study, study
from harness.comparison.types import PERIODIC, HbmReference, SweepPoint
from harness.progress import FileProgress, Phases, Progress

#: the sub-folder of a study's perturbed twin sweep
TWIN = "perturbed"


@dataclass(frozen=True)
class CompareOptions:
    """studies: names in ``studies.STUDIES``. step: Omega step of the sweeps (None: each
    study's). reference / metrics: the HBM reference and the metric thresholds. perturbation:
    relative change of every study's input torque (0: as designed; to show which counts turn on
    the last bits of the run)."""

    studies: tuple[str, ...] = ("paper", "showcase")
    step: float | None = None
    reference: ReferenceSpec = field(default_factory=ReferenceSpec)
    metrics: MetricOptions = field(default_factory=MetricOptions)
    perturbation: float = 0.0

    def __post_init__(self) -> None:
        from gearset.errors import ParameterError
        from harness.comparison.studies import STUDIES

        problems = []
        unknown = [n for n in self.studies if n not in STUDIES]
        if unknown or not self.studies:
            problems.append(f"studies {unknown or '(none)'}: choose from {', '.join(STUDIES)}")
        if self.step is not None and not (self.step > 0 and math.isfinite(self.step)):
            problems.append(f"step = {self.step}: must be positive")
        if not (math.isfinite(self.perturbation) and abs(self.perturbation) < 1e-3):
            problems.append(f"perturbation = {self.perturbation}: must be finite and below 1e-3")
        if problems:
            raise ParameterError(problems, "compare options")


def model_state_size(design) -> int:
    """Entries of the model's state [q, q', phi] for a design: 2 n + 1."""
    from gearset import assemble

    return 2 * assemble(design.network()).n_dof + 1


def sweep_options(s: Study, step: float | None, mesh: str, design):
    """Stepped sweeps of the study, recording the compared mesh first and the model's state."""
    from harness.sweeps.steady import SteadyOptions
    from harness.sweeps.sweep import PLANET_1_MESHES, SweepOptions

    meshes = (mesh, *[m for m in PLANET_1_MESHES if m != mesh])
    size = model_state_size(design)
    # a tighter steady-state tolerance than a plain sweep's: the showcase's amplitudes go down
    # to 1e-3 b_d, and near a fold the motion settles slowly
    steady = SteadyOptions(tolerance=1e-4, max_periods=300)
    # the main job detects on communication samples: on the FMU's per-cycle outputs the detector
    # compares other numbers, and 12 of its 334 points (slow transients near the 300-period
    # limit) get another label
    return SweepOptions(
        omega_min=s.omega_min,
        omega_max=s.omega_max,
        step=step or s.step,
        meshes=meshes,
        steady=steady,
        state_size=size,
        source="cycles",
    )


def points_and_seeds(
    out: Path, options, mesh: str, twin: Path | None = None
) -> tuple[dict[str, list[SweepPoint]], list[Seed]]:
    """The sweep files of a study as typed points, and the steady ones' model states. ``twin``:
    the folder of the perturbed twin sweep, if one ran (its label changes mark fragile points)."""
    from harness.sweeps.robustness import fragile
    from harness.sweeps.sweep import STATUS_CODES, load_sweep, poincare_names, state_names

    status_names = {v: k for k, v in STATUS_CODES.items()}
    twins = load_sweep(twin, options) if twin is not None and twin.exists() else {}
    sweeps, seeds = {}, []
    for direction, cols in load_sweep(out, options).items():
        states = state_names(cols)
        weak = fragile(cols, twins.get(direction), options)
        pts = []
        for i in range(len(cols["omega"])):
            status = status_names[int(cols["status"][i])]
            order = int(cols["order"][i])
            poincare = tuple(
                float(cols[c][i]) for c in poincare_names(mesh, options) if math.isfinite(cols[c][i])
            )
            pts.append(
                SweepPoint(
                    direction,
                    int(cols["index"][i]),
                    float(cols["omega"][i]),
                    status,
                    order,
                    float(cols[f"{mesh}.amplitude"][i]),
                    poincare,
                    bool(weak[i]),
                )
            )
            state = tuple(float(cols[c][i]) for c in states)
            if status == PERIODIC and states and all(math.isfinite(v) for v in state):
                seeds.append(Seed(direction, int(cols["index"][i]), float(cols["omega"][i]), order, state))
        sweeps[direction] = pts
    return sweeps, seeds


def remove_previous_results(out: str | Path) -> None:
    """Delete what a compare run writes into ``out`` (every study's folder, the summary), so
    that ``--overwrite`` leaves no study of an earlier run beside this run's; other files stay."""
    import shutil

    from harness.comparison.studies import STUDIES

    out = Path(out)
    for name in STUDIES:
        shutil.rmtree(out / name, ignore_errors=True)
    for name in ("summary.json", "summary.txt"):
        (out / name).unlink(missing_ok=True)


def run_compare(
    options: CompareOptions = CompareOptions(),
    out: str | Path = "results/compare",
    client=None,
    resume: bool = False,
    progress: bool = True,
) -> dict[str, Any]:
    """Every study's sweeps (as parallel tasks), then every study's reference, then the files."""
    from harness.sweeps.robustness import PERTURBATION, perturbed
    from harness.sweeps.sweep import csv_path, fmu_model, run_direction
    from harness.sweeps.tasks import run_tasks

    out = Path(out)
    mesh = options.reference.mesh
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    plan = {}
    for name in options.studies:
        s = study(name)
        design = s.design()
        sopt = sweep_options(s, options.step, mesh, design)
        plan[name] = (s, design, sopt, out / name)
    phases = Phases(
        ["FMU build and kernel compile", "FMU sweeps", "harmonic-balance reference", "metrics and figures"],
        stream=None if progress else io.StringIO(),
    )
    phases.start("building the FMU if its sources changed")
    models = {name: fmu_model(design) for name, (_, design, _, _) in plan.items()}
    if options.perturbation:
        models = {name: perturbed(m, options.perturbation) for name, m in models.items()}
    timings["fmu"] = time.perf_counter() - t0
    phases.finish()
    tasks, files, total = [], [], 0
    for name, (_, _, sopt, folder) in plan.items():
        # each study twice: as given, and with the input torque a few ulps off (fragile labels)
        for model, where in ((models[name], folder), (perturbed(models[name]), folder / TWIN)):
            for d in sopt.directions:
                tasks.append((run_direction, (model, sopt, d), {"out": str(where), "resume": resume}))
                files.append(csv_path(where, d))
            total += len(sopt.grid()) * len(sopt.directions)
    phases.start(
        f"{total // 2} points up and down over {len(plan)} studies: {', '.join(plan)}, each run twice (the "
        f"second with the input torque changed by {PERTURBATION:g} relative, to find fragile labels)"
    )
    t1 = time.perf_counter()
    watcher = FileProgress(files, total, "FMU sweep points") if progress else None
    try:
        sweep_results = run_tasks(tasks, client)
    finally:
        if watcher:
            watcher.stop()
    timings["sweeps"] = time.perf_counter() - t1
    phases.finish()
    loaded = {
        name: points_and_seeds(folder, sopt, mesh, folder / TWIN)
        for name, (_, _, sopt, folder) in plan.items()
    }
    seeds_total = sum(len(seeds) for _, seeds in loaded.values())
    phases.start(
        f"H = {options.reference.harmonics}, branches from the range ends and from {seeds_total} "
        f"steady FMU states, at most {options.reference.max_points} points per branch"
    )
    t2 = time.perf_counter()
    ref_tasks = [
        (run_reference, (design, s.omega_min, s.omega_max, options.reference, tuple(loaded[name][1])), {})
        for name, (s, design, _, _) in plan.items()
    ]
    bar = Progress(len(ref_tasks), "HBM references", stream=None if progress else io.StringIO())
    references = dict(zip(plan, run_tasks(ref_tasks, client, on_done=lambda i, r: bar.advance())))
    bar.close()
    timings["hbm"] = time.perf_counter() - t2
    phases.finish(
        ", ".join(
            f"{n}: {len(r.branches)} branches, {r.work['points']} points" for n, r in references.items()
        )
    )
    phases.start()
    t3 = time.perf_counter()
    summary = {}
    for k, (name, (s, design, sopt, folder)) in enumerate(plan.items()):
        sweeps = loaded[name][0]
        m = compare(sweeps, references[name], options.metrics)
        runs = sweep_results[2 * k * len(sopt.directions) : (2 * k + 1) * len(sopt.directions)]
        summary[name] = _write_study(
            folder, s, design, sopt, models[name], runs, sweeps, references[name], m, options.reference
        )
    timings["metrics_and_plots"] = time.perf_counter() - t3
    phases.finish()
    timings["total"] = time.perf_counter() - t0
    table = format_summary(summary)
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps({"studies": summary, "timings_s": timings}, indent=2) + "\n")
    (out / "summary.txt").write_text(table + "\n")
    return {"summary": summary, "table": table, "timings_s": timings, "out": str(out)}


def _write_study(
    folder: Path, s: Study, design, sopt, model, runs, sweeps, ref: HbmReference, m: dict, spec: ReferenceSpec
) -> dict:
    from gearset import assemble, static_equilibrium
    from gearset.presets.reference import dominant_resonances
    from harness.results import write_csv, write_metadata
    from harness.sweeps.sweep import sweep_metadata

    mesh = sopt.meshes[0]
    (folder / "metrics.json").write_text(json.dumps(m, indent=2, default=float) + "\n")
    (folder / "metrics.txt").write_text(format_metrics(s, m) + "\n")
    write_csv(folder / "hbm_branches.csv", branch_table(ref))
    pcols = ("omega", "period", "converged", "amplitude", "stable", "branch", "arclength")
    proj = [
        (
            p.omega,
            p.period,
            float(p.converged),
            p.amplitude,
            np.nan if p.stable is None else float(p.stable),
            np.nan if p.branch is None else p.branch,
            p.arclength,
        )
        for p in ref.projections
    ]
    write_csv(
        folder / "hbm_projections.csv", {c: np.array([r[i] for r in proj]) for i, c in enumerate(pcols)}
    )
    system = assemble(design.network())
    k = system.mesh_index(mesh)
    b_d = design.length_scale
    hb = system.half_backlash[k] / b_d
    static = abs(float((system.mesh_matrix @ static_equilibrium(system) - system.te_mean)[k])) / b_d
    levels = {
        f"contact loss (A = static deflection - b/2 = {static - hb:.3g})": static - hb,
        f"double-sided impacts (A = static + b/2 = {static + hb:.3g})": static + hb,
    }
    resonances = tuple(float(w) for w in dominant_resonances(design))
    comparison_figure(folder / "compare.png", sweeps, ref, s.label(), mesh, hb, levels, resonances)
    sweep_result = {
        "model_hash": runs[0]["model_hash"],
        "elapsed_s": {r["direction"]: r["elapsed_s"] for r in runs},
        "resumed_points": {r["direction"]: r["resumed_points"] for r in runs},
    }
    write_metadata(
        folder / "compare.json",
        design,
        study=asdict(s),
        **sweep_metadata(sopt, model, sweep_result),
        hbm={
            "spec": asdict(spec),
            "work": ref.work,
            "branches": [
                {
                    "index": b.index,
                    "period": b.period,
                    "origin": b.origin,
                    "status": b.status,
                    "points": len(b.points),
                }
                for b in ref.branches
            ],
        },
    )
    return _headline(m)


def _headline(m: dict) -> dict:
    jumps = m["jumps"]
    return {
        "points": m["points"]["all"],
        "steady": m["points"]["steady"],
        "steady_with_hbm": m["points"]["steady_with_hbm"],
        "median_relative_error": m["amplitude_error"]["median_relative"],
        "max_relative_error": m["amplitude_error"]["max_relative"],
        "jumps": len(jumps),
        "jumps_matched": len(jumps) - m["unmatched_jumps"],
        "fragile_points": m["points"]["fragile"],
        "fragile_jumps": len(m["fragile_jumps"]),
        "unmatched_branch_ends": len(m["unmatched_branch_ends"]),
        "aperiodic_with_stable_hbm": m["aperiodic_with_stable_hbm"]["count"],
        "hbm_branches": m["hbm"]["branches"],
        "hbm_periods": m["hbm"]["periods"],
    }


def format_metrics(s: Study, m: dict) -> str:
    """One study's metrics as a short text."""
    p, a = m["points"], m["amplitude_error"]
    lines = [
        s.label(),
        f"FMU points {p['all']}: steady {p['steady']}, not settled {p['not_settled']}, "
        f"aperiodic {p['aperiodic']}; fragile {p['fragile']} (of them steady {p['fragile_steady']}), "
        "counted apart",
        f"HBM H = {m['hbm']['harmonics']}: {m['hbm']['branches']} branches of periods {m['hbm']['periods']}",
        f"amplitude error over {p['steady_with_hbm']} steady points with an HBM solution: median "
        f"{100 * a['median_relative']:.3g} %, max {100 * a['max_relative']:.3g} %",
        f"jumps: {len(m['jumps'])}, unmatched {m['unmatched_jumps']}; unmatched branch ends "
        f"{len(m['unmatched_branch_ends'])}; jumps from unsteady motion "
        f"{len(m['jumps_from_unsteady_motion'])}; jumps from or to a fragile point "
        f"{len(m['fragile_jumps'])}",
    ]
    for j in m["jumps"]:
        fold = "no fold" if j["matched_fold"] is None else f"fold at {j['matched_fold']:.4f}"
        lines.append(
            f"  {j['direction']:>4s} {j['omega_from']:.3f} -> {j['omega_to']:.3f}: {fold}"
            + (f" ({j['reason']})" if j["reason"] else "")
        )
    lines.append(
        f"aperiodic FMU points with a stable HBM solution (coexisting attractors): "
        f"{m['aperiodic_with_stable_hbm']['count']}"
    )
    return "\n".join(lines)


def format_summary(summary: dict[str, dict]) -> str:
    """The studies side by side."""
    head = (
        f"{'study':<10s} {'points':>6s} {'steady':>6s} {'w/ HBM':>6s} {'median err':>10s} {'max err':>8s} "
        f"{'jumps matched':>13s} {'aperiodic w/ stable HBM':>23s} {'fragile':>7s}"
    )
    lines = [head]
    for name, h in summary.items():
        lines.append(
            f"{name:<10s} {h['points']:>6d} {h['steady']:>6d} {h['steady_with_hbm']:>6d} "
            f"{100 * h['median_relative_error']:>9.3g}% {100 * h['max_relative_error']:>7.3g}% "
            f"{h['jumps_matched']:>6d} of {h['jumps']:<4d} {h['aperiodic_with_stable_hbm']:>23d} "
            f"{h['fragile_points']:>7d}"
        )
    return "\n".join(lines)
