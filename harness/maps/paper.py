"""The paper's questions as maps: Omega against backlash b (its Fig. 5's effect), against the
stiffness fluctuation C_k (Fig. 6's) and against the TE amplitude e_a (Fig. 7's), on the study
that keeps contact (``showcase``) and, for e_a, on the paper's base study up to where it starts
to rattle. ``python -m harness.maps.paper OUT [NAME ...]`` writes each map's folder (PNG, one
CSV per boundary, regions, JSON) under OUT.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

from harness.maps.boundaries import TraceOptions
from harness.maps.plan import MapPlan

B_D = 50e-6  # m: the reference set's b_d (the studies' dimensionless lengths are in it)


@dataclass(frozen=True)
class PaperMap:
    """name: folder. study: 'showcase' or 'paper'. key / low / high: the varied field (SI).
    figure: the paper's figure whose effect the map shows. seeds / max_points / max_boundaries:
    the plan's (a backlash moves the mean deflection with it, so its curves need more points)."""

    name: str
    study: str
    key: str
    low: float
    high: float
    figure: str
    seeds: int = 2
    max_points: int = 120
    max_boundaries: int = 8
    max_step: float = 0.05
    max_arclength: float = 50.0


PAPER_MAPS = (
    PaperMap(
        "showcase_backlash", "showcase", "backlash", 0.5 * B_D, 4.0 * B_D, "Fig. 5", 5, 150, 10, 2.0, 2000.0
    ),
    PaperMap("showcase_stiffness_ratio", "showcase", "stiffness_ratio", 0.01, 0.3, "Fig. 6"),
    PaperMap(
        "showcase_te_amplitude",
        "showcase",
        "te_amplitude",
        0.005 * B_D,
        0.12 * B_D,
        "Fig. 7",
        2,
        150,
        8,
        2.0,
        2000.0,
    ),
    PaperMap(
        "paper_te_amplitude",
        "paper",
        "te_amplitude",
        0.005 * B_D,
        0.2 * B_D,
        "Fig. 7",
        2,
        150,
        8,
        2.0,
        2000.0,
    ),
)


def plan_of(m: PaperMap) -> MapPlan:
    from harness.comparison.studies import study

    s = study(m.study)
    return MapPlan(
        s.design(),
        m.key,
        m.low,
        m.high,
        max(s.omega_min, 0.2),
        min(s.omega_max, 1.6),
        harmonics=3,
        seeds=m.seeds,
        trace=TraceOptions(max_points=m.max_points, max_step=m.max_step, max_arclength=m.max_arclength),
        max_boundaries=m.max_boundaries,
        name=f"{m.study} study",
    )


def main(argv: list[str]) -> int:
    from harness.maps.run import run_map

    out, names = Path(argv[0]), argv[1:]
    for m in PAPER_MAPS:
        if not names or m.name in names:
            run_map(plan_of(m), out / m.name)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
