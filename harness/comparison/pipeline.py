"""The one pipeline of a study: for each of its cases (one design each), the FMU's stepped
sweeps, the harmonic-balance reference seeded by the sweeps' steady states, and the metrics
of the one against the other. ``compare`` and ``figures`` consume its results.

Phases (each says what it does, through the caller's ``Phases``):
1. the FMU models are built (once; their hash names every result);
2. the sweeps of every case as parallel tasks (with a case's perturbed twin, which marks the
   fragile labels, and any other tasks the caller adds), each point appended to its CSV as it
   finishes;
3. every case's reference, written to ``<folder>/hbm_reference.json`` as each finishes, and its
   metrics to ``<folder>/metrics.json``.

Resume: a sweep continues from its files; a reference on disk is reused when it was made from
the same specification, range, model and seeds (its ``signature``), and recomputed otherwise;
a file whose content would not change is not rewritten.
"""

from __future__ import annotations

import hashlib
import io
import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from harness.comparison.hbm_reference import ReferenceSpec, Seed, run_reference
from harness.comparison.metrics import MetricOptions, compare
from harness.comparison.sweep_points import points_and_seeds
from harness.comparison.types import HbmReference, SweepPoint, reference_from_json, reference_to_json
from harness.progress import FileProgress, Phases, Progress

#: the sub-folder of a case's perturbed twin sweep
TWIN = "perturbed"
REFERENCE_FILE = "hbm_reference.json"
METRICS_FILE = "metrics.json"


@dataclass(frozen=True)
class Case:
    """One design of a study. key: its name. design: the design. sweep: its ``SweepOptions``
    (the compared mesh first). folder: where its files go. reference: the HBM reference over
    ``omega_range`` (None: sweeps only). twin: also sweep the design with the input torque
    ``PERTURBATION`` relative off, to mark fragile labels. perturbation: relative change of the
    input torque of the case itself (0: as designed). guesses: ``guesses(design)`` gives
    (Omega, rotation coefficients) the reference also starts from (a picklable callable)."""

    key: str
    design: Any
    sweep: Any
    folder: Path
    reference: ReferenceSpec | None = None
    omega_range: tuple[float, float] = (0.1, 2.0)
    twin: bool = False
    perturbation: float = 0.0
    guesses: Callable[[Any], tuple] | None = None

    @property
    def mesh(self) -> str:
        return self.sweep.meshes[0]


@dataclass(frozen=True)
class CaseResult:
    """What the pipeline gives for one case: its FMU model, the sweep tasks' results (one per
    direction), the typed sweep points, the steady states that seeded the reference, the
    reference and its metrics (None when the case has no reference)."""

    case: Case
    model: Any
    runs: tuple[dict[str, Any], ...]
    sweeps: dict[str, list[SweepPoint]]
    seeds: tuple[Seed, ...]
    reference: HbmReference | None = None
    metrics: dict[str, Any] | None = None


@dataclass(frozen=True)
class PipelineResult:
    """cases: key -> CaseResult. extra: the results of the caller's other tasks, in order.
    timings_s: wall time of the phases (fmu, sweeps, hbm)."""

    cases: dict[str, CaseResult]
    extra: list[Any] = field(default_factory=list)
    timings_s: dict[str, float] = field(default_factory=dict)


def model_state_size(design) -> int:
    """Entries of the model's state [q, q', phi] for a design: 2 n + 1."""
    from gearset import assemble

    return 2 * assemble(design.network()).n_dof + 1


def write_if_changed(path: Path, text: str) -> bool:
    """Write ``text`` whole, then rename (a file that exists is complete); leave a file that
    already holds it alone. Whether it wrote."""
    if path.exists() and path.read_text() == text:
        return False
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(text)
    tmp.replace(path)
    return True


def reference_signature(case: Case, model, model_hash: str, seeds: tuple[Seed, ...]) -> str:
    """Hash of everything a case's reference is made from: its specification, range and
    guesses, the model (hash and start values) and the seeds."""
    guesses = "" if case.guesses is None else repr(case.guesses)
    text = json.dumps(
        [asdict(case.reference), case.omega_range, model_hash, model.start_values, guesses]
        + [asdict(s) for s in seeds],
        sort_keys=True,
        default=str,
    )
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def reference_task(case: Case, seeds: tuple[Seed, ...]) -> HbmReference:
    """A case's reference (a worker runs it; the client writes its file)."""
    guesses = (
        case.guesses(case.design) if case.guesses is not None and case.reference.max_guess_branches else ()
    )
    return run_reference(case.design, *case.omega_range, case.reference, seeds, guesses)


def _on_disk(case: Case, signature: str) -> HbmReference | None:
    path = case.folder / REFERENCE_FILE
    if not path.exists():
        return None
    data = json.loads(path.read_text())
    return reference_from_json(data) if data.get("signature") == signature else None


class _Pipeline:
    """The phases of one run, with what each leaves for the next."""

    def __init__(self, cases, client, resume: bool, phases: Phases, progress: bool) -> None:
        self.cases = {c.key: c for c in cases}
        self.client, self.resume, self.phases, self.progress = client, resume, phases, progress
        self.timings: dict[str, float] = {}
        self.models: dict[str, Any] = {}

    def _timed(self, key: str, t0: float) -> None:
        self.timings[key] = time.perf_counter() - t0

    def build(self) -> None:
        from harness.sweeps.robustness import perturbed
        from harness.sweeps.sweep import fmu_model

        t0 = time.perf_counter()
        self.phases.start("building the FMU if its sources changed")
        for key, case in self.cases.items():
            model = fmu_model(case.design, packaging=case.sweep.fmu)
            self.models[key] = perturbed(model, case.perturbation) if case.perturbation else model
        self._timed("fmu", t0)
        self.phases.finish()

    def _sweep_tasks(self) -> tuple[list[tuple], list[Path], int, dict[str, slice]]:
        from harness.sweeps.robustness import perturbed
        from harness.sweeps.sweep import csv_path, run_direction

        tasks, files, total, own = [], [], 0, {}
        for key, case in self.cases.items():
            copies = [(self.models[key], case.folder)]
            if case.twin:
                copies.append((perturbed(self.models[key]), case.folder / TWIN))
            own[key] = slice(len(tasks), len(tasks) + len(case.sweep.directions))
            for model, where in copies:
                for d in case.sweep.directions:
                    tasks.append(
                        (run_direction, (model, case.sweep, d), {"out": str(where), "resume": self.resume})
                    )
                    files.append(csv_path(where, d))
                total += len(case.sweep.grid()) * len(case.sweep.directions)
        return tasks, files, total, own

    def sweep(self, more: list[tuple]) -> tuple[dict[str, tuple], list[Any]]:
        from harness.sweeps.robustness import PERTURBATION
        from harness.sweeps.tasks import run_tasks, run_tasks_with_progress

        tasks, files, total, own = self._sweep_tasks()
        points = sum(len(c.sweep.grid()) * len(c.sweep.directions) for c in self.cases.values())
        twins = [k for k, c in self.cases.items() if c.twin]
        detail = f"{points} points over {len(self.cases)} cases: {', '.join(self.cases)}"
        if twins:
            detail += (
                f"; {', '.join(twins)} run twice (the second with the input torque changed by "
                f"{PERTURBATION:g} relative, to find fragile labels)"
            )
        if more:
            detail += f"; and {len(more)} other tasks"
        t0 = time.perf_counter()
        self.phases.start(detail)
        if more and self.progress:
            results = run_tasks_with_progress([*tasks, *more], self.client, "tasks")
        else:
            watcher = FileProgress(files, total, "FMU sweep points") if self.progress else None
            try:
                results = run_tasks([*tasks, *more], self.client)
            finally:
                if watcher:
                    watcher.stop()
        self._timed("sweeps", t0)
        self.phases.finish()
        return {k: tuple(results[s]) for k, s in own.items()}, results[len(tasks) :]

    def references(self, loaded: dict[str, tuple], runs: dict[str, tuple]) -> dict[str, HbmReference]:
        from harness.sweeps.tasks import run_tasks

        todo, done, signatures = [], {}, {}
        for key, case in self.cases.items():
            if case.reference is None:
                continue
            seeds = tuple(loaded[key][1])
            signatures[key] = reference_signature(case, self.models[key], runs[key][0]["model_hash"], seeds)
            found = _on_disk(case, signatures[key]) if self.resume else None
            if found is None:
                todo.append((key, (reference_task, (case, seeds), {})))
            else:
                done[key] = found
        specs = {c.reference for c in self.cases.values() if c.reference is not None}
        seeds_total = sum(len(loaded[k][1]) for k in signatures)
        detail = ", ".join(
            f"H = {s.harmonics}, at most {s.max_points} points per branch" for s in sorted(specs, key=repr)
        )
        detail += f"; branches from the range ends and from {seeds_total} steady FMU states"
        if done:
            detail += f"; {len(done)} of {len(signatures)} references on disk"
        t0 = time.perf_counter()
        self.phases.start(detail)
        bar = Progress(len(todo), "HBM references", stream=None if self.progress else io.StringIO())

        def finished(i: int, reference: HbmReference) -> None:  # written as each arrives
            key = todo[i][0]
            data = {"signature": signatures[key]} | reference_to_json(reference)
            write_if_changed(self.cases[key].folder / REFERENCE_FILE, json.dumps(data) + "\n")
            bar.advance()

        computed = run_tasks([t for _, t in todo], self.client, on_done=finished)
        bar.close()
        done |= {key: r for (key, _), r in zip(todo, computed)}
        self._timed("hbm", t0)
        self.phases.finish(
            ", ".join(f"{k}: {len(r.branches)} branches, {r.work['points']} points" for k, r in done.items())
        )
        return done


def run_pipeline(
    cases: list[Case],
    client=None,
    resume: bool = False,
    phases: Phases | None = None,
    progress: bool = True,
    more_tasks: Callable[[dict[str, Any]], list[tuple]] | None = None,
    metrics: MetricOptions = MetricOptions(),
) -> PipelineResult:
    """Every case's sweeps, reference and metrics (see the module docstring). ``phases``: the
    caller's numbered phases, whose next three this run starts and finishes. ``more_tasks(models)``:
    other (function, args, kwargs) tasks run beside the sweeps (key -> FMU model)."""
    if phases is None:
        phases = Phases(["FMU build", "FMU sweeps", "harmonic-balance reference"], stream=io.StringIO())
    run = _Pipeline(cases, client, resume, phases, progress)
    run.build()
    runs, extra = run.sweep(more_tasks(dict(run.models)) if more_tasks else [])
    loaded = {
        key: points_and_seeds(c.folder, c.sweep, c.mesh, c.folder / TWIN if c.twin else None)
        for key, c in run.cases.items()
    }
    references = run.references(loaded, runs)
    results = {}
    for key, case in run.cases.items():
        ref = references.get(key)
        m = None if ref is None else compare(loaded[key][0], ref, metrics)
        if m is not None:
            write_if_changed(case.folder / METRICS_FILE, json.dumps(m, indent=2, default=float) + "\n")
        results[key] = CaseResult(
            case, run.models[key], runs[key], loaded[key][0], tuple(loaded[key][1]), ref, m
        )
    return PipelineResult(results, extra, run.timings)


__all__ = [
    "Case",
    "CaseResult",
    "PipelineResult",
    "TWIN",
    "model_state_size",
    "run_pipeline",
    "write_if_changed",
]
