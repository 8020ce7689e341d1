"""The contract between mechanics and the numerical machinery (Newton, continuation, stability).

Continuation and stability know nothing of gears: any object with this interface will do (the
tests drive them with a Duffing oscillator and a closed curve defined in the test files).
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
class Monodromy:
    """State transition matrix of the linearised motion over one period of a periodic solution.

    matrix: (2n x 2n) for n coordinates and their rates. period: the solution's period, in the
    problem's time unit (the Floquet exponents are log(multiplier) / period).
    """

    matrix: np.ndarray
    period: float


class Problem(Protocol):
    """A parameterised nonlinear system R(x, lam) = 0 with analytic derivatives."""

    @property
    def size(self) -> int: ...

    def linearise(self, x: np.ndarray, lam: float) -> Linearisation: ...

    def residual(self, x: np.ndarray, lam: float) -> np.ndarray: ...
