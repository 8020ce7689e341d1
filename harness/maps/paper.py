"""The paper's questions as maps: Omega against backlash b (its Fig. 5's effect), against the
stiffness fluctuation C_k (Fig. 6's) and against the TE amplitude e_a (Fig. 7's), on the study
that keeps contact (``showcase``) and, for e_a, on the paper's base study up to where it starts
to rattle. ``python -m harness.maps.paper OUT [NAME ...]`` writes each map's folder (PNG, one
CSV per boundary, regions, JSON) under OUT.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from pathlib import Path

from harness.maps.boundaries import trace_options
from harness.maps.plan import MapPlan

B_D = 50e-6  # m: the reference set's b_d (the studies' dimensionless lengths are in it)


#: the backlash and TE maps' curves run far in x for a small change of the parameter: long steps
LONG_CURVES = trace_options(max_points=150, max_step=2.0, max_arclength=2000.0)


@dataclass(frozen=True)
class PaperMap:
    """name: folder. study: 'showcase' or 'paper'. vary: the varied field and its range (SI).
    figure: the paper's figure whose effect the map shows. budget: MapPlan fields that differ
    from the paper maps' defaults (``plan_of``)."""

    name: str
    study: str
    vary: tuple[str, float, float]
    figure: str
    budget: dict = field(default_factory=dict)


PAPER_MAPS = (
    PaperMap(
        "showcase_backlash",
        "showcase",
        ("backlash", 0.5 * B_D, 4.0 * B_D),
        "Fig. 5",
        {"seeds": 5, "max_boundaries": 10, "trace": LONG_CURVES},
    ),
    PaperMap("showcase_stiffness_ratio", "showcase", ("stiffness_ratio", 0.01, 0.3), "Fig. 6"),
    PaperMap(
        "showcase_te_amplitude",
        "showcase",
        ("te_amplitude", 0.005 * B_D, 0.12 * B_D),
        "Fig. 7",
        {"trace": LONG_CURVES},
    ),
    PaperMap(
        "paper_te_amplitude",
        "paper",
        ("te_amplitude", 0.005 * B_D, 0.2 * B_D),
        "Fig. 7",
        {"trace": LONG_CURVES},
    ),
)


def plan_of(m: PaperMap) -> MapPlan:
    """H = 3, two seed lines, at most 8 boundaries of 120 points a way, unless ``m.budget`` says."""
    from harness.comparison.studies import study

    s = study(m.study)
    budget = {"seeds": 2, "max_boundaries": 8, "trace": trace_options(max_points=120), **m.budget}
    return MapPlan(
        s.design(),
        *m.vary,
        max(s.omega_min, 0.2),
        min(s.omega_max, 1.6),
        harmonics=3,
        name=f"{m.study} study",
        **budget,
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
