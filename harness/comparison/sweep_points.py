"""A study's sweep files as the comparison reads them: typed points, and the steady ones' model
states that seed the harmonic-balance reference."""

from __future__ import annotations

import math
from pathlib import Path

from harness.comparison.hbm_reference import Seed
from harness.comparison.types import PERIODIC, SweepPoint


def points_and_seeds(
    out: Path, options, mesh: str, twin: Path | None = None
) -> tuple[dict[str, list[SweepPoint]], list[Seed]]:
    """The sweep files of a study as typed points, and the steady ones' model states. ``twin``:
    the folder of the perturbed twin sweep, if one ran (its label changes mark fragile points)."""
    from harness.sweeps.robustness import fragile
    from harness.sweeps.sweep import STATUS_CODES, load_sweep, poincare_names, state_names

    status_names = {v: k for k, v in STATUS_CODES.items()}
    twins = load_sweep(twin, options) if twin is not None and twin.exists() else {}
    sweeps, seeds = {}, []
    for direction, cols in load_sweep(out, options).items():
        states = state_names(cols)
        weak = fragile(cols, twins.get(direction), options)
        pts = []
        for i in range(len(cols["omega"])):
            status = status_names[int(cols["status"][i])]
            order = int(cols["order"][i])
            poincare = tuple(
                float(cols[c][i]) for c in poincare_names(mesh, options) if math.isfinite(cols[c][i])
            )
            pts.append(
                SweepPoint(
                    direction,
                    int(cols["index"][i]),
                    float(cols["omega"][i]),
                    status,
                    order,
                    float(cols[f"{mesh}.amplitude"][i]),
                    poincare,
                    bool(weak[i]),
                )
            )
            state = tuple(float(cols[c][i]) for c in states)
            if status == PERIODIC and states and all(math.isfinite(v) for v in state):
                seeds.append(Seed(direction, int(cols["index"][i]), float(cols["omega"][i]), order, state))
        sweeps[direction] = pts
    return sweeps, seeds


__all__ = ["points_and_seeds"]
