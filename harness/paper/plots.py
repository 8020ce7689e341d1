"""The paper's figures as the paper draws them (amplitude of delta_s2b1 against Omega), with the
three answers in every panel: the describing function (thin black line), the converged HBM
(period-1 stable solid, unstable dashed; period-n in purple) and the FMU's sweeps (up and down
markers; hollow grey where the motion is not steady). The paper's double-valued ranges are
shaded. Each figure's data goes beside it as CSV."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from harness.paper import methods
from harness.paper.answers import BranchAnswer, SweepAnswer
from harness.paper.claims import MethodAnswers
from harness.paper.designs import FAMILIES, FIG8_CASES, PaperDesign, family_point, fitted_designs
from harness.results import write_csv

LABELS = {"b": "b", "ck": "C_k", "ea": "e_a"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _draw_branches(ax, answer: BranchAnswer | None, df: bool) -> None:
    if answer is None:
        return
    for b in answer.branches:
        if df:
            ax.plot(b.omega, b.amplitude, color="black", lw=0.6)
            continue
        color = "tab:blue" if b.period == 1 else "tab:purple"
        stable = b.stable == 1
        for mask, style in ((stable, "-"), (~stable, "--")):
            y = np.where(mask | np.roll(mask, 1) if style == "-" else mask, b.amplitude, np.nan)
            ax.plot(b.omega, y, style, color=color, lw=1.2 if style == "-" else 0.8)


def _draw_sweeps(ax, answer: SweepAnswer | None) -> None:
    if answer is None:
        return
    for rows, marker, color in ((answer.up, "^", "tab:red"), (answer.down, "v", "tab:green")):
        steady = [(p.omega, p.amplitude) for p in rows if p.steady]
        other = [(p.omega, p.amplitude) for p in rows if not p.steady]
        if steady:
            ax.plot(*zip(*steady), marker, color=color, ms=3, ls="none")
        if other:
            ax.plot(*zip(*other), marker, mfc="none", color="grey", ms=3, ls="none", mew=0.5)


def _legend(ax, linear: bool = False) -> None:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [
        Line2D([], [], color="black", lw=0.6, label="describing function (the paper's method)"),
        Line2D([], [], color="tab:blue", lw=1.2, label="converged HBM, stable"),
        Line2D([], [], color="tab:blue", lw=0.8, ls="--", label="converged HBM, unstable"),
        Line2D([], [], color="tab:purple", lw=1.0, label="HBM period-n"),
        Line2D([], [], color="tab:red", marker="^", ls="none", ms=4, label="FMU sweep up (steady)"),
        Line2D([], [], color="tab:green", marker="v", ls="none", ms=4, label="FMU sweep down (steady)"),
        Line2D([], [], color="grey", marker="^", mfc="none", ls="none", ms=4, label="FMU, not steady"),
        Patch(color="orange", alpha=0.25, label="double-valued in the paper"),
    ]
    if linear:
        handles.append(
            Line2D([], [], color="black", lw=1.0, ls="--", label="linear (b = 0, C_k = 0), analytic")
        )
    ax.legend(handles=handles, fontsize=6, loc="upper right")


def _panel(ax, point: PaperDesign, per_method: dict[str, dict], omega_range, linear=None) -> None:
    for lo, hi in point.paper_ranges():
        ax.axvspan(lo, hi, color="orange", alpha=0.25, lw=0)
    _draw_branches(ax, per_method["describing_function"].get(point), df=True)
    _draw_branches(ax, per_method["hbm"].get(point), df=False)
    _draw_sweeps(ax, per_method["fmu"].get(point))
    if linear is not None:
        ax.plot(*linear, "k--", lw=1.0, label="linear (b = 0, C_k = 0)")
    ax.set_xlim(*omega_range)
    amps = [
        a
        for m in ("describing_function", "hbm")
        if per_method[m].get(point) is not None
        for b in per_method[m][point].branches
        for a in b.amplitude
    ]
    sweeps = per_method["fmu"].get(point)
    rows = (*sweeps.up, *sweeps.down) if sweeps is not None else ()
    branch_top = float(np.nanpercentile(amps, 99.5)) if amps else 0.0
    steady = [p.amplitude for p in rows if p.steady and math.isfinite(p.amplitude)]
    other = [p.amplitude for p in rows if not p.steady and math.isfinite(p.amplitude)]
    # a motion growing without bound (amplitudes up to 1e294) must not flatten the curves
    top = max([branch_top, *steady, min(max(other, default=0.0), 2.0 * branch_top or np.inf)])
    top = 1.1 * top if math.isfinite(top) and top > 0 else 1.0
    ax.set_ylim(0, top)
    above = sum(a > top for a in other)
    if above:
        ax.text(
            0.01, 0.98, f"{above} FMU point(s) above the axis", transform=ax.transAxes, fontsize=6, va="top"
        )
    ax.set_title(f"b = {point.b:g}, C_k = {point.ck:g}, e_a = {point.ea:g}", fontsize=9)
    ax.set_xlabel("Omega = w / w_d")
    ax.set_ylabel("amplitude of delta_s2b1 / b_d")


def response_figure(
    path: Path, title: str, points: list[PaperDesign], per_method, omega_range, linear=None
) -> None:
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(points), figsize=(5.2 * len(points), 4.2), squeeze=False)
    for k, (ax, p) in enumerate(zip(axes.flat, points)):
        _panel(ax, p, per_method, omega_range, linear)
        if k == 0:
            _legend(ax, linear is not None)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def fig8_figure(
    path: Path, cases: dict[tuple[float, float], dict[str, Any]], answers: dict[str, MethodAnswers]
) -> None:
    """Nine panels: the FMU's time history of delta_s2b1 from rest (the last five periods), the
    gap edges +-b/2 of the model and the paper's criteria -b and 0, and the minima of the
    describing-function and HBM solutions at the case."""
    plt = _pyplot()
    fig, axes = plt.subplots(3, 3, figsize=(12, 8), squeeze=False)
    for ax, (b, w) in zip(axes.flat, FIG8_CASES):
        c = cases.get((b, w))
        if c is not None:
            n = 5 * int(c["summary"]["spp"])
            tau, delta = c["data"]["time"][-n:], c["data"]["delta_bar"][-n:]
            ax.plot(tau, delta, lw=0.8, color="tab:red", label="FMU from rest")
            s = c["summary"]
            ax.set_title(
                f"b = {b:g}, Omega = {w:g}: FMU {s['regime'].replace('_', ' ')}, {s['label']}", fontsize=8
            )
        for y, style, lab in (
            (b / 2, ":", "model gap +-b/2"),
            (-b / 2, ":", None),
            (-b, "-.", "paper's -b, 0"),
            (0.0, "-.", None),
        ):
            ax.axhline(y, color="grey", lw=0.6, ls=style, label=lab)
        for m, color in (("describing_function", "black"), ("hbm", "tab:blue")):
            for sol in answers[m].fig8.get((b, w), ()):
                ax.axhline(sol.minimum, color=color, lw=0.8, ls="--", label=f"{m.replace('_', ' ')} minimum")
        ax.set_xlabel("tau = w_d t")
        ax.set_ylabel("delta_s2b1 / b_d")
        handles, labels = ax.get_legend_handles_labels()
        uniq = dict(zip(labels, handles))
        ax.legend(uniq.values(), uniq.keys(), fontsize=5, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def open_parameters_figure(path: Path, scan: dict) -> bool:
    """Per design the paper gives ranges for: the describing function's double-valued ranges
    (vertical bars) against the damping ratio, one colour per gap convention and phasing,
    over the paper's ranges (shaded)."""
    plt = _pyplot()
    points = [p for p in fitted_designs() if all(p in answers for answers in scan.values())]
    if not points:
        return False
    fig, axes = plt.subplots(1, len(points), figsize=(4 * len(points), 3.6), squeeze=False, sharey=True)
    styles = {
        ("half", "in_phase"): "tab:blue",
        ("full", "in_phase"): "tab:red",
        ("half", "sequential"): "tab:green",
        ("full", "sequential"): "tab:purple",
    }
    offsets = {k: 0.0015 * (i - 1.5) for i, k in enumerate(styles)}
    for ax, p in zip(axes.flat, points):
        for lo, hi in p.paper_ranges():
            ax.axhspan(lo, hi, color="orange", alpha=0.3, lw=0)
        for reading, answers in scan.items():
            key = (reading.gap, reading.phasing)
            if reading.load != "input" or key not in styles:
                continue
            x = reading.damping_ratio + offsets[key]
            for lo, hi in answers[p].double_valued_ranges():
                ax.plot([x, x], [lo, hi], color=styles[key], lw=2)
        ax.set_title(f"b = {p.b:g}, C_k = {p.ck:g}", fontsize=9)
        ax.set_xlabel("damping ratio xi")
        ax.set_ylim(0.3, 1.4)
    axes.flat[0].set_ylabel("double-valued Omega (describing function)")
    from matplotlib.lines import Line2D

    axes.flat[0].legend(
        [Line2D([], [], color=c, lw=2) for c in styles.values()],
        [f"gap {'+-b/2' if g == 'half' else '+-b'}, {ph.replace('_', '-')}" for g, ph in styles],
        fontsize=6,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return True


def _tables(out: Path, fig: str, family: str, points: list[PaperDesign], per_method) -> list[str]:
    names = []
    for m in ("describing_function", "hbm"):
        tables = [(p, methods.branch_table(per_method[m][p])) for p in points if p in per_method[m]]
        if tables:
            value = np.concatenate([np.full(t["omega"].size, getattr(p, family)) for p, t in tables])
            cols = {family: value} | {k: np.concatenate([t[k] for _, t in tables]) for k in tables[0][1]}
            write_csv(out / f"{fig}_{m}.csv", cols)
            names.append(f"{fig}_{m}.csv")
    rows = []
    for p in points:
        a = per_method["fmu"].get(p)
        if a is None:
            continue
        for code, direction in ((0, a.up), (1, a.down)):
            rows += [
                (
                    getattr(p, family),
                    code,
                    r.omega,
                    float(r.steady),
                    r.order,
                    r.amplitude,
                    r.minimum,
                    r.maximum,
                )
                for r in direction
            ]
    if rows:
        keys = (family, "direction", "omega", "steady", "order", "amplitude", "min", "max")
        write_csv(
            out / f"{fig}_fmu.csv",
            {k: np.array([r[i] for r in rows], dtype=float) for i, k in enumerate(keys)},
        )
        names.append(f"{fig}_fmu.csv")
    return names


def draw_all(
    out: Path, figures, per_method, fig8, answers, linear_design, omega_range, scan
) -> dict[str, list[str]]:
    """Every figure asked for, and its data; returns the files per figure."""
    from gearset import assemble, scales
    from gearset.linear import forced_response

    drawn: dict[str, list[str]] = {}
    base = family_point("b", 2.0)
    if "fig4" in figures:
        system = assemble(linear_design.network())
        sc = scales(system.network)
        k = system.mesh_index(methods.MESH)
        om = np.linspace(*omega_range, 400)
        lin = np.array([abs(forced_response(system, w * sc.frequency).deflection[k]) / sc.length for w in om])
        response_figure(
            out / "fig4.png",
            "Fig. 4: frequency response of the base study",
            [base],
            per_method,
            omega_range,
            (om, lin),
        )
        write_csv(out / "fig4_linear.csv", {"omega": om, "amplitude": lin})
        drawn["fig4"] = ["fig4.png", "fig4_linear.csv", *_tables(out, "fig4", "b", [base], per_method)]
    titles = {
        "fig5": "Fig. 5: the influence of backlash b",
        "fig6": "Fig. 6: the influence of the stiffness ratio C_k",
        "fig7": "Fig. 7: the influence of the TE amplitude e_a",
    }
    for fig, (family, values) in FAMILIES.items():
        if fig in figures:
            points = [family_point(family, v) for v in values]
            response_figure(out / f"{fig}.png", titles[fig], points, per_method, omega_range)
            drawn[fig] = [f"{fig}.png", *_tables(out, fig, family, points, per_method)]
    if "fig8" in figures:
        fig8_figure(out / "fig8.png", fig8, answers)
        drawn["fig8"] = ["fig8.png"] + [f"fmu/fig8/{c['summary']['csv']}" for c in fig8.values()]
    if scan is not None and open_parameters_figure(out / "open_parameters.png", scan):
        drawn["open_parameters"] = ["open_parameters.png"]
    return drawn


__all__ = ["draw_all", "fig8_figure", "open_parameters_figure", "response_figure"]
