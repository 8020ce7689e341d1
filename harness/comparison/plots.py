"""Figures of the comparison: the amplitude overlay and, below it, the bifurcation diagram.

Overlay: HBM branches (stable solid, unstable dashed; period 1 black, period 2 purple, longer
periods orange), folds as small ticks on their branch; FMU points filled when steady (period 1
as triangles, period-n as diamonds), not_settled hollow grey, aperiodic as small crosses; lines
join only neighbouring steady points of one period. The contact-loss amplitude and the linear
resonances are marked. Bifurcation diagram: the mesh deflection sampled once per mesh period
(the Poincare section) from both sweeps against Omega, with the contact boundaries +-b/2.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from harness.comparison.types import APERIODIC, NOT_SETTLED, HbmReference, SweepPoint

PERIOD_COLOURS = {1: "black", 2: "tab:purple"}
SWEEP_STYLE = {"up": ("^", "tab:blue"), "down": ("v", "tab:red")}


def _branch_amplitude_at(points, arclength: float) -> tuple[float, float] | None:
    """(Omega, amplitude) on a branch at an arclength, linearly interpolated."""
    s = np.array([p.arclength for p in points])
    if s.size < 2 or not (s.min() <= arclength <= s.max()):
        return None
    order = np.argsort(s)
    om = np.interp(arclength, s[order], [points[i].omega for i in order])
    amp = np.interp(arclength, s[order], [points[i].amplitude for i in order])
    return float(om), float(amp)


def overlay(
    ax,
    sweeps: dict[str, list[SweepPoint]],
    reference: HbmReference,
    ylabel: str,
    levels: dict[str, float] | None = None,
    resonances: tuple[float, ...] = (),
) -> None:
    """The amplitude overlay on a matplotlib axis."""
    seen: set[str] = set()

    def label(text: str) -> str | None:
        if text in seen:
            return None
        seen.add(text)
        return text

    for b in reference.branches:
        colour = PERIOD_COLOURS.get(b.period, "tab:orange")
        pts = b.points
        for p, q in zip(pts, pts[1:]):
            stable = bool(p.stable and q.stable)
            kind = "stable" if stable else "unstable"
            ax.plot(
                [p.omega, q.omega],
                [p.amplitude, q.amplitude],
                "-" if stable else "--",
                color=colour,
                lw=1.0 if stable else 0.7,
                label=label(f"HBM period-{b.period}, {kind}"),
            )
        for f in b.folds:
            at = _branch_amplitude_at(pts, f.arclength)
            if at is not None:
                ax.plot(*at, "|", color=colour, ms=6, mew=1.2, label=label("HBM fold"))
    for direction, pts in sweeps.items():
        marker, colour = SWEEP_STYLE.get(direction, ("o", "tab:green"))
        for a, b in zip(pts, pts[1:]):  # lines only between neighbouring steady points of one period
            if a.steady and b.steady and a.order == b.order:
                ax.plot([a.omega, b.omega], [a.amplitude, b.amplitude], "-", color=colour, lw=0.6, alpha=0.6)
        groups = {
            f"FMU {direction}, period-1": (
                [p for p in pts if p.steady and p.order == 1],
                marker,
                colour,
                colour,
                4,
            ),
            f"FMU {direction}, period-n (n > 1)": (
                [p for p in pts if p.steady and p.order > 1],
                "D",
                colour,
                colour,
                3.5,
            ),
            f"FMU {direction}, not settled": (
                [p for p in pts if p.status == NOT_SETTLED],
                "s",
                "grey",
                "none",
                4,
            ),
            f"FMU {direction}, aperiodic": (
                [p for p in pts if p.status == APERIODIC],
                "x",
                colour,
                colour,
                3.5,
            ),
        }
        for name, (group, m, edge, face, size) in groups.items():
            if group:
                ax.plot(
                    [p.omega for p in group],
                    [p.amplitude for p in group],
                    m,
                    mec=edge,
                    mfc=face,
                    color=edge,
                    ms=size,
                    ls="none",
                    label=name,
                )
    for text, value in (levels or {}).items():
        ax.axhline(value, color="tab:gray", ls=":", lw=1.0, label=text)
    for k, w in enumerate(resonances):
        ax.axvline(
            w,
            color="tab:green",
            ls="-.",
            lw=0.8,
            alpha=0.7,
            label="linear resonances (in-phase modes)" if k == 0 else None,
        )
    ax.set_ylabel(ylabel)
    ax.set_yscale("log")
    ax.legend(fontsize=6, ncol=2, loc="lower right", framealpha=0.8)


def bifurcation_diagram(ax, sweeps: dict[str, list[SweepPoint]], half_backlash: float, ylabel: str) -> None:
    """Once-per-mesh-period samples of each sweep point against Omega."""
    for direction, pts in sweeps.items():
        _, colour = SWEEP_STYLE.get(direction, ("o", "tab:green"))
        om = [p.omega for p in pts for _ in p.poincare]
        val = [v for p in pts for v in p.poincare]
        ax.plot(om, val, ".", color=colour, ms=1.5, alpha=0.6, label=f"FMU {direction} sweep")
    for k, level in enumerate((half_backlash, -half_backlash)):
        ax.axhline(
            level, color="tab:gray", ls=":", lw=1.0, label="contact boundaries +-b/2" if k == 0 else None
        )
    ax.set_xlabel("Omega = w / w_d (mesh frequency)")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=6, loc="upper left", markerscale=4)


def comparison_figure(
    path: str | Path,
    sweeps: dict[str, list[SweepPoint]],
    reference: HbmReference,
    title: str,
    mesh: str,
    half_backlash: float,
    levels: dict[str, float],
    resonances: tuple[float, ...],
) -> Path:
    """The overlay over the bifurcation diagram, one PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (top, bottom) = plt.subplots(
        2, 1, figsize=(9, 8), sharex=True, gridspec_kw={"height_ratios": [3, 2]}
    )
    overlay(top, sweeps, reference, f"{mesh} half peak-to-peak deflection / b_d", levels, resonances)
    top.set_title(title, fontsize=9)
    bifurcation_diagram(bottom, sweeps, half_backlash, f"{mesh} deflection once per mesh period / b_d")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
