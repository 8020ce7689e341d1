"""What a map computes, validated at once (every problem with its name and value), and its plan text."""

from __future__ import annotations

import dataclasses
import math
import typing
from dataclasses import dataclass, field

import numpy as np

from gearset.errors import ParameterError
from harness.hbm.family import ParameterAxis, box_span
from harness.hbm.options import ContinuationOptions
from harness.maps.boundaries import trace_options


@dataclass(frozen=True)
class MapPlan:
    """design: the design dataclass (its other fields fixed). key / low / high: the varied scalar
    field and its range (SI, the field's unit). omega_low / omega_high: the Omega box
    (dimensionless). harmonics: H of the harmonic balance. seeds: one-parameter seed lines, from
    the top of the p range down (the boundaries start on them; they also label the regions).
    doublings: localise period doublings on the seed lines (needs their stability: slower).
    trace: budget per boundary. max_boundaries: boundaries at most. seed_points: points per
    seed line at most. verify: N of an N x N FMU grid (0: none). name: for titles and files.
    kinds: the continued boundaries, 'grazing' and/or 'fold'. fmu: the FMU packaging of the
    verify grid (sweeps.FMU_KINDS)."""

    design: object
    key: str
    low: float
    high: float
    omega_low: float = 0.2
    omega_high: float = 1.6
    harmonics: int = 5
    seeds: int = 4
    doublings: bool = False
    trace: ContinuationOptions = field(default_factory=trace_options)
    max_boundaries: int = 12
    seed_points: int = 600
    verify: int = 0
    name: str = ""
    kinds: tuple[str, ...] = ("grazing", "fold")
    fmu: str = "python"

    def problems(self) -> list[str]:
        from harness.sweeps.options import FMU_KINDS

        out = []
        if self.fmu not in FMU_KINDS:
            out.append(f"--fmu {self.fmu!r}: choose from {', '.join(FMU_KINDS)}")
        fields = {f.name: f for f in dataclasses.fields(self.design)}
        hints = typing.get_type_hints(type(self.design))
        if self.key not in fields:
            out.append(f"--vary {self.key!r}: no such parameter of {type(self.design).__name__}")
        elif hints[self.key] is not float:
            out.append(f"--vary {self.key!r}: not a scalar real field (it is {hints[self.key]})")
        if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high):
            out.append(f"--vary range [{self.low}, {self.high}]: need finite low < high")
        if not (
            math.isfinite(self.omega_low)
            and math.isfinite(self.omega_high)
            and 0 < self.omega_low < self.omega_high
        ):
            out.append(f"--omega [{self.omega_low}, {self.omega_high}]: need 0 < low < high")
        if self.harmonics < 1:
            out.append(f"--harmonics = {self.harmonics}: must be >= 1")
        if self.seeds < 1:
            out.append(f"--seeds = {self.seeds}: must be >= 1")
        if self.verify < 0 or self.verify == 1:
            out.append(f"--verify = {self.verify}: 0 (none) or N >= 2")
        unknown = [k for k in self.kinds if k not in ("grazing", "fold")]
        if unknown or not self.kinds:
            out.append(f"--boundaries {list(self.kinds)}: choose from grazing, fold")
        if self.trace.max_points < 2:
            out.append(f"--max-points = {self.trace.max_points}: must be >= 2")
        if not out:
            for value in (self.low, self.high):
                try:
                    dataclasses.replace(self.design, **{self.key: value}).network()
                except ParameterError as exc:
                    out += [f"--vary {self.key} = {value:g}: {p}" for p in exc.problems]
        return out

    def check(self) -> None:
        problems = self.problems()
        if problems:
            raise ParameterError(problems, "map")

    @property
    def axis(self) -> ParameterAxis:
        return ParameterAxis(self.key, self.low, self.high, box_span(self.omega_low, self.omega_high))

    def seed_values(self) -> list[float]:
        """Scaled p of the seed lines: the top of the box first, evenly spaced downwards."""
        span = self.axis.span
        return [float(v) for v in np.linspace(span, 0.0, self.seeds, endpoint=False)]

    def text(self) -> str:
        axis = self.axis
        seeds = ", ".join(f"{axis.physical(p):.4g}" for p in self.seed_values())
        t = self.trace
        name = self.name or type(self.design).__name__
        lines = [
            f"map of {name}: Omega {self.omega_low:g}..{self.omega_high:g} "
            f"x {self.key} {self.low:g}..{self.high:g}",
            f"  harmonic balance: H = {self.harmonics} (AFT), period-1 branches",
            f"  {self.seeds} seed lines at {self.key} = {seeds}, each <= {self.seed_points} points",
            "  boundaries: grazing (single- and double-sided onset) and fold curves by two-parameter "
            f"continuation, at most {self.max_boundaries}, each <= {t.max_points} points and arclength "
            f"{t.max_arclength:g} per direction",
            "  covers: the boxed plane only; a boundary is found when it passes through a fold or "
            "grazing point of a seed line (a closed curve between two seed lines is missed: add "
            "--seeds); regions are labelled from the seed lines and a line at the box's low edge",
            "  period doubling: "
            + ("localised on the seed lines" if self.doublings else "off (--doublings)"),
            "  FMU check: "
            + (
                f"{self.verify} x {self.verify} grid of stepped sweeps"
                if self.verify
                else "none (--verify N)"
            ),
        ]
        return "\n".join(lines)


def reference_te_plan(
    omega: tuple[float, float],
    te_amplitude: tuple[float, float],
    seeds: int = 1,
    max_points: int = 120,
    kinds: tuple[str, ...] = ("grazing", "fold"),
    harmonics: int = 3,
) -> MapPlan:
    """A map of the Ravigneaux reference set over the Omega box and the TE amplitude range (m),
    with ``max_points`` per boundary and direction."""
    from gearset.presets import preset

    return MapPlan(
        preset("ravigneaux_reference"),
        "te_amplitude",
        *te_amplitude,
        *omega,
        harmonics=harmonics,
        seeds=seeds,
        trace=trace_options(max_points=max_points),
        kinds=kinds,
    )
