"""A one-parameter family of gear harmonic balances: R(x, Omega, p) for any scalar design field p.

The design at p is ``dataclasses.replace(design, key=p)``, assembled by the model (``gearset``):
nothing here touches the equations. dR/dp is a central difference in p (the residual is smooth
in the design fields; assembly costs far less than a linearisation of a large set).

Units. x and R are in the scaled units of the problem at the reference value p0 (so an x means
the same physical coefficients at every p, whatever the field changes); Omega is each design's
own dimensionless frequency w / w_d (as the FMU studies use it). The continuation parameter is
p_scaled = (p - p_lo) / (p_hi - p_lo) * span: order one, like Omega.
"""

from __future__ import annotations

import dataclasses
import math
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

import gearset
from harness.hbm.gear_problem import GearHarmonicBalance
from harness.hbm.options import HarmonicOptions
from harness.hbm.problem import Linearisation

#: Relative central-difference step of dR/dp (of the parameter box's width).
PARAMETER_STEP = 1e-6
#: Problems kept per family (Newton revisits the same p; continuation moves on).
CACHE_SIZE = 16


@dataclass(frozen=True)
class ParameterAxis:
    """The design field varied on the map and its box. key: a scalar field of the design
    (what ``--set`` accepts). low / high: the box, in the field's SI unit. span: the scaled
    width the box gets in continuation (the Omega box's width makes the plane square)."""

    key: str
    low: float
    high: float
    span: float = 1.0

    def scaled(self, value: float) -> float:
        return (value - self.low) / (self.high - self.low) * self.span

    def physical(self, scaled: float) -> float:
        return self.low + scaled / self.span * (self.high - self.low)


class DesignFamily:
    """Gear harmonic balances of ``design`` with ``axis.key`` set to p (scaled), period n."""

    def __init__(
        self,
        design: object,
        axis: ParameterAxis,
        options: HarmonicOptions = HarmonicOptions(),
        period: int = 1,
    ) -> None:
        self.design = design
        self.axis = axis
        self.options = options
        self.period = period
        self._cache: OrderedDict[float, GearHarmonicBalance] = OrderedDict()
        self.reference = self.problem(axis.scaled(0.5 * (axis.low + axis.high)))

    def design_at(self, p: float) -> object:
        """The design with the varied field at scaled value p."""
        return dataclasses.replace(self.design, **{self.axis.key: self.axis.physical(p)})

    def problem(self, p: float) -> GearHarmonicBalance:
        p = float(p)
        got = self._cache.get(p)
        if got is None:
            system = gearset.assemble(self.design_at(p).network())
            got = GearHarmonicBalance(system, self.options, self.period)
            self._cache[p] = got
            if len(self._cache) > CACHE_SIZE:
                self._cache.popitem(last=False)
        return got

    @property
    def size(self) -> int:
        return self.reference.size

    def to_local(self, x: np.ndarray, p: float) -> np.ndarray:
        """The reference's scaled unknowns x in the scaled units of the problem at p."""
        return np.asarray(x) * (self.reference.x_scale / self.problem(p).x_scale)

    def from_local(self, x_local: np.ndarray, p: float) -> np.ndarray:
        return np.asarray(x_local) * (self.problem(p).x_scale / self.reference.x_scale)

    def linearise(self, x: np.ndarray, omega: float, p: float) -> Linearisation:
        """R, dR/dx and dR/dOmega at (x, Omega, p), in the reference's scaled units."""
        prob = self.problem(p)
        lin = prob.linearise(self.to_local(x, p), omega)
        r_ratio = prob.r_scale / self.reference.r_scale
        x_ratio = self.reference.x_scale / prob.x_scale
        return Linearisation(
            lin.residual * r_ratio, lin.jacobian * (r_ratio * x_ratio), lin.parameter_derivative * r_ratio
        )

    def residual(self, x: np.ndarray, omega: float, p: float) -> np.ndarray:
        return self.linearise(x, omega, p).residual

    def parameter_step(self) -> float:
        return PARAMETER_STEP * self.axis.span

    def parameter_derivative(self, x: np.ndarray, omega: float, p: float) -> np.ndarray:
        """dR/dp (scaled p) by a central difference."""
        h = self.parameter_step()
        return (self.residual(x, omega, p + h) - self.residual(x, omega, p - h)) / (2.0 * h)

    def deflection(self, x: np.ndarray, omega: float, p: float, phases: np.ndarray) -> np.ndarray:
        """Mesh deflections (phases x n_mesh, m) of x at base phases (rad)."""
        return self.problem(p).deflection_at(self.to_local(x, p), omega, phases)

    def deflection_gradient(self, p: float, mesh: int, phase: float) -> np.ndarray:
        """d delta_mesh(theta) / dx (m per scaled unknown) at a fixed base phase: delta is
        G E a(theta) minus the TE, linear in the coefficients a = x x_scale."""
        prob = self.problem(p)
        from harness.hbm.fourier import synthesis_at

        row = synthesis_at(prob.harmonics, np.array([phase]))[0]
        return np.kron(prob.ge[mesh], row) * self.reference.x_scale

    def length(self) -> float:
        """b_d of the reference design, m (the unit of the grazing margin)."""
        return self.reference.scales.length

    def with_period(self, period: int) -> DesignFamily:
        return DesignFamily(self.design, self.axis, self.options, period)


def box_span(omega_low: float, omega_high: float) -> float:
    """The scaled width of the parameter box that makes the (Omega, p) box square."""
    width = omega_high - omega_low
    return width if math.isfinite(width) and width > 0 else 1.0
