"""A small demo of the model: time histories of the s2-b1 mesh at the paper's Fig. 8 cases
(backlash b, mesh frequency Omega), run with the in-process kernel to steady state."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from gearset import Simulator, StepPolicy, assemble, scales
from gearset.presets import with_dimensionless
from harness.paper.claims import FIG8_CASES
from harness.results import write_csv, write_metadata
from harness.sweeps.postprocess import impact_regime, poincare_spread

MESH = "s2b[1]"


def run_case(design, backlash: float, omega: float, settle: int = 300, keep: int = 5, spp: int = 128):
    """Steady state of one (b, Omega) case; returns times (s), delta_bar and a summary."""
    design = with_dimensionless(design, backlash=backlash)
    system = assemble(design.network())
    sc = scales(system.network)
    sim = Simulator(system)
    w = sc.frequency_from_dimensionless(omega)
    period = 2 * math.pi / w
    traj = sim.run(settle * period, w, policy=StepPolicy(spp, 32), dt=period / spp)
    k = system.mesh_index(MESH)
    delta = traj.deflection[:, k] / sc.length
    window = slice(-keep * spp - 1, None)
    once = delta[::spp][-40:]
    hb = system.half_backlash[k] / sc.length
    summary = {
        "b": backlash,
        "Omega": omega,
        "min": float(delta[window].min()),
        "max": float(delta[window].max()),
        "regime": impact_regime(delta[window].min(), delta[window].max(), hb),
        "poincare_spread_last_40_periods": poincare_spread(once),
    }
    return traj.times[window] * sc.frequency, delta[window], summary


def run_demo(design, out: str, omegas: list[float] | None = None) -> list[dict]:
    cases = FIG8_CASES if not omegas else [(design.backlash / design.length_scale, o) for o in omegas]
    folder = Path(out)
    summaries, curves = [], []
    for b, omega in cases:
        tau, delta, summary = run_case(design, b, omega)
        write_csv(folder / f"delta_s2b1_b{b:g}_Omega{omega:g}.csv", {"time": tau, "delta_bar": delta})
        summaries.append(summary)
        curves.append((b, omega, tau, delta))
        print(
            f"b = {b:g}, Omega = {omega:g}: delta_bar in [{summary['min']:.3f}, {summary['max']:.3f}], "
            f"{summary['regime']}, Poincare spread {summary['poincare_spread_last_40_periods']:.2g}"
        )
    write_metadata(
        folder / "demo.json",
        dataclasses.replace(design),
        mesh=MESH,
        cases=summaries,
        time_unit="tau = w_d t",
        deflection_unit="delta / b_d",
    )
    _plot(folder / "demo.png", curves)
    print(f"wrote {folder}/")
    return summaries


def _plot(path: Path, curves) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(curves)
    cols = 3 if n >= 3 else n
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 2.8 * rows), squeeze=False)
    for ax, (b, omega, tau, delta) in zip(axes.flat, curves):
        periods = (tau - tau[0]) * omega / (2 * math.pi)  # tau = w_d t, so w t / 2 pi = Omega tau / 2 pi
        ax.plot(periods, delta, lw=0.8, label="delta_s2b1")
        for k, level in enumerate((b / 2, -b / 2)):
            ax.axhline(
                level, color="grey", lw=0.5, ls="--", label="contact boundaries +-b/2" if k == 0 else None
            )
        ax.set_title(
            f"b = {b:g}, Omega = {omega:g}: the last {periods[-1]:.0f} mesh periods of the steady state",
            fontsize=8,
        )
        ax.set_xlabel("time in mesh periods (w t / 2 pi)")
        ax.set_ylabel("delta_s2b1 / b_d")
        ax.legend(fontsize=6, loc="upper right")
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


__all__ = ["run_case", "run_demo"]
