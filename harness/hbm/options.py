"""Option sets of the solver, validated on construction (clear errors, no silent defaults)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from harness.hbm.fourier import default_samples, n_coefficients

METHODS = ("aft", "df")
CORRECTORS = ("newton", "broyden")
MODES = ("continuation", "sweep")


@dataclass(frozen=True)
class NewtonOptions:
    """method: 'newton' (analytic Jacobian each iteration) or 'broyden' (paper's inverse update).
    tolerance: max-norm of the scaled residual (dimensionless). step_tolerance: relative max-norm
    of the last step. max_iterations: per solve. max_step: step cap relative to 1 + |x|.
    line_search: backtracking halvings allowed per Newton step (0: full steps)."""

    method: str = "newton"
    tolerance: float = 1e-9
    step_tolerance: float = 1e-5
    max_iterations: int = 30
    max_step: float = 2.0
    line_search: int = 8

    def __post_init__(self) -> None:
        if self.method not in CORRECTORS:
            raise ValueError(f"unknown corrector {self.method!r}; choose from {', '.join(CORRECTORS)}")
        if not (self.tolerance > 0 and self.step_tolerance > 0 and self.max_step > 0):
            raise ValueError("Newton tolerances and max_step must be positive")
        if self.max_iterations < 1:
            raise ValueError(f"max_iterations must be >= 1, got {self.max_iterations}")


@dataclass(frozen=True)
class HarmonicOptions:
    """method: 'aft' (multi-harmonic alternating frequency-time) or 'df' (the paper's
    describing-function method, mean + first harmonic). harmonics: H (AFT; DF uses 1).
    samples: N time samples per period for AFT (None: 32 H)."""

    method: str = "aft"
    harmonics: int = 10
    samples: int | None = None

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"unknown method {self.method!r}; choose from {', '.join(METHODS)}")
        if self.harmonics < 1:
            raise ValueError(f"harmonics must be >= 1, got {self.harmonics}")
        if self.method == "df" and self.harmonics != 1:
            raise ValueError("the describing-function method has exactly one harmonic (harmonics = 1)")
        if self.samples is not None and self.samples < n_coefficients(self.harmonics):
            raise ValueError(
                f"samples = {self.samples} < 2H + 1 = {n_coefficients(self.harmonics)} for H = "
                f"{self.harmonics}"
            )

    @property
    def n_samples(self) -> int:
        return default_samples(self.harmonics) if self.samples is None else self.samples


@dataclass(frozen=True)
class ContinuationOptions:
    """Pseudo-arclength continuation in (x, lam), both in the problem's scaled units.

    step: initial arclength step. min_step / max_step: bounds of the adaptive step.
    target_iterations: corrector iterations the step control aims at.
    target_angle: turn of the unit tangent per step the step control aims at (rad); a step
        turning more than 3 x this is retried at half the size. This, not max_step, sets the
        point density: long straight stretches are crossed in a few steps, folds get many.
    max_parameter_step: largest change of lam per step (a flat curve still gets points).
    max_points: stop after this many converged points (status 'max_points').
    max_arclength: stop once the branch is this long in (x, lam) (status 'max_arclength').
    """

    step: float = 0.02
    min_step: float = 1e-6
    max_step: float = 20.0
    target_iterations: int = 4
    target_angle: float = 0.12
    max_parameter_step: float = 0.02
    max_points: int = 5000
    max_arclength: float = math.inf
    newton: NewtonOptions = NewtonOptions(max_iterations=12)

    def __post_init__(self) -> None:
        if not (0 < self.min_step <= self.step <= self.max_step):
            raise ValueError(
                f"need 0 < min_step <= step <= max_step, got {self.min_step}, {self.step}, {self.max_step}"
            )
        if self.target_iterations < 1 or self.max_points < 1:
            raise ValueError("target_iterations and max_points must be >= 1")
        if not self.max_arclength > 0:
            raise ValueError(f"max_arclength must be positive, got {self.max_arclength}")
        if not (0 < self.target_angle < 1.0 and self.max_parameter_step > 0):
            raise ValueError("need 0 < target_angle < 1 rad and max_parameter_step > 0")


def check_range(lam_min: float, lam_max: float, positive: bool = False) -> None:
    """A parameter range must be finite and non-empty (and positive for a frequency)."""
    if not (math.isfinite(lam_min) and math.isfinite(lam_max)) or not lam_min < lam_max:
        raise ValueError(f"empty or invalid parameter range [{lam_min}, {lam_max}]")
    if positive and lam_min <= 0:
        raise ValueError(f"the frequency range must be positive, got Omega_min = {lam_min}")
