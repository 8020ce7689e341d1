"""The paper's studies regenerated for the reference set: Figs. 4-7 (FMU up/down sweeps over the
HBM branches) and Fig. 8 (FMU time histories and phase portraits of delta_s2b1).

Every distinct design (b, C_k, e_a) is swept once, up and down, then given its harmonic-balance
reference (H = 5, branches from the range ends and from every steady sweep point, a point budget
per branch); the figures share those curves (b = 2, C_k = 0.25, e_a = 2 appears in Figs. 4-7).
The sweeps and time histories, then the references, are independent tasks for
``harness.cluster.local.run_tasks``. The Omega step is coarser than the main job's (0.025 against
0.02 by default). Amplitudes: half peak-to-peak of delta_s2b1 in b_d; Omega = w / w_d.
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from gearset.presets.reference import PAPER_FIG8_CASES
from harness.comparison.hbm_reference import ReferenceSpec, branch_table, run_reference
from harness.comparison.job import model_state_size, points_and_seeds
from harness.comparison.metrics import compare
from harness.comparison.plots import overlay
from harness.results import write_csv, write_metadata
from harness.sweeps.steady import SteadyOptions, detect
from harness.sweeps.sweep import (
    DIRECTION_CODES,
    REGIME_CODES,
    SweepOptions,
    fmu_model,
    load_sweep,
    run_direction,
    time_history,
)

MESH = "s2b[1]"


def base_point(study) -> tuple[float, float, float]:
    """(b, C_k, e_a) of a study's base design."""
    d = study.dimensionless
    return (d["backlash"], d["stiffness_ratio"], d["te_amplitude"])


def families(study) -> dict[str, tuple[str, tuple[float, ...]]]:
    """figure -> (parameter varied, values), the others at the study's base: the paper's b and
    C_k values, and e_a at 0.1, 0.5 and 1 times the base's (the paper's 0.2, 1, 2)."""
    ea = base_point(study)[2]
    return {
        "fig5": ("b", (1.0, 2.0, 4.0)),
        "fig6": ("ck", (0.0, 0.25, 0.5)),
        "fig7": ("ea", (round(0.1 * ea, 12), round(0.5 * ea, 12), ea)),
    }


@dataclass(frozen=True)
class FigureOptions:
    """omega_min / omega_max / step: the sweeps' Omega grid (coarser than the main job's).
    hbm_harmonics / hbm_points: the HBM reference's H and points per branch. studies: the
    studies (``comparison.studies``) whose families are made. figures: which of fig4..fig8.
    fig8_cases: (b, Omega) pairs. settle_periods / history_periods / samples_per_period: Fig. 8
    time histories (the steady-state detector looks at the last ``history_periods``)."""

    omega_min: float = 0.05
    omega_max: float = 2.0
    step: float = 0.025
    hbm_harmonics: int = 5
    hbm_points: int = 200
    studies: tuple[str, ...] = ("paper", "showcase")
    figures: tuple[str, ...] = ("fig4", "fig5", "fig6", "fig7", "fig8")
    fig8_cases: tuple[tuple[float, float], ...] = PAPER_FIG8_CASES
    settle_periods: int = 260
    history_periods: int = 40
    samples_per_period: int = 64
    steady: SteadyOptions = field(default_factory=lambda: SteadyOptions(max_periods=120))

    def sweep_options(self, state_size: int = 0) -> SweepOptions:
        return SweepOptions(
            omega_min=self.omega_min,
            omega_max=self.omega_max,
            step=self.step,
            meshes=(MESH,),
            steady=self.steady,
            state_size=state_size,
            source="samples",  # the paper's figures and claims as measured on samples
        )

    def reference_spec(self) -> ReferenceSpec:
        return ReferenceSpec(
            harmonics=self.hbm_harmonics,
            max_points=self.hbm_points,
            seeded_points=self.hbm_points,
            max_seeded_branches=6,
            mesh=MESH,
        )


def _key(b: float, ck: float, ea: float) -> str:
    return f"b{b:g}_ck{ck:g}_ea{ea:g}"


def study_points(study, figures: tuple[str, ...]) -> list[tuple[float, float, float]]:
    """The distinct (b, C_k, e_a) designs a study's frequency-response figures need."""
    base = base_point(study)
    points = [base] if "fig4" in figures else []
    for fig, (name, values) in families(study).items():
        if fig in figures:
            for v in values:
                b, ck, ea = base
                p = {"b": (v, ck, ea), "ck": (b, v, ea), "ea": (b, ck, v)}[name]
                if p not in points:
                    points.append(p)
    return points


def _design(base, b: float, ck: float | None = None, ea: float | None = None):
    from gearset.presets import with_dimensionless

    return with_dimensionless(base, backlash=b, stiffness_ratio=ck, te_amplitude=ea)


# --- Fig. 8 -------------------------------------------------------------------------------------
def fig8_case(model, b: float, omega: float, options: FigureOptions) -> dict[str, Any]:
    """One Fig. 8 case through the FMU: the time history, its steady-state label (the sweep's
    detector on the last ``history_periods``) and impact regime (min/max against +-b/2)."""
    from harness.sweeps.postprocess import impact_regime

    spp = options.samples_per_period
    tau, delta, rate = time_history(model, omega, MESH, options.settle_periods, options.history_periods, spp)
    n = options.history_periods * spp
    tau, delta, rate = tau[-n:], delta[-n:], rate[-n:]
    st = dataclasses.replace(options.steady, samples_per_period=spp, min_periods=1)
    verdict = detect(delta, st)
    last = slice(-5 * spp, None)  # the statistics and the figure use the last five periods
    lo, hi = float(delta[last].min()), float(delta[last].max())
    return {
        "b": b,
        "omega": omega,
        "spp": spp,
        "tau": tau,
        "delta": delta,
        "rate": rate,
        "label": verdict.label,
        "residual": verdict.residual,
        "min": lo,
        "max": hi,
        "regime": impact_regime(lo, hi, model.half_backlash),
    }


def save_fig8(out: Path, cases: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """CSV per case (tau, delta_bar, its tau-derivative), the 9-panel time-history figure and
    the phase portraits; returns the case summaries (no arrays)."""
    summaries = []
    for c in cases:
        name = f"fig8_b{c['b']:g}_Omega{c['omega']:g}.csv"
        write_csv(out / name, {"time": c["tau"], "delta_bar": c["delta"], "delta_bar_rate": c["rate"]})
        summaries.append(
            {k: c[k] for k in ("b", "omega", "label", "residual", "min", "max", "regime")} | {"csv": name}
        )
    _plot_fig8(out / "fig8_time.png", cases, phase=False)
    _plot_fig8(out / "fig8_phase.png", cases, phase=True)
    return summaries


def _plot_fig8(path: Path, cases: list[dict[str, Any]], phase: bool) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = min(3, len(cases))
    rows = math.ceil(len(cases) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 2.8 * rows), squeeze=False)
    for ax, c in zip(axes.flat, cases):
        sl = slice(-5 * c["spp"], None)  # the last five periods, as the paper shows
        if phase:
            ax.plot(c["delta"][sl], c["rate"][sl], lw=0.8)
            ax.set_xlabel("delta / b_d")
            ax.set_ylabel("d delta / d tau")
        else:
            ax.plot(c["tau"][sl], c["delta"][sl], lw=0.8)
            ax.set_xlabel("tau = w_d t")
            ax.set_ylabel("delta / b_d")
        for y in (-c["b"] / 2, c["b"] / 2):
            if phase:
                ax.axvline(y, color="grey", lw=0.5, ls=":")
            else:
                ax.axhline(y, color="grey", lw=0.5, ls=":")
        ax.set_title(f"b = {c['b']:g}, Omega = {c['omega']:g}\n{c['regime']}, {c['label']}", fontsize=8)
    for ax in list(axes.flat)[len(cases) :]:
        ax.set_visible(False)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# --- Figs. 4-7 ----------------------------------------------------------------------------------
def linear_curve(design, omegas: np.ndarray) -> np.ndarray:
    """Fig. 4's linear reference: the analytic forced response (k = k_m, no backlash, i.e.
    C_k = 0 and b = 0) of delta_s2b1 at the TE's first harmonic, in b_d."""
    import gearset
    from gearset.linear import forced_response

    system = gearset.assemble(design.network())
    sc = gearset.scales(system.network)
    k = system.mesh_index(MESH)
    return np.array(
        [abs(forced_response(system, o * sc.frequency).deflection[k]) / sc.length for o in omegas]
    )


def _curve_table(label: str, values: list[float], curves: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    """One tidy table of the sweep points of a figure's curves (value, direction, Omega, ...)."""
    cols: dict[str, list[float]] = {
        k: []
        for k in (label, "direction", "omega", "amplitude", "mean", "min", "max", "status", "order", "regime")
    }
    for v, curve in zip(values, curves):
        for d, c in curve["columns"].items():
            n = len(c["omega"])
            cols[label] += [v] * n
            cols["direction"] += [DIRECTION_CODES[d]] * n
            for name in ("omega", "status", "order"):
                cols[name] += list(c[name])
            for name in ("amplitude", "mean", "min", "max", "regime"):
                cols[name] += list(c[f"{MESH}.{name}"])
    return {k: np.array(v, dtype=float) for k, v in cols.items()}


def _hbm_table(label: str, values: list[float], curves: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    """The curves' HBM branch tables stacked, with the varied value as the first column."""
    tables = [branch_table(curve["reference"]) for curve in curves]
    out = {label: np.concatenate([np.full(t["omega"].size, v) for v, t in zip(values, tables)])}
    return out | {k: np.concatenate([t[k] for t in tables]) for k in tables[0]}


def _curve_summary(curve: dict[str, Any]) -> dict[str, Any]:
    m = curve["metrics"]
    ref = curve["reference"]
    return {
        "hbm_folds": sorted(f.omega for b in ref.branches for f in b.folds),
        "sweep_jumps": m["jumps"],
        "amplitude_error": {k: v for k, v in m["amplitude_error"].items() if k != "points"},
        "points": m["points"],
        "aperiodic_with_stable_hbm": m["aperiodic_with_stable_hbm"]["count"],
        "hbm": m["hbm"],
    }


def save_response_figure(
    out: Path,
    fig: str,
    label: str,
    values: list[float],
    curves: list[dict[str, Any]],
    linear: tuple[np.ndarray, np.ndarray] | None = None,
) -> dict[str, Any]:
    """PNG (one panel per curve, FMU sweeps over the HBM), the sweep and HBM tables as CSV and
    a JSON summary (folds, jumps, amplitude errors per curve)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig_, axes = plt.subplots(1, len(curves), figsize=(5.5 * len(curves), 4.6), squeeze=False)
    for ax, curve in zip(axes.flat, curves):
        overlay(ax, curve["sweeps"], curve["reference"], f"{MESH} half peak-to-peak / b_d")
        ax.set_title(curve["title"], fontsize=8)
        ax.set_xlabel("Omega = w / w_d")
    if linear is not None:
        ax = axes.flat[0]
        ax.plot(linear[0], linear[1], "g-", lw=1.2, label="linear (b = 0, C_k = 0), analytic")
        ax.legend(fontsize=6, ncol=2, loc="upper left")
    fig_.tight_layout()
    fig_.savefig(out / f"{fig}.png", dpi=110)
    plt.close(fig_)
    write_csv(out / f"{fig}_sweeps.csv", _curve_table(label, values, curves))
    write_csv(out / f"{fig}_hbm.csv", _hbm_table(label, values, curves))
    if linear is not None:
        write_csv(out / f"{fig}_linear.csv", {"omega": linear[0], "amplitude": linear[1]})
    summary = {
        "figure": fig,
        "varied": label,
        "values": values,
        "curves": [_curve_summary(c) | {label: v} for v, c in zip(values, curves)],
    }
    (out / f"{fig}.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
    return summary


# --- the command --------------------------------------------------------------------------------
def _title(design) -> str:
    b_d = design.length_scale
    return (
        f"b = {design.backlash / b_d:g}, C_k = {design.stiffness_ratio:g}, e_m = {design.te_mean / b_d:g}, "
        f"e_a = {design.te_amplitude / b_d:g}"
    )


def _tasks(options: FigureOptions, out: Path):
    """(tasks, what each is, designs): sweeps up/down per design of every study, then the
    Fig. 8 cases; designs: (study, (b, C_k, e_a)) -> (design, title, data folder)."""
    from harness.comparison.studies import study

    tasks, what, designs = [], [], {}
    for name in options.studies:
        st = study(name)
        base = st.design()
        sweep_opt = options.sweep_options(model_state_size(base))
        for p in study_points(st, options.figures):
            design = _design(base, *p)
            model = fmu_model(design)
            designs[name, p] = (design, _title(design), out / name / "data" / _key(*p))
            for d in sweep_opt.directions:
                tasks.append((run_direction, (model, sweep_opt, d), {"out": str(designs[name, p][2])}))
                what.append(("sweep", (name, p)))
        if "fig8" in options.figures:
            for b, omega in options.fig8_cases:
                model = fmu_model(_design(base, float(b)))
                tasks.append((fig8_case, (model, float(b), float(omega), options), {}))
                what.append(("fig8", (name, b, omega)))
    return tasks, what, designs


def plan(options: FigureOptions) -> str:
    """What a run covers, said before it starts."""
    from harness.comparison.studies import study

    n_designs = sum(len(study_points(study(n), options.figures)) for n in options.studies)
    n_points = n_designs * 2 * len(options.sweep_options().grid())
    cases = len(options.fig8_cases) * len(options.studies) if "fig8" in options.figures else 0
    return (
        f"figures: {', '.join(options.figures)} for {', '.join(options.studies)}: {n_designs} designs "
        f"swept up and down over Omega {options.omega_min:g}..{options.omega_max:g} step {options.step:g} "
        f"({n_points} FMU points), {cases} Fig. 8 time histories, an HBM reference per design "
        f"(H = {options.hbm_harmonics}, at most {options.hbm_points} points per branch), then claims.json"
    )


def run_figures(
    options: FigureOptions = FigureOptions(), out: str | Path = "results/figures", client=None
) -> dict[str, Any]:
    """Run every task (serially or on a Dask client) and write the figures, their data and the
    paper's claims evaluated on each study."""
    from gearset.presets.reference import dominant_resonances
    from harness.cluster.local import run_tasks_with_progress
    from harness.comparison import claims as claims_mod
    from harness.comparison.studies import study

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    tasks, what, designs = _tasks(options, out)
    results = run_tasks_with_progress(tasks, client, "figure sweeps and time histories")
    spec = options.reference_spec()
    loaded, ref_tasks = {}, []
    for key, (design, _, folder) in designs.items():
        loaded[key] = points_and_seeds(folder, options.sweep_options(model_state_size(design)), MESH)
        ref_tasks.append(
            (run_reference, (design, options.omega_min, options.omega_max, spec, tuple(loaded[key][1])), {})
        )
    references = dict(zip(designs, run_tasks_with_progress(ref_tasks, client, "HBM references")))
    t_tasks = time.perf_counter() - t0
    summaries, data = {}, {}
    for name in options.studies:
        st = study(name)
        curves = {
            p: {
                "sweeps": loaded[name, p][0],
                "reference": references[name, p],
                "title": designs[name, p][1],
                "columns": load_sweep(
                    designs[name, p][2], options.sweep_options(model_state_size(designs[name, p][0]))
                ),
                "metrics": compare(loaded[name, p][0], references[name, p]),
            }
            for (n, p) in designs
            if n == name
        }
        cases = [r for (kind, key), r in zip(what, results) if kind == "fig8" and key[0] == name]
        folder = out / name
        folder.mkdir(parents=True, exist_ok=True)
        summaries[name] = _write_figures(st, options, folder, curves, cases)
        fams = {
            label: [(v, curves[_point(st, label, v)]["sweeps"]) for v in values]
            for fig, (label, values) in families(st).items()
            if fig in options.figures
        }
        fig8 = {(float(c["b"]), float(c["omega"])): c["regime"] for c in cases}
        data[name] = claims_mod.FigureData(
            fams, tuple(float(w) for w in dominant_resonances(st.design())), fig8, options.step
        )
    rows = claims_mod.evaluate(data) if set(options.figures) >= {"fig5", "fig6", "fig7", "fig8"} else []
    if rows:
        (out / "claims.json").write_text(json.dumps(rows, indent=2, default=float) + "\n")
        (out / "claims.md").write_text(claims_mod.markdown(rows, list(options.studies)) + "\n")
    elapsed = time.perf_counter() - t0
    write_metadata(
        out / "figures.json",
        None,
        figures=summaries,
        options=dataclasses.asdict(options),
        mesh=MESH,
        units={
            "omega": "w / w_d",
            "amplitude": "half peak-to-peak delta / b_d",
            "time": "tau = w_d t",
            "codes": {"direction": DIRECTION_CODES, "regime": REGIME_CODES},
        },
        tasks=len(tasks) + len(ref_tasks),
        tasks_s=t_tasks,
        elapsed_s=elapsed,
        dask=None if client is None else str(client.scheduler_info().get("address")),
    )
    return {"out": str(out), "elapsed_s": elapsed, "figures": summaries, "claims": rows}


def _point(st, label: str, v: float) -> tuple[float, float, float]:
    b, ck, ea = base_point(st)
    return {"b": (v, ck, ea), "ck": (b, v, ea), "ea": (b, ck, v)}[label]


def _write_figures(st, options: FigureOptions, out: Path, curves, cases) -> dict[str, Any]:
    summaries: dict[str, Any] = {}
    base = base_point(st)
    if "fig4" in options.figures:
        om = np.linspace(options.omega_min, options.omega_max, 400)
        lin = (om, linear_curve(_design(st.design(), *base), om))
        summaries["fig4"] = save_response_figure(out, "fig4", "b", [base[0]], [curves[base]], linear=lin)
    for fig, (label, values) in families(st).items():
        if fig in options.figures:
            keys = [_point(st, label, v) for v in values]
            summaries[fig] = save_response_figure(out, fig, label, list(values), [curves[k] for k in keys])
    if cases:
        summaries["fig8"] = save_fig8(out, cases)
    return summaries


__all__ = [
    "FigureOptions",
    "fig8_case",
    "linear_curve",
    "run_figures",
    "save_fig8",
    "study_points",
]
