"""The compare job: every study through the pipeline (``pipeline``: stepped FMU sweeps up and
down on Dask workers, the harmonic-balance reference seeded by the sweeps' steady states, the
metrics), then each study's tables, text and figure, and one summary of all studies.

Files per study (``<out>/<study>/``): sweep_up.csv, sweep_down.csv (the FMU points, with the
model state at each point's end) and the perturbed twin's in perturbed/, hbm_reference.json,
hbm_branches.csv, hbm_projections.csv, metrics.json, metrics.txt, compare.png and compare.json
(parameters, model hash, versions, command line, timings). ``<out>/summary.json`` and
``summary.txt`` put the studies side by side.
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

from harness.comparison.hbm_reference import ReferenceSpec, branch_table
from harness.comparison.metrics import MetricOptions
from harness.comparison.pipeline import Case, CaseResult, model_state_size, run_pipeline
from harness.comparison.plots import comparison_figure
from harness.comparison.studies import Study, study
from harness.comparison.types import HbmReference
from harness.progress import Phases
from harness.results import write_csv


@dataclass(frozen=True)
class CompareOptions:
    """studies: names in ``studies.STUDIES``. step: Omega step of the sweeps (None: each
    study's). reference / metrics: the HBM reference and the metric thresholds. perturbation:
    relative change of every study's input torque (0: as designed; to show which counts turn on
    the last bits of the run). fmu: the FMU packaging that runs the sweeps (sweeps.FMU_KINDS)."""

    studies: tuple[str, ...] = ("paper", "showcase")
    step: float | None = None
    reference: ReferenceSpec = field(default_factory=ReferenceSpec)
    metrics: MetricOptions = field(default_factory=MetricOptions)
    perturbation: float = 0.0
    fmu: str = "python"

    def __post_init__(self) -> None:
        from gearset.errors import ParameterError
        from harness.comparison.studies import STUDIES
        from harness.sweeps.options import FMU_KINDS

        problems = []
        unknown = [n for n in self.studies if n not in STUDIES]
        if unknown or not self.studies:
            problems.append(f"studies {unknown or '(none)'}: choose from {', '.join(STUDIES)}")
        if self.step is not None and not (self.step > 0 and math.isfinite(self.step)):
            problems.append(f"step = {self.step}: must be positive")
        if self.fmu not in FMU_KINDS:
            problems.append(f"fmu = {self.fmu!r}: choose from {', '.join(FMU_KINDS)}")
        if not (math.isfinite(self.perturbation) and abs(self.perturbation) < 1e-3):
            problems.append(f"perturbation = {self.perturbation}: must be finite and below 1e-3")
        if problems:
            raise ParameterError(problems, "compare options")


def compare_options(
    studies: tuple[str, ...] | None = None,
    step: float | None = None,
    harmonics: int = 8,
    max_points: int = 150,
    perturbation: float = 0.0,
    force: bool = False,
    fmu: str = "python",
) -> CompareOptions:
    """The main job's options from what a user gives: the studies (None: all), the Omega step
    (None: each study's; more than ``MAX_POINTS`` per direction only with ``force``), the HBM's
    H and points per branch from the range ends (half that per seeded branch)."""
    from gearset.errors import ParameterError
    from harness.comparison.studies import STUDIES
    from harness.sweeps.options import check_point_count

    names = tuple(studies or STUDIES)
    unknown = [n for n in names if n not in STUDIES]
    if unknown:
        raise ParameterError([f"--study {', '.join(unknown)}: choose from {', '.join(STUDIES)}"], "study")
    spec = ReferenceSpec.with_budget(harmonics, max_points)
    options = CompareOptions(studies=names, step=step, reference=spec, perturbation=perturbation, fmu=fmu)
    if step is not None:
        for n in names:
            check_point_count(STUDIES[n].omega_min, STUDIES[n].omega_max, step, force)
    return options


def sweep_options(s: Study, step: float | None, mesh: str, design, fmu: str = "python"):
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
        fmu=fmu,
    )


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


def study_case(s: Study, options: CompareOptions, out: Path) -> Case:
    """A study as a case of the pipeline: swept twice (as designed and as a perturbed twin)
    and referenced over its own range, into ``out/<name>``."""
    design = s.design()
    return Case(
        s.name,
        design,
        sweep_options(s, options.step, options.reference.mesh, design, options.fmu),
        out / s.name,
        options.reference,
        (s.omega_min, s.omega_max),
        twin=True,
        perturbation=options.perturbation,
    )


def run_compare(
    options: CompareOptions = CompareOptions(),
    out: str | Path = "results/compare",
    client=None,
    resume: bool = False,
    progress: bool = True,
    overwrite: bool = False,
) -> dict[str, Any]:
    """The pipeline over every study, then each study's files and the summary. ``overwrite``:
    first remove what an earlier run left in ``out`` (``remove_previous_results``)."""
    out = Path(out)
    if overwrite:
        remove_previous_results(out)
    t0 = time.perf_counter()
    phases = Phases(
        ["FMU build and kernel compile", "FMU sweeps", "harmonic-balance reference", "metrics and figures"],
        stream=None if progress else io.StringIO(),
    )
    cases = [study_case(study(name), options, out) for name in options.studies]
    result = run_pipeline(cases, client, resume, phases, progress, metrics=options.metrics)
    phases.start()
    t1 = time.perf_counter()
    summary = {name: _write_study(study(name), r, options.reference) for name, r in result.cases.items()}
    timings = result.timings_s | {"metrics_and_plots": time.perf_counter() - t1}
    phases.finish()
    timings["total"] = time.perf_counter() - t0
    table = format_summary(summary)
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.json").write_text(json.dumps({"studies": summary, "timings_s": timings}, indent=2) + "\n")
    (out / "summary.txt").write_text(table + "\n")
    return {"summary": summary, "table": table, "timings_s": timings, "out": str(out)}


def _write_study(s: Study, r: CaseResult, spec: ReferenceSpec) -> dict:
    """A study's files beside its sweeps, reference and metrics; its summary line."""
    from harness.results import write_metadata
    from harness.sweeps.sweep import sweep_metadata

    folder, ref = r.case.folder, r.reference
    (folder / "metrics.txt").write_text(format_metrics(s, r.metrics) + "\n")
    write_csv(folder / "hbm_branches.csv", branch_table(ref))
    write_csv(folder / "hbm_projections.csv", projection_table(ref))
    _figure(folder / "compare.png", s, r)
    sweep_result = {
        "model_hash": r.runs[0]["model_hash"],
        "elapsed_s": {run["direction"]: run["elapsed_s"] for run in r.runs},
        "resumed_points": {run["direction"]: run["resumed_points"] for run in r.runs},
    }
    branches = [
        {
            "index": b.index,
            "period": b.period,
            "origin": b.origin,
            "status": b.status,
            "points": len(b.points),
        }
        for b in ref.branches
    ]
    write_metadata(
        folder / "compare.json",
        r.case.design,
        study=asdict(s),
        **sweep_metadata(r.case.sweep, r.model, sweep_result),
        hbm={"spec": asdict(spec), "work": ref.work, "branches": branches},
    )
    return _headline(r.metrics)


def projection_table(ref: HbmReference) -> dict[str, np.ndarray]:
    """The projections of the FMU's steady states as CSV columns (NaN: not computed or none)."""
    rows = [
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
    names = ("omega", "period", "converged", "amplitude", "stable", "branch", "arclength")
    return {c: np.array([row[i] for row in rows]) for i, c in enumerate(names)}


def _figure(path: Path, s: Study, r: CaseResult) -> None:
    """The overlay with the contact-loss and double-sided-impact levels of the static deflection."""
    from gearset import assemble, static_equilibrium
    from gearset.presets.reference import dominant_resonances

    design, mesh = r.case.design, r.case.mesh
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
    comparison_figure(path, r.sweeps, r.reference, s.label(), mesh, hb, levels, resonances)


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
