"""FMU sweeps against the harmonic-balance reference: the HBM branch under a wall-time budget,
the overlay figure and the metrics table (amplitude error where a stable HBM solution
coexists, sweep jumps against HBM folds, and the non-periodic sweep points with the HBM's
stability verdict there). Amplitudes are half peak-to-peak mesh deflections in b_d."""

from __future__ import annotations

import json
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .sweep import DIRECTION_CODES, DOWN, INDEPENDENT, STATUS_CODES, UP

PERIODIC = STATUS_CODES["periodic"]


@dataclass(frozen=True)
class HbmSpec:
    """How the reference is computed. method / harmonics: as ``python -m harness hbm``.
    budget_s: wall-time budget per continuation, s (the run stops there and says so).
    ends: continuations started at 'low' (omega_min, tracing up) and/or 'high' (omega_max,
    tracing down), so a branch that stalls on one side still leaves the other side covered.
    step / max_step: arclength steps. stability: Floquet stability per point. mesh: mesh compared."""

    method: str = "df"
    harmonics: int = 1
    budget_s: float = 30.0
    ends: tuple[str, ...] = ("low", "high")
    step: float = 0.02
    max_step: float = 0.1
    stability: bool = True
    mesh: str = "s2b[1]"


class _OutOfTime(Exception):
    pass


def run_hbm(design, omega_min: float, omega_max: float, spec: HbmSpec, end: str = "low") -> dict[str, Any]:
    """One continuation of the reference solver. Returns plain data (picklable for workers):
    omega, branch, arclength, stable (1/0/nan), the compared mesh's mean/min/max/amplitude (b_d),
    fold frequencies, status and elapsed time."""
    import gearset

    from .hbm.continuation import correct
    from .hbm.gear_problem import GearHarmonicBalance
    from .hbm.options import ContinuationOptions, HarmonicOptions, NewtonOptions
    from .hbm.solve import ResponseOptions, frequency_response

    problem = GearHarmonicBalance(
        gearset.assemble(design.network()), HarmonicOptions(spec.method, spec.harmonics)
    )
    k = problem.system.mesh_index(spec.mesh)
    b_d = problem.scales.length
    cont = ContinuationOptions(step=spec.step, max_step=spec.max_step, max_points=100000)
    response = ResponseOptions(
        omega_min=omega_min, omega_max=omega_max, stability=spec.stability, continuation=cont
    )
    rows: list[list[float]] = []
    t0 = time.perf_counter()

    def on_point(rec) -> None:
        if rec.converged:
            m = rec.meshes
            stable = math.nan if rec.stability is None else float(rec.stability.stable)
            rows.append(
                [
                    rec.omega,
                    rec.branch,
                    rec.arclength,
                    stable,
                    m.mean[k] / b_d,
                    m.minimum[k] / b_d,
                    m.maximum[k] / b_d,
                    m.amplitude[k] / b_d,
                ]
            )
        if time.perf_counter() - t0 > spec.budget_s:
            raise _OutOfTime

    start = start_omega = None
    if end == "high":
        # solve at omega_max from the static guess, then trace down from there
        pt = correct(problem, problem.static_guess(), omega_max, NewtonOptions(max_iterations=50))
        if pt.converged:
            start, start_omega = pt.x, omega_max
    status, message, folds = "reached_end", "", []
    try:
        result = frequency_response(
            problem, response, start=start, start_omega=start_omega, on_point=on_point
        )
        status, message = result.status, result.message
        folds = [b.lam for b in result.bifurcations if b.kind == "fold"]
    except _OutOfTime:
        status, message = "budget", f"stopped at the {spec.budget_s:g} s budget"
        folds = fold_frequencies(rows)
    except Exception as exc:  # the reference must not take the sweeps down with it
        status, message = "failed", f"{type(exc).__name__}: {exc}"
        folds = fold_frequencies(rows)
    data = np.array(rows).reshape(-1, 8)
    return {
        "end": end,
        "status": status,
        "message": message,
        "folds": folds,
        "elapsed_s": time.perf_counter() - t0,
        "points": data.tolist(),
        "columns": ["omega", "branch", "arclength", "stable", "mean", "min", "max", "amplitude"],
        "omega_covered": [float(data[:, 0].min()), float(data[:, 0].max())] if len(data) else [],
    }


def fold_frequencies(rows: list[list[float]]) -> list[float]:
    """Turning points of omega along each traced branch (where d omega / ds changes sign)."""
    out = []
    data = np.array(rows).reshape(-1, 8)
    for b in np.unique(data[:, 1]):
        om = data[data[:, 1] == b, 0]
        d = np.diff(om)
        for i in np.nonzero(d[1:] * d[:-1] < 0)[0]:
            out.append(float(om[i + 1]))
    return out


# --- metrics ------------------------------------------------------------------------------------
def _segments(hbm: list[dict[str, Any]]) -> list[np.ndarray]:
    """HBM curves as arrays of (omega, stable, amplitude), one per continuation and branch."""
    out = []
    for run in hbm:
        data = np.array(run["points"]).reshape(-1, 8)
        for b in np.unique(data[:, 1]) if len(data) else []:
            seg = data[data[:, 1] == b]
            out.append(seg[:, [0, 3, 7]])
    return out


def hbm_solutions_at(hbm: list[dict[str, Any]], omega: float) -> list[tuple[float, bool]]:
    """(amplitude, stable) of every HBM solution at ``omega``, linearly interpolated on each
    piece of branch that brackets it (stable only if both neighbours are)."""
    sols = []
    for seg in _segments(hbm):
        om = seg[:, 0]
        for i in range(len(seg) - 1):
            lo, hi = sorted((om[i], om[i + 1]))
            if lo <= omega <= hi and hi > lo:
                f = (omega - om[i]) / (om[i + 1] - om[i])
                amp = seg[i, 2] + f * (seg[i + 1, 2] - seg[i, 2])
                sols.append((float(amp), bool(seg[i, 1] == 1 and seg[i + 1, 1] == 1)))
    return sols


def sweep_jumps(
    omega: np.ndarray, amplitude: np.ndarray, threshold: float
) -> list[tuple[float, float, float]]:
    """(omega before, omega after, amplitude change) wherever consecutive sweep points differ in
    amplitude by more than ``threshold`` (b_d)."""
    d = np.diff(amplitude)
    return [(float(omega[i]), float(omega[i + 1]), float(d[i])) for i in np.nonzero(np.abs(d) > threshold)[0]]


@dataclass(frozen=True)
class MetricOptions:
    """jump_threshold: amplitude change between neighbouring sweep points counted as a jump, b_d.
    fold_window: largest |sweep jump - HBM fold| distance for a match, in Omega."""

    jump_threshold: float = 0.5
    fold_window: float = 0.1


def metrics(
    sweeps: dict[str, dict[str, np.ndarray]],
    hbm: list[dict[str, Any]],
    mesh: str,
    options: MetricOptions = MetricOptions(),
) -> dict[str, Any]:
    """The comparison table, as data."""
    amp_key = f"{mesh}.amplitude"
    errors, verdicts, jumps = [], [], []
    folds = sorted({f for run in hbm for f in run["folds"]})
    for direction, cols in sweeps.items():
        om, amp, status, order = cols["omega"], cols[amp_key], cols["status"], cols["order"]
        for i in range(len(om)):
            sols = hbm_solutions_at(hbm, om[i])
            stable = [a for a, s in sols if s]
            if status[i] == PERIODIC and order[i] == 1 and stable:
                best = min(stable, key=lambda a: abs(a - amp[i]))
                errors.append(
                    {
                        "direction": direction,
                        "omega": float(om[i]),
                        "fmu": float(amp[i]),
                        "hbm": best,
                        "error": float(amp[i] - best),
                    }
                )
            if not (status[i] == PERIODIC and order[i] == 1):
                label = f"period-{int(order[i])}" if status[i] == PERIODIC else _status_name(status[i])
                hbm_says = (
                    "no HBM solution"
                    if not sols
                    else "a stable HBM solution coexists"
                    if stable
                    else "all HBM solutions unstable"
                )
                verdicts.append(
                    {"direction": direction, "omega": float(om[i]), "sweep": label, "hbm": hbm_says}
                )
        for a, b, change in sweep_jumps(om, amp, options.jump_threshold):
            mid = 0.5 * (a + b)
            near = min(folds, key=lambda f: abs(f - mid)) if folds else math.nan
            jumps.append(
                {
                    "direction": direction,
                    "between": [a, b],
                    "amplitude_change": change,
                    "nearest_hbm_fold": near,
                    "distance": abs(near - mid) if folds else math.nan,
                    "matched": bool(folds) and abs(near - mid) <= options.fold_window + abs(b - a) / 2,
                }
            )
    err = np.array([e["error"] for e in errors])
    counts: dict[str, int] = {}
    for v in verdicts:
        counts[v["sweep"]] = counts.get(v["sweep"], 0) + 1
    n_points = int(sum(len(c["omega"]) for c in sweeps.values()))
    return {
        "mesh": mesh,
        "points": n_points,
        "period_1_points": n_points - len(verdicts),
        "amplitude_error": {
            "points_with_stable_hbm": len(errors),
            "max_abs_b_d": float(np.abs(err).max()) if err.size else math.nan,
            "median_abs_b_d": float(np.median(np.abs(err))) if err.size else math.nan,
            "max_rel": float(max(abs(e["error"]) / max(abs(e["hbm"]), 1e-12) for e in errors))
            if errors
            else math.nan,
            "points": errors,
        },
        "jumps": jumps,
        "hbm_folds": folds,
        "non_period_1": {"counts": counts, "points": verdicts},
        "options": asdict(options),
    }


def _status_name(code: float) -> str:
    return {v: k for k, v in STATUS_CODES.items()}.get(int(code), "unknown")


def format_table(m: dict[str, Any], hbm: list[dict[str, Any]]) -> str:
    """The metrics as a short plain-text table."""
    a = m["amplitude_error"]
    lines = [
        f"mesh {m['mesh']}: {m['points']} sweep points, {m['period_1_points']} period-1",
        f"amplitude error (period-1 sweep points with a stable HBM solution: {a['points_with_stable_hbm']}): "
        f"max {a['max_abs_b_d']:.3g} b_d, median {a['median_abs_b_d']:.3g} b_d, "
        f"max relative {a['max_rel']:.3g}",
        "HBM: "
        + "; ".join(
            f"{r['end']} end {r['status']} ({r['message']}), Omega covered "
            f"{_range(r['omega_covered'])}, {len(r['points'])} points, {r['elapsed_s']:.1f} s"
            for r in hbm
        ),
        "HBM folds at Omega: " + (", ".join(f"{f:.3f}" for f in m["hbm_folds"]) or "none"),
        "sweep jumps:" + ("" if m["jumps"] else " none"),
    ]
    for j in m["jumps"]:
        lines.append(
            f"  {j['direction']:>5s} {j['between'][0]:.3f} -> {j['between'][1]:.3f}: "
            f"dA = {j['amplitude_change']:+.3f} b_d, nearest fold {j['nearest_hbm_fold']:.3f} "
            f"({'match' if j['matched'] else 'no match'})"
        )
    c = m["non_period_1"]["counts"]
    lines.append("not period-1: " + (", ".join(f"{k} {v}" for k, v in sorted(c.items())) or "none"))
    by_hbm: dict[str, int] = {}
    for v in m["non_period_1"]["points"]:
        by_hbm[v["hbm"]] = by_hbm.get(v["hbm"], 0) + 1
    if by_hbm:
        lines.append("  where HBM says: " + ", ".join(f"{k}: {v}" for k, v in by_hbm.items()))
    return "\n".join(lines)


def _range(r: list[float]) -> str:
    return f"{r[0]:.3f}..{r[1]:.3f}" if r else "none"


# --- figure -------------------------------------------------------------------------------------
def plot_overlay(
    path: str | Path,
    sweeps: dict[str, dict[str, np.ndarray]],
    hbm: list[dict[str, Any]],
    mesh: str,
    title: str = "",
    ax=None,
) -> None:
    """Sweep amplitudes over the HBM branches (solid stable, dashed unstable, folds marked)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(8, 4.5))
    first = {"stable": True, "unstable": True}
    for seg in _segments(hbm):
        om, st, amp = seg[:, 0], seg[:, 1], seg[:, 2]
        stable = st == 1
        # draw runs of equal stability so stable / unstable pieces join at their boundary
        start = 0
        for i in range(1, len(seg) + 1):
            if i == len(seg) or stable[i] != stable[start]:
                kind = "stable" if stable[start] else "unstable"
                ax.plot(
                    om[start : i + 1],
                    amp[start : i + 1],
                    "k-" if stable[start] else "k--",
                    lw=1,
                    label=f"HBM {kind}" if first[kind] else None,
                )
                first[kind] = False
                start = i
    folds = [(f, s) for run in hbm for f in run["folds"] for s in hbm_solutions_at([run], f)[:1]]
    if folds:
        ax.plot([f for f, _ in folds], [s[0] for _, s in folds], "kx", ms=7, label="HBM fold")
    styles = {UP: ("^", "tab:blue"), DOWN: ("v", "tab:red"), INDEPENDENT: ("o", "tab:green")}
    for direction, cols in sweeps.items():
        marker, colour = styles[direction]
        om, amp = cols["omega"], cols[f"{mesh}.amplitude"]
        p1 = (cols["status"] == PERIODIC) & (cols["order"] == 1)
        ax.plot(om, amp, "-", color=colour, lw=0.5, alpha=0.5)
        ax.plot(om[p1], amp[p1], marker, color=colour, ms=4, label=f"FMU {direction}, period-1")
        ax.plot(
            om[~p1],
            amp[~p1],
            marker,
            color=colour,
            ms=4,
            mfc="none",
            label=f"FMU {direction}, period-n / aperiodic",
        )
    ax.set_xlabel("Omega = w / w_d")
    ax.set_ylabel(f"{mesh} half peak-to-peak / b_d")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    if own:
        fig.tight_layout()
        fig.savefig(path, dpi=120)
        plt.close(fig)


def save_comparison(out: str | Path, m: dict[str, Any], hbm: list[dict[str, Any]], table: str) -> None:
    out = Path(out)
    (out / "metrics.json").write_text(json.dumps(m, indent=2, default=float) + "\n")
    (out / "metrics.txt").write_text(table + "\n")
    from .results import write_csv

    rows = [p + [i] for i, run in enumerate(hbm) for p in run["points"]]
    data = np.array(rows).reshape(-1, 9)
    names = ["omega", "branch", "arclength", "stable", "mean", "min", "max", "amplitude", "run"]
    write_csv(out / "hbm_branch.csv", {n: data[:, i] for i, n in enumerate(names)})


__all__ = [
    "DIRECTION_CODES",
    "HbmSpec",
    "MetricOptions",
    "fold_frequencies",
    "format_table",
    "hbm_solutions_at",
    "metrics",
    "plot_overlay",
    "run_hbm",
    "save_comparison",
    "sweep_jumps",
]


# --- the compare job ----------------------------------------------------------------------------
def run_compare(
    design,
    sweep_options,
    spec: HbmSpec = HbmSpec(),
    out: str | Path = "results/compare",
    client=None,
    resume: bool = False,
    progress: bool = True,
    metric_options: MetricOptions = MetricOptions(),
) -> dict[str, Any]:
    """Up/down FMU sweeps and the HBM continuations as independent tasks (serially, or on a Dask
    client), then the metrics table, the overlay figure and the files in ``out``."""
    from .distributed import run_tasks
    from .job_phases import JobPhases
    from .results import write_metadata
    from .sweep import fmu_model, load_sweep, prepare_kernel, run_direction, sweep_metadata

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    phases = JobPhases(sweep_options, spec, out, progress)
    phases.start_fmu()
    model = fmu_model(design)
    prepare_kernel(model)
    lo, hi = sweep_options.omega_min, sweep_options.omega_max
    tasks = [
        (run_direction, (model, sweep_options, d), {"out": str(out), "resume": resume})
        for d in sweep_options.directions
    ]
    tasks += [(run_hbm, (design, lo, hi, spec, end), {}) for end in spec.ends]
    phases.start_sweeps()
    try:
        results = run_tasks(tasks, client, phases.task_done)
    finally:
        phases.stop()
    n_dir = len(sweep_options.directions)
    sweep_result = {
        "model_hash": results[0]["model_hash"],
        "elapsed_s": {r["direction"]: r["elapsed_s"] for r in results[:n_dir]},
        "resumed_points": {r["direction"]: r["resumed_points"] for r in results[:n_dir]},
    }
    hbm = results[n_dir:]
    sweeps = load_sweep(out, sweep_options)
    m = metrics(sweeps, hbm, spec.mesh, metric_options)
    table = format_table(m, hbm)
    save_comparison(out, m, hbm, table)
    title = _title(design)
    plot_overlay(out / "compare.png", sweeps, hbm, spec.mesh, title)
    elapsed = time.perf_counter() - t0
    write_metadata(
        out / "compare.json",
        design,
        **sweep_metadata(sweep_options, model, sweep_result),
        hbm={
            "spec": asdict(spec),
            "runs": [
                {k: r[k] for k in ("end", "status", "message", "folds", "elapsed_s", "omega_covered")}
                for r in hbm
            ],
        },
        elapsed_s=elapsed,
        dask=None if client is None else str(client.scheduler_info().get("address")),
    )
    return {"metrics": m, "table": table, "elapsed_s": elapsed, "out": str(out), "hbm": hbm, "sweeps": sweeps}


def _title(design) -> str:
    b_d = design.length_scale
    return (
        f"b = {design.backlash / b_d:g}, C_k = {design.stiffness_ratio:g}, e_m = {design.te_mean / b_d:g}, "
        f"e_a = {design.te_amplitude / b_d:g}"
    )


class _FileProgress:
    """Progress from the rows the sweep tasks append to their CSV files (works the same whether
    the tasks run here or in local worker processes)."""

    def __init__(self, paths: list[Path], total: int) -> None:
        import threading

        from .progress import Progress

        self.paths, self.bar = paths, Progress(total, "sweep points")
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _count(self) -> int:
        n = 0
        for p in self.paths:
            try:
                n += max(0, p.read_text().count("\n") - 1)
            except FileNotFoundError:
                pass
        return n

    def _run(self) -> None:
        while not self._stop.wait(0.5):
            self.bar.update(self._count())

    def stop(self) -> None:
        self._stop.set()
        self.thread.join()
        self.bar.done = self._count()
        self.bar.close()
