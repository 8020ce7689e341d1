"""The map's figure: regions shaded by regime, boundary curves, cusps, and FMU grid points."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from harness.hbm.family import ParameterAxis
from harness.maps.boundaries import FOLD, GRAZING, PERIOD_DOUBLING, Boundary
from harness.maps.regions import REGION_CODES, RegionRaster

COLOURS = {
    "unknown": "#ffffff",
    "no_impact": "#e8f1fa",
    "single_sided_impact": "#fde7c4",
    "double_sided_impact": "#f7b7a3",
    "double_valued": "#c9b3e6",
    "period_2": "#b8e0c2",
}
LINES = {
    ("grazing", "single_sided_onset"): ("tab:orange", "-"),
    ("grazing", "double_sided_onset"): ("tab:red", "-"),
    (FOLD, ""): ("indigo", "--"),
    (PERIOD_DOUBLING, ""): ("darkgreen", "-."),
}


def draw_map(
    path: Path,
    raster: RegionRaster,
    boundaries: list[Boundary],
    axis: ParameterAxis,
    title: str,
    grid_points: list[tuple[float, float, str, bool]] | None = None,
    unit_scale: float = 1.0,
    unit_label: str = "",
) -> Path:
    """PNG of the map. grid_points: (omega, field value, region label, agrees) of an FMU grid.
    The field axis is drawn in units of ``unit_scale`` (e.g. b_d for lengths)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import ListedColormap
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    names = sorted(REGION_CODES, key=REGION_CODES.get)
    cmap = ListedColormap([COLOURS[n] for n in names])
    lo, hi = REGION_CODES[names[0]], REGION_CODES[names[-1]]
    fig, ax = plt.subplots(figsize=(7.5, 5.0), dpi=120)
    to_axis = lambda p: np.array([axis.physical(v) for v in np.atleast_1d(p)]) / unit_scale  # noqa: E731
    d_om = raster.omega[1] - raster.omega[0]
    d_p = raster.p[1] - raster.p[0]
    extent = (
        raster.omega[0] - d_om / 2,
        raster.omega[-1] + d_om / 2,
        to_axis(raster.p[0] - d_p / 2)[0],
        to_axis(raster.p[-1] + d_p / 2)[0],
    )
    ax.imshow(
        raster.codes, origin="lower", extent=extent, aspect="auto", cmap=cmap, vmin=lo - 0.5, vmax=hi + 0.5
    )
    seen = set()
    others_first: dict[str, None] = {}  # colours of curves drawn dotted, in order
    for b in boundaries:
        colour, style = LINES[(b.kind, b.grazing_kind if b.kind == GRAZING else "")]
        label = b.grazing_kind.replace("_", " ") if b.kind == GRAZING else b.kind.replace("_", " ")
        ax.plot(b.omega, to_axis(b.p), color=colour, ls=style, lw=1.6, label=None if label in seen else label)
        seen.add(label)
        if b.leading is not None and not b.leading.all():  # another mesh grazes first there
            hidden = np.where(b.leading, np.nan, 1.0)
            # white gaps cut into the curve: dotted in its own colour where it bounds nothing
            ax.plot(b.omega, to_axis(b.p) * hidden, color="white", ls=":", lw=1.6)
            others_first.setdefault(colour, None)
        for m in (m for m in b.meetings if m.cusp):  # other turning points end no double-valued region
            ax.plot(
                m.omega,
                to_axis(m.p)[0],
                marker="*",
                ms=11,
                color="black",
                ls="none",
                label=None if "cusp" in seen else "cusp",
            )
            seen.add("cusp")
    if grid_points:
        for omega, value, region, agrees in grid_points:
            ax.plot(
                omega,
                value / unit_scale,
                marker="o" if agrees else "x",
                ms=4.5,
                mfc=COLOURS.get(region, "white"),
                mec="black" if agrees else "red",
                mew=0.8 if agrees else 1.6,
            )
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_xlabel(r"$\Omega = \omega / \omega_d$")
    ax.set_ylabel(f"{axis.key}" + (f" [{unit_label}]" if unit_label else ""))
    ax.set_title(title, fontsize=9)
    present = sorted({int(c) for c in np.unique(raster.codes)})
    patches = [
        Patch(facecolor=COLOURS[n], edgecolor="grey", label=n.replace("_", " "))
        for n in names
        if REGION_CODES[n] in present
    ]
    handles, _ = ax.get_legend_handles_labels()
    if others_first:  # the legend's sample: the dotted curve as drawn, not its white gaps
        colour = next(iter(others_first))
        handles.append(Line2D([], [], color=colour, ls=":", lw=1.6, label="another mesh grazes first"))
    if grid_points:
        handles += [
            Line2D([], [], marker="o", ls="none", mec="black", mfc="white", label="FMU agrees"),
            Line2D([], [], marker="x", ls="none", mec="red", label="FMU differs"),
        ]
    ax.legend(handles=patches + handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path
