"""The documentation's pictures (docs/img/), each drawn from the model's own code or copied from
the run that made it:

- schematic.png: the reference gear set seen along its axis, with member and mesh names, from
  the design's radii and planet positions;
- fmu_block.png: the FMU as a block in torque mode and in motion mode, from the variable list;
- force_law.png: force against deflection of one mesh over a harmonic deflection cycle, viscous
  against contact damping, from ``gearset.element.mesh_element_array``;
- campbell.png: the linear natural frequencies (``gearset.linear.modes``) against s1 speed, with
  the mesh orders from the kinematics;
- showcase.png: the showcase study's ``compare.png`` of a ``compare`` run (copied when present);
- fig5.png: the paper's Fig. 5 of a ``figures`` run (docs/paper/fig5.png, copied).
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_OUT = ROOT / "docs" / "img"


def _save(plt, fig, path: Path) -> Path:
    """Lay the figure out, write it as PNG and free it."""
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _reference():
    from gearset.presets.ravigneaux import RavigneauxDesign

    return RavigneauxDesign()


def draw_schematic(path: Path) -> Path:
    """Front view: s1 and the short planets a_n (front plane), s2, the long planets b_n and the
    ring r (rear plane, s2 dashed where s1 covers it), the carrier c through the planet centres;
    every mesh point named."""
    plt = _pyplot()
    d = _reference()
    r = d.pitch_radius
    rs1, rs2, rr, ra, rb = (r(z) * 1e3 for z in (d.z_s1, d.z_s2, d.z_r, d.z_a, d.z_b))
    ca, cb = d.centre_distance_s1a * 1e3, d.centre_distance_s2b * 1e3
    gap = d.pair_angle  # angle between a_n and b_n centres seen from the axis, rad
    fig, ax = plt.subplots(figsize=(7.2, 7.2))
    circle = plt.Circle
    ax.add_patch(circle((0, 0), rr, fill=False, lw=2.5, color="0.25"))
    ax.add_patch(circle((0, 0), rr + d.ring_rim * 1e3, fill=False, lw=1, color="0.25"))
    ax.add_patch(circle((0, 0), rs2, fill=False, lw=1.8, ls="--", color="tab:green"))
    ax.add_patch(circle((0, 0), rs1, color="tab:blue", alpha=0.35))
    ax.add_patch(circle((0, 0), (ca + cb) / 2, fill=False, lw=0.8, ls=":", color="tab:purple"))
    ax.text(0, 0, "s1", ha="center", va="center", fontsize=12, weight="bold", color="tab:blue")
    ax.text(0, -rs2 - 4, "s2", ha="center", va="top", fontsize=12, weight="bold", color="tab:green")
    ring_label = (rr + d.ring_rim * 1e3) * 0.75
    ax.text(-ring_label, -ring_label, "r (ring)", ha="right", va="top", fontsize=12, weight="bold")
    meshes = []
    for n in range(d.n_planets):
        tb = math.pi / 2 + 2 * math.pi * n / d.n_planets
        ta = tb - gap
        pa = np.array([ca * math.cos(ta), ca * math.sin(ta)])
        pb = np.array([cb * math.cos(tb), cb * math.sin(tb)])
        ax.add_patch(circle(pa, ra, color="tab:orange", alpha=0.45))
        ax.add_patch(circle(pb, rb, color="tab:red", alpha=0.45))
        ax.plot([0, pa[0]], [0, pa[1]], color="tab:purple", lw=0.6)
        ax.plot([0, pb[0]], [0, pb[1]], color="tab:purple", lw=0.6)
        ax.text(*pa, f"a{n + 1}", ha="center", va="center", fontsize=11, weight="bold")
        ax.text(*pb, f"b{n + 1}", ha="center", va="center", fontsize=11, weight="bold")
        ua, ub = pa / ca, pb / cb
        meshes += [
            (ua * rs1, f"s1a[{n + 1}]"),
            (ub * rs2, f"s2b[{n + 1}]"),
            (ub * rr, f"rb[{n + 1}]"),
            (pa + (pb - pa) * ra / (ra + rb), f"ab[{n + 1}]"),
        ]
    for point, name in meshes:
        ax.plot(*point, "k*", ms=9)
        out = point / max(np.linalg.norm(point), 1e-9)
        ax.annotate(name, point, point + 9 * out + np.array([0, 2]), fontsize=8, ha="center")
    ax.text(
        -rr,
        -rr - 16,
        f"N = {d.n_planets} planet pairs; teeth s1 {d.z_s1}, s2 {d.z_s2}, r {d.z_r}, a {d.z_a}, b {d.z_b}; "
        f"module {d.module * 1e3:g} mm\n"
        "c: the carrier (dotted) holds the planets; * a mesh (its FMU name). Reference load case:\n"
        "s1 in, s2 out, ring fixed. s2 and the ring sit in the rear plane with the long planets b_n.",
        fontsize=8,
        va="top",
    )
    lim = rr + d.ring_rim * 1e3 + 12
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim - 22, lim)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title("Ravigneaux gear set (reference design), seen along its axis")
    return _save(plt, fig, path)


def _block(ax, title: str, inputs: list[str], outputs: list[str], notes: str) -> None:
    from matplotlib.patches import FancyBboxPatch

    ax.add_patch(FancyBboxPatch((0.33, 0.12), 0.34, 0.76, boxstyle="round,pad=0.02", fc="#e8eef7", ec="k"))
    ax.text(0.5, 0.83, "RavigneauxGearset.fmu", ha="center", weight="bold", fontsize=9)
    ax.text(0.5, 0.5, notes, ha="center", va="center", fontsize=7)
    for i, name in enumerate(inputs):
        y = 0.75 - i * 0.6 / max(len(inputs) - 1, 1)
        ax.annotate("", (0.33, y), (0.22, y), arrowprops=dict(arrowstyle="->"))
        ax.text(0.21, y, name, ha="right", va="center", fontsize=8, family="monospace")
    for i, name in enumerate(outputs):
        y = 0.75 - i * 0.6 / max(len(outputs) - 1, 1)
        ax.annotate("", (0.78, y), (0.67, y), arrowprops=dict(arrowstyle="->"))
        ax.text(0.79, y, name, ha="left", va="center", fontsize=8, family="monospace")
    ax.set_title(title, fontsize=10)
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.axis("off")


def draw_fmu_block(path: Path) -> Path:
    """The FMU in its two flange modes; every name drawn is checked against the variable list."""
    from gearset_fmu.interface import all_variables

    plt = _pyplot()
    known = {v.name for v in all_variables()}
    torque_in = ["mesh_frequency  [rad/s]", "input_flange.tau  [N m]", "output_flange.tau  [N m]"]
    motion_in = [
        "mesh_frequency  [rad/s]",
        "input_flange.phi  [rad]",
        "input_flange.w  [rad/s]",
        "output_flange.phi  [rad]",
        "output_flange.w  [rad/s]",
    ]
    common_out = ["s1a[n].delta, .force, .contact", "s2b[n].*, rb[n].*, ab[n].*", "<mesh>.cycle.*"]
    torque_out = [*common_out, "s1.w, s2.w, r.w, c.w", "status_message"]
    motion_out = [*common_out, "input_flange.shaft_torque  [N m]", "output_flange.shaft_torque  [N m]"]
    for label in torque_in + motion_in + torque_out + motion_out:
        name = label.split()[0].rstrip(",")
        if "[n]" not in name and "<" not in name and name not in known:
            raise KeyError(f"the block diagram names {name!r}, which the FMU does not have")
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
    _block(
        axes[0],
        "torque mode (input_flange.mode = output_flange.mode = torque)",
        torque_in,
        torque_out,
        "external torques act\non the input and\noutput members\n\n"
        "mesh phase from\nmesh_frequency\n(prescribed)",
    )
    _block(
        axes[1],
        "motion mode (both flanges motion)",
        motion_in,
        motion_out,
        "shaft ends drive the\nmembers through\n*.shaft_stiffness,\n*.shaft_damping\n\n"
        "rolling: mesh phase\nfrom z_s1 (w_s1 - w_c)\n+ mesh_frequency (set 0)",
    )
    return _save(plt, fig, path)


def draw_force_law(path: Path) -> Path:
    """One mesh driven through a harmonic deflection cycle delta = A sin(w t) across the gap: the
    force of the model's mesh element for both damping models, against the deflection."""
    from gearset.element import mesh_element_array

    plt = _pyplot()
    k, half_gap = 5e8, 50e-6  # N/m, m: the reference s1-a stiffness, b = 2 b_d
    c = 726.0  # N s/m: the order of the reference meshes' damping
    amplitude, w = 70e-6, 2 * math.pi * 10e3  # m, rad/s: a 10 kHz cycle reaching 20 um into contact
    t = np.linspace(0.0, 2 * math.pi / w, 4001)
    delta, rate = amplitude * np.sin(w * t), amplitude * w * np.cos(w * t)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.axvspan(-half_gap * 1e6, half_gap * 1e6, color="0.92")
    for model, color, style, label in (
        (0.0, "tab:blue", "-", "viscous (the paper's): c delta' acts in the gap too"),
        (1.0, "tab:red", "--", "contact (ElastoBacklash): zero in the gap, never pulls"),
    ):
        force, _, _ = mesh_element_array(delta, rate, k, c, half_gap, model)
        ax.plot(delta * 1e6, force * 1e-3, style, color=color, lw=1.8, label=label)
    line = np.linspace(-amplitude, amplitude, 281)
    elastic, _, _ = mesh_element_array(line, 0.0, k, 0.0, half_gap, 0.0)
    ax.plot(line * 1e6, elastic * 1e-3, color="0.5", lw=1, label="elastic part k f(delta)")
    ax.text(0, -8, "gap: |delta| < b/2", ha="center", fontsize=8)
    ax.set_xlabel("mesh deflection delta (um)")
    ax.set_ylabel("mesh force (kN)")
    ax.set_title(
        f"One mesh over a cycle delta = {amplitude * 1e6:.0f} um sin(w t), 10 kHz: k = {k:.0e} N/m, "
        f"c = {c:.0f} N s/m, b = {2 * half_gap * 1e6:.0f} um",
        fontsize=9,
    )
    ax.legend(fontsize=7.5, loc="upper left")
    ax.grid(alpha=0.3)
    return _save(plt, fig, path)


def draw_campbell(path: Path) -> Path:
    """Natural frequencies of the reference set against s1 speed (ring fixed), with the mesh
    order and its second harmonic: a crossing is a speed where mesh excitation meets a mode."""
    from gearset import assemble, kinematic_speeds
    from gearset.linear import modes

    plt = _pyplot()
    d = _reference()
    system = assemble(d.network())
    md = modes(system)
    speeds = kinematic_speeds(system, "s1")
    order = abs(d.z_s1 * (speeds["s1"] - speeds["c"]))
    rpm = np.linspace(0, 20000, 2)
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for f, driven in zip(md.frequencies / (2 * math.pi), md.in_phase()):
        ax.axhline(
            f, color="tab:red" if driven else "0.6", lw=1.6 if driven else 0.8, ls="-" if driven else "--"
        )
        ax.text(20000, f, f" {f:.0f} Hz", va="center", fontsize=7, color="tab:red" if driven else "0.4")
    for h, color in ((1, "tab:blue"), (2, "tab:green")):
        ax.plot(
            rpm, h * order * rpm / 60, color=color, label=f"{h} x mesh order ({h * order:.2f} x s1 speed)"
        )
        for f, driven in zip(md.frequencies / (2 * math.pi), md.in_phase()):
            n = f * 60 / (h * order)
            if driven and n <= 20000:
                ax.plot(n, f, "o", color=color, ms=5)
    ax.plot([], [], color="tab:red", lw=1.6, label="mode driven by in-phase mesh excitation")
    ax.plot([], [], color="0.6", ls="--", lw=0.8, label="planet mode (not driven in phase)")
    ax.set_xlim(0, 20000)
    ax.set_ylim(0, md.frequencies.max() / (2 * math.pi) * 1.15)
    ax.set_xlabel("s1 speed (rpm), ring fixed")
    ax.set_ylabel("frequency (Hz)")
    ax.set_title("Campbell diagram of the reference set (linear modes, mean stiffness)", fontsize=10)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(alpha=0.3)
    return _save(plt, fig, path)


def copy_run_picture(source: Path, path: Path) -> Path | None:
    """A picture a run drew (compare's showcase figure, figures' Fig. 5); None if not there."""
    if not source.exists():
        return None
    shutil.copyfile(source, path)
    return path


def draw_all(
    out: Path | None = None,
    compare_dir: Path = Path("results/compare"),
    paper_dir: Path = ROOT / "docs" / "paper",
) -> list[Path]:
    """Every picture into ``out`` (default docs/img/ of the checkout); the run pictures only
    when their run's output is there."""
    out = out or DEFAULT_OUT
    out.mkdir(parents=True, exist_ok=True)
    written = [
        draw_schematic(out / "schematic.png"),
        draw_fmu_block(out / "fmu_block.png"),
        draw_force_law(out / "force_law.png"),
        draw_campbell(out / "campbell.png"),
    ]
    for source, name in (
        (compare_dir / "showcase" / "compare.png", "showcase.png"),
        (paper_dir / "fig5.png", "fig5.png"),
    ):
        copied = copy_run_picture(source, out / name)
        if copied:
            written.append(copied)
    return written


__all__ = ["draw_all", "draw_campbell", "draw_fmu_block", "draw_force_law", "draw_schematic"]
