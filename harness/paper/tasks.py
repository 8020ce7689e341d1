"""The independent pieces of work behind the paper's figures, as functions a Dask worker runs.
Each writes its result as a file and returns its path or a small summary, so a re-run with
``resume`` skips what is already on disk (a file that exists is complete: written, then renamed).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from harness.paper import methods
from harness.paper.designs import PaperDesign
from harness.paper.open_parameters import OpenParameters


def describing_function_task(
    point: PaperDesign, open_: OpenParameters, omega_min: float, omega_max: float, max_points: int, path: str
) -> str:
    answer = methods.describing_function(point.design(open_), omega_min, omega_max, max_points)
    methods.save_answer(Path(path), answer)
    return path


#: Where the converged HBM also starts from the describing function: across the span of the
#: paper's jumps, where the FMU's motion may be aperiodic and give no state to start from.
GUESS_OMEGAS = (0.45, 0.55, 0.65, 0.75, 0.85, 0.95, 1.05)


@dataclass(frozen=True)
class DescribingFunctionGuesses:
    """Starts of the converged HBM from the describing function: called with a design, its
    solutions at ``GUESS_OMEGAS`` within [omega_min, omega_max] (continued with at most
    ``max_points`` points per branch). A frozen dataclass, so its repr names it in the
    reference's signature."""

    omega_min: float
    omega_max: float
    max_points: int = 1000

    def __call__(self, design) -> tuple[tuple[float, np.ndarray], ...]:
        omegas = tuple(w for w in GUESS_OMEGAS if self.omega_min <= w <= self.omega_max)
        return methods.describing_function_guesses(
            design, omegas, self.omega_min, self.omega_max, self.max_points
        )


def fig8_task(
    model, b: float, omega: float, settle: int, keep: int, spp: int, steady, folder: str
) -> dict[str, Any]:
    """One Fig. 8 case through the FMU, from rest: the time history of delta_s2b1 (CSV), its
    steady-state label (the sweep's detector on the kept periods) and the extremes of the last
    five periods (b_d)."""
    from harness.results import write_csv
    from harness.sweeps.postprocess import impact_regime
    from harness.sweeps.steady import detect
    from harness.sweeps.sweep import time_history

    tau, delta, rate = time_history(model, omega, methods.MESH, settle, keep, spp)
    n = keep * spp
    tau, delta, rate = tau[-n:], delta[-n:], rate[-n:]
    verdict = detect(delta, dataclasses.replace(steady, samples_per_period=spp, min_periods=1))
    last = slice(-5 * spp, None)
    lo, hi = float(delta[last].min()), float(delta[last].max())
    folder_ = Path(folder)
    name = f"fig8_b{b:g}_Omega{omega:g}"
    write_csv(folder_ / f"{name}.csv", {"time": tau, "delta_bar": delta, "delta_bar_rate": rate})
    summary = {
        "b": b,
        "omega": omega,
        "spp": spp,
        "label": verdict.label,
        "residual": float(verdict.residual),
        "min": lo,
        "max": hi,
        "regime": impact_regime(lo, hi, model.half_backlash),
        "csv": f"{name}.csv",
    }
    tmp = folder_ / f"{name}.tmp"
    tmp.write_text(json.dumps(summary) + "\n")
    tmp.replace(folder_ / f"{name}.json")
    return summary


def load_fig8(folder: Path, b: float, omega: float) -> tuple[dict[str, Any], dict[str, np.ndarray]] | None:
    from harness.results import read_csv

    path = folder / f"fig8_b{b:g}_Omega{omega:g}.json"
    if not path.exists():
        return None
    summary = json.loads(path.read_text())
    return summary, read_csv(folder / summary["csv"])


__all__ = ["DescribingFunctionGuesses", "describing_function_task", "fig8_task", "load_fig8"]
