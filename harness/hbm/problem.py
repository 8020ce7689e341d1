"""The contract between mechanics and the numerical machinery (Newton, continuation, Hill).

Continuation and stability know nothing of gears: any object with this interface will do (the
tests drive them with a Duffing oscillator defined in the test file).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass(frozen=True, eq=False)
class Linearisation:
    """Residual and analytic Jacobians at (x, lam); all arrays in the problem's scaled units.

    residual: R (n). jacobian: dR/dx (n x n). parameter_derivative: dR/dlam (n).
    """

    residual: np.ndarray
    jacobian: np.ndarray
    parameter_derivative: np.ndarray


@dataclass(frozen=True, eq=False)
class HillMatrices:
    """Coefficients of the Hill quadratic eigenproblem (J + lambda D1 + lambda^2 D2) v = 0.

    jacobian: dR/dx at the solution. damping: D1. mass: D2 (same scaling as jacobian).
    frequency: fundamental angular frequency w of the periodic solution, in 1/(time unit of
        lambda), so multipliers are exp(lambda 2 pi / w).
    n_coordinates: number of physical coordinates (the Floquet exponents kept are 2 n).
    """

    jacobian: np.ndarray
    damping: np.ndarray
    mass: np.ndarray
    frequency: float
    n_coordinates: int


class Problem(Protocol):
    """A parameterised nonlinear system R(x, lam) = 0 with analytic derivatives."""

    @property
    def size(self) -> int: ...

    def linearise(self, x: np.ndarray, lam: float) -> Linearisation: ...

    def residual(self, x: np.ndarray, lam: float) -> np.ndarray: ...


class PeriodicProblem(Problem, Protocol):
    """A harmonic-balance problem that can also give its Hill matrices."""

    def hill_matrices(self, x: np.ndarray, lam: float) -> HillMatrices: ...
