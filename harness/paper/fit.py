"""The fit of what the paper leaves open: per reading of the open parameters, how far the
describing function's double-valued ranges end from the paper's; the best grid reading refined
in the damping ratio by golden section."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from harness.paper.answers import BranchAnswer
from harness.paper.claims import (
    PAPER_DOUBLE_VALUED_B,
    PAPER_DOUBLE_VALUED_CK,
    RANGE_TOLERANCE,
    range_residuals,
)
from harness.paper.designs import (
    PaperDesign,
    family_point,
    fitted_designs,
)
from harness.paper.open_parameters import OpenParameters, golden_section, rms


def fit_residuals(per_design: dict[PaperDesign, BranchAnswer]) -> dict[str, list[float]]:
    """Per curve with ranges in the paper, each range end's distance from the paper's."""
    out = {}
    for family, paper in (("b", PAPER_DOUBLE_VALUED_B), ("ck", PAPER_DOUBLE_VALUED_CK)):
        for v, ranges in paper.items():
            a = per_design.get(family_point(family, v))
            if a is not None:
                out[f"{family} = {v:g}"] = range_residuals(ranges, a.double_valued_ranges())
    return out


def _fit_score(residuals: dict[str, list[float]]) -> float:
    return rms([r for rs in residuals.values() for r in rs])


def run_fit(run, scan: dict[OpenParameters, dict[PaperDesign, BranchAnswer]]) -> dict[str, Any]:
    """The best grid reading, refined in the damping ratio by golden section."""
    o = run.options
    fitted = [p for p in fitted_designs() if p in run.points]
    graded = {
        r: fit_residuals({p: a for p, a in answers.items() if p in fitted}) for r, answers in scan.items()
    }
    best = min(graded, key=lambda r: _fit_score(graded[r]))
    xs = sorted(o.xi_grid)
    i = xs.index(best.damping_ratio) if best.damping_ratio in xs else 0
    lo, hi = xs[max(0, i - 1)], xs[min(len(xs) - 1, i + 1)]

    def score(xi: float) -> float:
        reading = dataclasses.replace(best, damping_ratio=round(xi, 6))
        return _fit_score(fit_residuals(run.df_answers(reading, fitted)))

    if hi > lo:
        xi, _, tried = golden_section(score, lo, hi, o.fit_evaluations)
    else:
        xi, tried = best.damping_ratio, []
    refined = dataclasses.replace(best, damping_ratio=round(xi, 6))
    if _fit_score(graded[best]) <= score(refined.damping_ratio):
        refined = best
    residuals = fit_residuals(run.df_answers(refined, fitted))
    worst = max((r for rs in residuals.values() for r in rs), default=math.nan)
    return {
        "best": dataclasses.asdict(refined) | {"label": refined.label()},
        "rms": _fit_score(residuals),
        "largest_end_distance": worst,
        "within_tolerance": bool(worst <= RANGE_TOLERANCE),
        "tolerance": RANGE_TOLERANCE,
        "residuals_per_curve": residuals,
        "grid": [
            dataclasses.asdict(r)
            | {"rms": _fit_score(g), "largest_end_distance": max(x for rs in g.values() for x in rs)}
            for r, g in graded.items()
        ],
        "golden_section": [{"damping_ratio": x, "rms": f} for x, f in tried],
        "reading": refined,
    }


def open_parameters(scan: dict[OpenParameters, dict[PaperDesign, BranchAnswer]]) -> list[dict[str, Any]]:
    """Per reading of the open parameters, the describing function's double-valued ranges and
    the impact regimes near resonance (0.52 <= Omega <= 1.1) of every design."""
    from harness.paper.claims import NEAR_RESONANCE

    return [
        dataclasses.asdict(r)
        | {
            "label": r.label(),
            "designs": {
                p.key: {
                    "ranges": [[round(lo, 4), round(hi, 4)] for lo, hi in a.double_valued_ranges()],
                    "regimes_near_resonance": sorted(a.regimes_in(*NEAR_RESONANCE)),
                }
                for p, a in answers.items()
            },
        }
        for r, answers in scan.items()
    ]


__all__ = ["fit_residuals", "open_parameters", "run_fit"]
