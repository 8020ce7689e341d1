"""Option sets of the solver, validated on construction (clear errors, no silent defaults)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from harness.hbm.fourier import default_samples, n_coefficients

METHODS = ("aft", "df")
CORRECTORS = ("newton", "broyden")
MODES = ("continuation", "sweep")


def _raise(problems: list[str], context: str) -> None:
    if problems:
        from gearset.errors import ParameterError

        raise ParameterError(problems, context)


@dataclass(frozen=True)
class NewtonOptions:
    """The corrector of one harmonic-balance solve."""

    method: str = "newton"
    """'newton' (analytic Jacobian each iteration) or 'broyden' (the paper's inverse update)."""
    tolerance: float = 1e-9
    """Max-norm of the scaled residual, -."""
    step_tolerance: float = 1e-5
    """Relative max-norm of the last step, -."""
    max_iterations: int = 30
    """Iterations per solve, at most."""
    max_step: float = 2.0
    """Step cap relative to 1 + |x|, -."""
    line_search: int = 8
    """Backtracking halvings allowed per Newton step (0: full steps)."""

    def __post_init__(self) -> None:
        problems = []
        if self.method not in CORRECTORS:
            problems.append(f"corrector = {self.method!r}: choose from {', '.join(CORRECTORS)}")
        for name in ("tolerance", "step_tolerance", "max_step"):
            if not getattr(self, name) > 0:
                problems.append(f"{name} = {getattr(self, name)}: must be positive")
        if self.max_iterations < 1:
            problems.append(f"max_iterations = {self.max_iterations}: must be >= 1")
        _raise(problems, "Newton options")


@dataclass(frozen=True)
class HarmonicOptions:
    """The harmonic-balance discretisation."""

    method: str = "aft"
    """'aft' (multi-harmonic alternating frequency-time) or 'df' (the paper's describing-function
    method, mean + first harmonic)."""
    harmonics: int = 10
    """H harmonics of the mesh frequency (AFT; DF uses 1)."""
    samples: int | None = None
    """N time samples per period for AFT (None: 32 H)."""

    def __post_init__(self) -> None:
        problems = []
        if self.method not in METHODS:
            problems.append(f"method = {self.method!r}: choose from {', '.join(METHODS)}")
        if self.harmonics < 1:
            problems.append(f"harmonics = {self.harmonics}: must be >= 1")
        elif self.method == "df" and self.harmonics != 1:
            problems.append(f"harmonics = {self.harmonics}: the describing-function method has exactly one")
        elif self.samples is not None and self.samples < n_coefficients(self.harmonics):
            problems.append(
                f"samples = {self.samples}: fewer than 2H + 1 = {n_coefficients(self.harmonics)} for H = "
                f"{self.harmonics}"
            )
        _raise(problems, "harmonic-balance options")

    @property
    def n_samples(self) -> int:
        return default_samples(self.harmonics) if self.samples is None else self.samples


@dataclass(frozen=True)
class ContinuationOptions:
    """Pseudo-arclength continuation in (x, lam), both in the problem's scaled units."""

    step: float = 0.02
    """Initial arclength step."""
    min_step: float = 1e-6
    """Smallest adaptive step."""
    max_step: float = 20.0
    """Largest adaptive step."""
    target_iterations: int = 4
    """Corrector iterations the step control aims at."""
    target_angle: float = 0.12
    """Turn of the unit tangent per step the step control aims at, rad; a step turning more
    than 3 x this is retried at half the size. This, not max_step, sets the point density:
    long straight stretches are crossed in a few steps, folds get many."""
    max_parameter_step: float = 0.02
    """Largest change of lam per step (a flat curve still gets points)."""
    max_points: int = 5000
    """Stop after this many converged points (status 'max_points')."""
    max_arclength: float = math.inf
    """Stop once the branch is this long in (x, lam) (status 'max_arclength')."""
    newton: NewtonOptions = NewtonOptions(max_iterations=12)
    """The corrector."""

    def __post_init__(self) -> None:
        problems = []
        if not (0 < self.min_step <= self.step <= self.max_step):
            problems.append(
                f"min_step = {self.min_step}, step = {self.step}, max_step = {self.max_step}: "
                "need 0 < min_step <= step <= max_step"
            )
        for name in ("target_iterations", "max_points"):
            if getattr(self, name) < 1:
                problems.append(f"{name} = {getattr(self, name)}: must be >= 1")
        if not 0 < self.target_angle < 1.0:
            problems.append(f"target_angle = {self.target_angle} rad: must lie in (0, 1)")
        if not self.max_parameter_step > 0:
            problems.append(f"max_parameter_step = {self.max_parameter_step}: must be positive")
        if not self.max_arclength > 0:
            problems.append(f"max_arclength = {self.max_arclength}: must be positive")
        if problems:
            from gearset.errors import ParameterError

            raise ParameterError(problems, "continuation options")


def range_problems(lam_min: float, lam_max: float, positive: bool = False) -> list[str]:
    """A parameter range must be finite and non-empty (and positive for a frequency)."""
    if not (math.isfinite(lam_min) and math.isfinite(lam_max)) or not lam_min < lam_max:
        return [f"parameter range [{lam_min}, {lam_max}]: must be finite with min < max"]
    if positive and lam_min <= 0:
        return [f"Omega_min = {lam_min}: the frequency range must be positive"]
    return []


def check_range(lam_min: float, lam_max: float, positive: bool = False) -> None:
    _raise(range_problems(lam_min, lam_max, positive), "parameter range")
