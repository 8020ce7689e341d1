"""What the paper leaves open, as parameters of the reconstruction, and the fit of them to its
double-valued ranges with its own method.

The paper does not give its damping ratio (Table 1 is missing), says two things about the gap
(+-b/2 in eqs. 4 and 7c, +-b in eq. 10b), shows in-phase planets only by implication, and states
a torque pair that no ring-fixed set balances (150 N m in, 392 N m out). Each reading is an
``OpenParameters``; ``apply`` turns it into a design of the one model.

The fit scans the damping ratio on a grid for every gap convention and phasing, refines it by a
bounded golden-section search around the best grid point, and minimises the squared distances
of the describing function's range ends from the paper's (``range_residuals``). Budgets are in
evaluations, not seconds.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

GAPS = ("half", "full")  # +-b/2 (eqs. 4, 7c) or +-b (eq. 10b)
PHASINGS = ("in_phase", "sequential")
LOADS = ("input", "output")  # T_s1 = 150 N m given, or T_s2 = 392 N m given
PAPER_INPUT_TORQUE = 150.0  # N m on s1
PAPER_OUTPUT_TORQUE = 392.0  # N m on s2
#: The damping ratios scanned (the span a gear mesh is usually given).
XI_GRID = (0.02, 0.05, 0.1)


@dataclass(frozen=True)
class OpenParameters:
    """damping_ratio: xi of eq. 3b, -. gap: 'half' (dead zone +-b/2) or 'full' (+-b). phasing:
    'in_phase' or 'sequential' planet meshes. load: 'input' (T_s1 = 150 N m, T_s2 from the
    kinematics) or 'output' (T_s2 = 392 N m, T_s1 from the kinematics)."""

    damping_ratio: float = 0.05
    gap: str = "half"
    phasing: str = "in_phase"
    load: str = "input"

    def __post_init__(self) -> None:
        problems = []
        if not (math.isfinite(self.damping_ratio) and self.damping_ratio > 0):
            problems.append(f"damping_ratio = {self.damping_ratio!r}: must be positive")
        for name, allowed in (("gap", GAPS), ("phasing", PHASINGS), ("load", LOADS)):
            if getattr(self, name) not in allowed:
                problems.append(f"{name} = {getattr(self, name)!r}: choose from {', '.join(allowed)}")
        if problems:
            raise ValueError("; ".join(problems))

    @property
    def key(self) -> str:
        return f"xi{self.damping_ratio:g}_{self.gap}_{self.phasing}_{self.load}"

    def label(self) -> str:
        gap = "+-b/2" if self.gap == "half" else "+-b"
        load = "T_s1 = 150 N m" if self.load == "input" else "T_s2 = 392 N m"
        return f"xi = {self.damping_ratio:.4g}, gap {gap}, {self.phasing.replace('_', '-')} planets, {load}"


BASE = OpenParameters()


def apply(design, b: float, ck: float, ea: float, open_: OpenParameters):
    """The design at the paper's dimensionless (b, C_k, e_a) under one reading of what it leaves
    open. A gap of +-b is a model backlash of 2 b b_d (the model's dead zone is +-backlash/2)."""
    from gearset.assembly import equilibrium_output_torque
    from gearset.presets import with_dimensionless

    backlash = b if open_.gap == "half" else 2.0 * b
    out = with_dimensionless(design, backlash=backlash, stiffness_ratio=ck, te_amplitude=ea)
    out = dataclasses.replace(out, damping_ratio=open_.damping_ratio, mesh_phasing=open_.phasing)
    if open_.load == "output":
        ratio = equilibrium_output_torque(out.network(), out.input_member, out.output_member, 1.0)
        out = dataclasses.replace(out, input_torque=PAPER_OUTPUT_TORQUE / abs(ratio), output_torque=None)
    return out


def scan_grid(xis: tuple[float, ...] = XI_GRID) -> list[OpenParameters]:
    """The fit's grid: every damping ratio x gap x phasing (input load), then the other load
    case at the base reading (its one-at-a-time effect)."""
    grid = [OpenParameters(x, g, p) for g, p, x in itertools.product(GAPS, PHASINGS, xis)]
    return grid + [dataclasses.replace(BASE, load="output")]


def golden_section(
    f: Callable[[float], float], lo: float, hi: float, evaluations: int
) -> tuple[float, float, list[tuple[float, float]]]:
    """Minimise f on [lo, hi] with a fixed number of evaluations; returns (x, f(x), every
    (x, f) tried)."""
    g = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = lo, hi
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    tried = [(c, fc), (d, fd)]
    for _ in range(max(0, evaluations - 2)):
        if fc <= fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
            tried.append((c, fc))
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
            tried.append((d, fd))
    x, fx = min(tried, key=lambda t: t[1])
    return x, fx, tried


def rms(residuals: list[float]) -> float:
    return float(np.sqrt(np.mean(np.square(residuals)))) if residuals else math.nan


__all__ = [
    "BASE",
    "GAPS",
    "LOADS",
    "PHASINGS",
    "XI_GRID",
    "OpenParameters",
    "apply",
    "golden_section",
    "rms",
    "scan_grid",
]
