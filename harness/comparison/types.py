"""The typed records the comparison works on: sweep points from the FMU, and the harmonic-balance
reference (branches and the projections of the FMU's steady states). Amplitudes are half
peak-to-peak mesh deflections in b_d; Omega is w / w_d."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

PERIODIC, NOT_SETTLED, APERIODIC = "periodic", "not_settled", "aperiodic"


@dataclass(frozen=True)
class SweepPoint:
    """One FMU sweep point. direction: 'up' or 'down'. index: position in its sweep. status:
    PERIODIC, NOT_SETTLED or APERIODIC. order: n of a period-n motion (0 when not periodic).
    amplitude: of the compared mesh. poincare: its deflection once per mesh period (b_d), the
    last samples of the point. fragile: its label could flip with the last bits of the run
    (``harness.sweeps.robustness``): counted apart from the robust points."""

    direction: str
    index: int
    omega: float
    status: str
    order: int
    amplitude: float
    poincare: tuple[float, ...] = ()
    fragile: bool = False

    @property
    def steady(self) -> bool:
        return self.status == PERIODIC


@dataclass(frozen=True)
class HbmPoint:
    """One solution on a branch: Omega, amplitude (b_d), stability (None if not computed), its
    position along the branch (arclength in the solver's scaled unknowns) and the extremes of
    the compared mesh's deflection (b_d)."""

    omega: float
    amplitude: float
    stable: bool | None
    arclength: float = float("nan")
    minimum: float = float("nan")
    maximum: float = float("nan")


@dataclass(frozen=True)
class Bifurcation:
    """kind: 'fold', 'period_doubling' or 'neimark_sacker'; omega: where it was localised;
    arclength: where along its branch (that of the point before it)."""

    kind: str
    omega: float
    arclength: float = float("nan")


@dataclass(frozen=True)
class HbmBranch:
    """A traced branch: index, period (in mesh periods), how it started (origin) and ended
    (status), its points in arclength order and its bifurcations."""

    index: int
    period: int
    origin: str
    status: str
    points: tuple[HbmPoint, ...]
    bifurcations: tuple[Bifurcation, ...] = ()

    @property
    def folds(self) -> tuple[Bifurcation, ...]:
        return tuple(b for b in self.bifurcations if b.kind == "fold")


@dataclass(frozen=True)
class Projection:
    """The harmonic-balance solution of one FMU steady state, corrected at its Omega from the
    FMU's own state (same period). branch: the branch it lies on (None if it failed or no
    branch was traced from it) and arclength: where along it. amplitude / stable: of that
    solution."""

    direction: str
    index: int
    omega: float
    period: int
    converged: bool
    amplitude: float = float("nan")
    stable: bool | None = None
    branch: int | None = None
    arclength: float = float("nan")


@dataclass(frozen=True)
class HbmReference:
    """The reference for one study: harmonics H (per mesh frequency), the branches and the
    projections of the FMU's steady states, plus counts of the work done."""

    harmonics: int
    branches: tuple[HbmBranch, ...]
    projections: tuple[Projection, ...] = ()
    work: dict = field(default_factory=dict)

    def branch(self, index: int) -> HbmBranch:
        return next(b for b in self.branches if b.index == index)

    def projection(self, direction: str, index: int) -> Projection | None:
        return next((p for p in self.projections if p.direction == direction and p.index == index), None)


def reference_to_json(reference: HbmReference) -> dict[str, Any]:
    """A reference as JSON-able data (floats written exactly: ``reference_from_json`` gives it back)."""
    return asdict(reference)


def reference_from_json(data: dict[str, Any]) -> HbmReference:
    branches = tuple(
        HbmBranch(
            b["index"],
            b["period"],
            b["origin"],
            b["status"],
            tuple(HbmPoint(**p) for p in b["points"]),
            tuple(Bifurcation(**f) for f in b["bifurcations"]),
        )
        for b in data["branches"]
    )
    projections = tuple(Projection(**p) for p in data["projections"])
    return HbmReference(data["harmonics"], branches, projections, dict(data["work"]))
