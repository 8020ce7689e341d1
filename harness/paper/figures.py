"""``python -m harness figures``: the paper's Figs. 4-8 on the reconstructed set, each claim judged
three times (``claims``), what the paper leaves open measured, and its free parameters fitted.

Phases (each prints its progress; every result is a file, so ``resume`` skips what is done):
1-3. the study's pipeline (``harness.comparison.pipeline``, as for the main job): the FMU models
   built once; the FMU's stepped sweeps up and down per design (refined to ``fine_step`` within
   ``fine_margin`` of each range the paper reports), with the Fig. 8 time histories, the linear
   set's FMU response at the paper's resonances and the describing-function continuation per
   design under every reading of the open parameters beside them; the converged HBM per design
   (H = ``hbm_harmonics``, Floquet stability, seeded by every steady FMU point and started from
   describing-function solutions) and its metrics against the sweeps (``metrics.json`` beside each
   design's sweeps);
4. the fit: a golden-section refinement of the damping ratio around the best grid reading;
5. claims.json / claims.md, fit.json, the figures (PNG) and their data (CSV).

Amplitudes: half peak-to-peak of delta_s2b1 in b_d; Omega = w / w_d; time tau = w_d t.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path
from typing import Any

from harness.paper import methods
from harness.paper.answers import BranchAnswer, Solution
from harness.paper.claims import (
    PAPER_RESONANCES,
    MethodAnswers,
)
from harness.paper.designs import (
    FAMILIES,
    FIG8_CASES,
    PaperDesign,
    family_point,
    figure_designs,
    fitted_designs,
)
from harness.paper.figure_options import (  # noqa: F401 - FigureOptions and plan: public here
    ALL_FIGURES,
    LINEAR_MESHES,
    MESH,
    FigureOptions,
    figure_options,
    linear_design,
    plan,
)
from harness.paper.fit import fit_residuals, open_parameters, run_fit  # noqa: F401
from harness.paper.open_parameters import BASE, OpenParameters


# --- the run --------------------------------------------------------------------------------------
class _Run:
    """The designs of one figures run through the pipeline, and the answers read from its files."""

    def __init__(
        self,
        options: FigureOptions,
        out: Path,
        client,
        resume: bool,
        reading: OpenParameters = BASE,
        points: list[PaperDesign] | None = None,
        folder: str = "",
    ) -> None:
        """reading / points / folder: the designs run by the FMU and the HBM (the base reading
        of the figures' designs, or e.g. the fitted reading of a few under ``folder``)."""
        self.options, self.out, self.client, self.resume = options, out, client, resume
        self.points = points if points is not None else figure_designs(options.figures)
        self.designs = {p: p.design(reading) for p in self.points}
        self.root = out / folder if folder else out
        self.result = None

    def df_path(self, reading: OpenParameters, p: PaperDesign) -> Path:
        return self.out / "describing_function" / reading.key / f"{p.key}.json"

    def cases(self, linear: bool) -> list:
        """Per design its sweeps and converged HBM (started also from describing-function
        solutions); with ``linear``, the linear set's FMU points at the paper's resonances."""
        from harness.comparison.pipeline import Case, model_state_size
        from harness.paper.tasks import DescribingFunctionGuesses

        o = self.options
        guesses = DescribingFunctionGuesses(o.omega_min, o.omega_max, o.df_points)
        cases = [
            Case(
                p.key,
                d,
                o.sweep_options(p, model_state_size(d)),
                self.root / "fmu" / p.key,
                o.reference_spec(),
                (o.omega_min, o.omega_max),
                guesses=guesses,
            )
            for p, d in self.designs.items()
        ]
        if linear:
            cases.append(Case("linear", linear_design(), o.linear_options(), self.out / "fmu" / "linear"))
        return cases

    def more_tasks(self, models: dict[str, Any]) -> list[tuple]:
        """The Fig. 8 time histories and the describing function under every reading."""
        from harness.paper.tasks import describing_function_task, fig8_task

        o, tasks = self.options, []
        if "fig8" in o.figures:
            folder = self.out / "fmu" / "fig8"
            for b, w in FIG8_CASES:
                if self.resume and (folder / f"fig8_b{b:g}_Omega{w:g}.json").exists():
                    continue
                model = models[family_point("b", b).key]
                args = (model, b, w, o.fig8_settle, o.fig8_keep, o.fig8_spp, o.steady, str(folder))
                tasks.append((fig8_task, args, {}))
        for reading in o.readings():
            for p in self.points:
                path = self.df_path(reading, p)
                if not (self.resume and path.exists()):
                    args = (p, reading, o.omega_min, o.omega_max, o.df_points, str(path))
                    tasks.append((describing_function_task, args, {}))
        return tasks

    def run(self, phases=None, linear: bool = True, more: bool = True) -> None:
        from harness.comparison.pipeline import run_pipeline

        more_tasks = self.more_tasks if more else None
        self.result = run_pipeline(
            self.cases(linear), self.client, self.resume, phases, more_tasks=more_tasks
        )

    def df_answers(
        self, reading: OpenParameters, points: list[PaperDesign] | None = None
    ) -> dict[PaperDesign, BranchAnswer]:
        """The describing function's answers under one reading (run here if not on disk)."""
        from harness.paper.tasks import describing_function_task
        from harness.sweeps.tasks import run_tasks

        o = self.options
        points = self.points if points is None else points
        todo = [p for p in points if not self.df_path(reading, p).exists()]
        run_tasks(
            [
                (
                    describing_function_task,
                    (p, reading, o.omega_min, o.omega_max, o.df_points, str(self.df_path(reading, p))),
                    {},
                )
                for p in todo
            ],
            self.client,
        )
        return {p: methods.load_answer(self.df_path(reading, p)) for p in points}

    def hbm_answers(self) -> dict[PaperDesign, BranchAnswer]:
        cases = self.result.cases
        return {p: methods.hbm(cases[p.key].reference, d) for p, d in self.designs.items()}

    def fmu_answers(self) -> dict[PaperDesign, Any]:
        from harness.sweeps.sweep import load_sweep

        cases = self.result.cases
        return {
            p: methods.sweeps(load_sweep(cases[p.key].case.folder, cases[p.key].case.sweep), d)
            for p, d in self.designs.items()
        }

    def fig8(self) -> dict[tuple[float, float], dict[str, Any]]:
        from harness.paper.tasks import load_fig8

        out = {}
        if "fig8" in self.options.figures:
            for b, w in FIG8_CASES:
                got = load_fig8(self.out / "fmu" / "fig8", b, w)
                if got is not None:
                    out[b, w] = {"summary": got[0], "data": got[1]}
        return out

    def linear_fmu(self) -> dict[float, dict[str, float]]:
        from harness.sweeps.sweep import load_sweep

        cols = load_sweep(self.out / "fmu" / "linear", self.options.linear_options()).get("independent")
        if cols is None:
            return {}
        return {
            w: {m: float(cols[f"{m}.amplitude"][i]) for m in LINEAR_MESHES}
            for i, w in enumerate(PAPER_RESONANCES)
            if i < len(cols["omega"])
        }


def method_answers(
    method: str,
    per_design: dict[PaperDesign, Any],
    fig8: dict[tuple[float, float], tuple[Solution, ...]] | None,
    linear: dict[float, dict[str, float]],
    resonances: tuple[float, ...],
    omega_range: tuple[float, float],
    reference: MethodAnswers | None = None,
) -> MethodAnswers:
    """One method's answers arranged as the claims read them; the Fig. 8 solutions of a branch
    method are its solutions at each case on the b family. reference: the FMU's answers at the
    same reading, which a branch method is compared with point by point."""
    fams = {}
    for family, values in FAMILIES.values():
        fams[family] = tuple(
            (v, per_design[family_point(family, v)]) for v in values if family_point(family, v) in per_design
        )
    if fig8 is None:
        fig8 = {
            (b, w): tuple(per_design[family_point("b", b)].solutions_at(w))
            for b, w in FIG8_CASES
            if family_point("b", b) in per_design
        }
    gaps = {
        b: per_design[family_point("b", b)].half_gap
        for b, _ in FIG8_CASES
        if family_point("b", b) in per_design
    }
    return MethodAnswers(method, fams, fig8, linear, resonances, omega_range, gaps, reference)


def truth_at_fit(options: FigureOptions, out: Path, client, resume: bool, fit: dict[str, Any]) -> dict | str:
    """Where the describing function's best fit brings every range end within the tolerance,
    the FMU and the converged HBM on the fitted designs at that reading, and the range claims
    judged on them; otherwise why not, with the number."""
    from harness.paper import claims_table

    if not fit["within_tolerance"]:
        return (
            f"not run: the best fit leaves a range end {fit['largest_end_distance']:.3g} from the "
            f"paper's (more than {fit['tolerance']:g})"
        )
    points = [p for p in fitted_designs() if p in figure_designs(options.figures)]
    at = _Run(options, out, client, resume, fit["reading"], points, "at_fit")
    at.run(linear=False, more=False)
    per = {"hbm": at.hbm_answers(), "fmu": at.fmu_answers()}
    resonances = methods.in_phase_resonances(at.designs[points[0]])
    omega_range = (options.omega_min, options.omega_max)
    answers = {m: method_answers(m, a, {}, {}, resonances, omega_range) for m, a in per.items()}
    keys = ("double_valued_b", "double_valued_ck", "effects_b")
    return {r["key"]: {m: r[m] for m in per} for r in claims_table.evaluate(answers) if r["key"] in keys}


OPTIONS_FILE = "figures_options.json"
#: The folders a run fills (its tasks' files), removed when a run starts afresh.
RESULT_FOLDERS = ("fmu", "describing_function", "at_fit")


def check_resume(out: Path, options: FigureOptions, resume: bool) -> None:
    """Record the options a run starts with; a resumed run must have the same ones (the files
    in ``out`` were made with them)."""
    from gearset.errors import ParameterError

    now = json.loads(json.dumps(dataclasses.asdict(options)))
    path = out / OPTIONS_FILE
    if not resume:  # a fresh run (an empty folder, or --overwrite): no result of another survives
        import shutil

        for name in RESULT_FOLDERS:
            shutil.rmtree(out / name, ignore_errors=True)
    if resume and path.exists():
        before = json.loads(path.read_text())
        changed = sorted(k for k in now.keys() | before.keys() if now.get(k) != before.get(k))
        if changed:
            raise ParameterError(
                [
                    f"--resume with other options than the run in {out} ({', '.join(changed)} differ): "
                    "give the same options, or --overwrite to start again"
                ],
                "figures options",
            )
    path.write_text(json.dumps(now, indent=2) + "\n")


def run_figures(
    options: FigureOptions = FigureOptions(),
    out: str | Path = "results/figures",
    client=None,
    resume: bool = False,
) -> dict[str, Any]:
    """Run every phase and write the figures, their data, claims.json and fit.json."""
    from harness.paper import claims_table, plots
    from harness.progress import Phases

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    check_resume(out, options, resume)
    t0 = time.perf_counter()
    run = _Run(options, out, client, resume)
    names = [
        "FMU build and kernel compile",
        "FMU sweeps, time histories, describing functions",
        "converged HBM",
    ]
    names += ["fit of the open parameters", "converged truth at the fitted reading"] if options.fit else []
    phases = Phases([*names, "claims and figures"])
    run.run(phases)
    timings = {k: round(v, 2) for k, v in run.result.timings_s.items()}
    scan = {r: run.df_answers(r) for r in options.readings()}
    fit = _fit(run, scan, phases, timings) if options.fit else None
    phases.start()
    t = time.perf_counter()
    per_method = {"describing_function": scan[BASE], "hbm": run.hbm_answers(), "fmu": run.fmu_answers()}
    fig8 = run.fig8()
    answers = _answers(run, per_method, fig8)
    rows = _write_claims(out, run, scan, answers, fit)
    omega_range = (options.omega_min, options.omega_max)
    drawn = plots.draw_all(
        out,
        options.figures,
        per_method,
        fig8,
        answers,
        linear_design(),
        omega_range,
        scan if options.fit else None,
    )
    timings["claims_and_figures"] = round(time.perf_counter() - t, 2)
    phases.finish()
    elapsed = time.perf_counter() - t0
    _write_metadata(out, run, claims_table.counts(rows), drawn, timings, elapsed)
    return {
        "out": str(out),
        "elapsed_s": elapsed,
        "claims": rows,
        "fit": fit,
        "counts": claims_table.counts(rows),
        "files": drawn,
    }


def _fit(run: _Run, scan, phases, timings: dict[str, float]) -> dict[str, Any]:
    """The fit of the open parameters, then the converged truth at the fitted reading."""
    phases.start()
    t = time.perf_counter()
    fit = run_fit(run, scan)
    timings["fit"] = round(time.perf_counter() - t, 2)
    phases.finish(f"best {fit['reading'].label()}, rms {fit['rms']:.3g}")
    phases.start()
    t = time.perf_counter()
    fit["truth_at_fit"] = truth_at_fit(run.options, run.out, run.client, run.resume, fit)
    timings["truth_at_fit"] = round(time.perf_counter() - t, 2)
    phases.finish(fit["truth_at_fit"] if isinstance(fit["truth_at_fit"], str) else "")
    return fit


def _linear_answer(
    reading: OpenParameters, method: str = "df", harmonics: int = 1
) -> dict[float, dict[str, float]]:
    """The linear set's mesh amplitudes at the paper's resonances under one reading, by one
    method's own harmonic balance (the describing function's by default)."""
    design = PaperDesign(0.0, 0.0, 2.0).design(reading)
    return methods.harmonic_mesh_amplitudes(design, PAPER_RESONANCES, LINEAR_MESHES, method, harmonics)


def _answers(run: _Run, per_method: dict[str, Any], fig8: dict) -> dict[str, MethodAnswers]:
    """Every method's answers as the claims read them (the FMU's Fig. 8 from its time histories)."""
    resonances = methods.in_phase_resonances(run.designs[run.points[0]])
    omega_range = (run.options.omega_min, run.options.omega_max)
    fmu_fig8 = {
        k: (
            Solution(
                k[1],
                0.5 * (c["summary"]["max"] - c["summary"]["min"]),
                c["summary"]["min"],
                c["summary"]["max"],
            ),
        )
        for k, c in fig8.items()
    }
    linear = {  # each method's own answer on the linear set
        "describing_function": _linear_answer(BASE),
        "hbm": _linear_answer(BASE, "aft", run.options.hbm_harmonics),
        "fmu": run.linear_fmu(),
    }
    fmu = method_answers("fmu", per_method["fmu"], fmu_fig8, linear["fmu"], resonances, omega_range)
    out = {}
    for m, a in per_method.items():
        if m != "fmu":
            out[m] = method_answers(m, a, None, linear[m], resonances, omega_range, fmu)
    return out | {"fmu": fmu}


def _write_claims(out: Path, run: _Run, scan, answers: dict[str, MethodAnswers], fit) -> list[dict]:
    """open_parameters.json, claims.json / claims.md and fit.json (with the claims at the best reading)."""
    from harness.paper import claims_table

    resonances = methods.in_phase_resonances(run.designs[run.points[0]])
    omega_range = (run.options.omega_min, run.options.omega_max)

    def df_reading(r: OpenParameters, a: dict[PaperDesign, BranchAnswer]) -> MethodAnswers:
        return method_answers("describing_function", a, None, _linear_answer(r), resonances, omega_range)

    readings = {r.label(): df_reading(r, a) for r, a in scan.items()}
    if fit is not None and fit["reading"] not in scan:  # the fitted reading is a reading too
        readings[fit["reading"].label()] = df_reading(fit["reading"], run.df_answers(fit["reading"]))
    (out / "open_parameters.json").write_text(json.dumps(open_parameters(scan), indent=2) + "\n")
    rows = claims_table.evaluate(answers, readings)
    (out / "claims.json").write_text(json.dumps(rows, indent=2) + "\n")
    (out / "claims.md").write_text(claims_table.markdown(rows) + "\n")
    if fit is not None:
        best = df_reading(fit["reading"], run.df_answers(fit["reading"]))
        fit_rows = claims_table.evaluate({"describing_function": best}, {})
        fit["claims_at_best"] = {r["key"]: r["describing_function"] for r in fit_rows}
        fit["best_label"] = fit.pop("reading").label()
        (out / "fit.json").write_text(json.dumps(fit, indent=2) + "\n")
    return rows


def _write_metadata(out: Path, run: _Run, counts, drawn, timings: dict[str, float], elapsed: float) -> None:
    from harness.results import write_metadata

    client = run.client
    write_metadata(
        out / "figures.json",
        run.designs[run.points[0]],
        options=dataclasses.asdict(run.options),
        designs={p.key: dataclasses.asdict(p) for p in run.points},
        mesh=MESH,
        units={"omega": "w / w_d", "amplitude": "half peak-to-peak delta / b_d", "time": "tau = w_d t"},
        counts=counts,
        files=drawn,
        timings_s=timings,
        elapsed_s=elapsed,
        dask=None if client is None else str(client.scheduler_info().get("address")),
    )


__all__ = ["FigureOptions", "figure_options", "fit_residuals", "method_answers", "plan", "run_figures"]
