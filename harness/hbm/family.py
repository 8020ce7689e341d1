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
import functools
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
#: Grid (box widths) on which Jacobian p-columns are differenced (see ``derivative_base``).
DERIVATIVE_GRID = 1e-3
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
        self._affine = _affine_systems(self, axis.span)
        self.reference = self.problem(axis.scaled(0.5 * (axis.low + axis.high)))

    def design_at(self, p: float) -> object:
        """The design with the varied field at scaled value p."""
        return dataclasses.replace(self.design, **{self.axis.key: self.axis.physical(p)})

    def problem(self, p: float) -> GearHarmonicBalance:
        p = float(p)
        got = self._cache.get(p)
        if got is None:
            system = self._affine(p) if self._affine else gearset.assemble(self.design_at(p).network())
            got = GearHarmonicBalance(system, self.options, self.period)
            self._cache[p] = got
            if len(self._cache) > CACHE_SIZE:
                self._cache.popitem(last=False)
        return got

    @property
    def size(self) -> int:
        return self.reference.size

    def to_local(self, x: np.ndarray, p: float) -> np.ndarray:  # p inside the box
        """The reference's scaled unknowns x in the scaled units of the problem at p."""
        return np.asarray(x) * (self.reference.x_scale / self.problem(p).x_scale)

    def from_local(self, x_local: np.ndarray, p: float) -> np.ndarray:
        return np.asarray(x_local) * (self.problem(p).x_scale / self.reference.x_scale)

    def _outside(self, p: float) -> tuple[float, float] | None:
        """(edge, p - edge) for p beyond the box, else None. Beyond it the family is continued
        linearly from the edge (a continuation step may overshoot the box before it is closed
        at the edge, and the design may be invalid there, e.g. a negative amplitude)."""
        edge = min(max(p, 0.0), self.axis.span)
        return None if edge == p else (edge, p - edge)

    def linearise(self, x: np.ndarray, omega: float, p: float) -> Linearisation:
        """R, dR/dx and dR/dOmega at (x, Omega, p), in the reference's scaled units."""
        outside = self._outside(p)
        if outside is None:
            return self._linearise(x, omega, p)
        edge, dp = outside
        h = self.parameter_step() * (1.0 if edge == 0.0 else -1.0)  # inward
        at, near = self._linearise(x, omega, edge), self._linearise(x, omega, edge + h)
        f = dp / h
        return Linearisation(
            *(
                a + f * (b - a)
                for a, b in zip(
                    (at.residual, at.jacobian, at.parameter_derivative),
                    (near.residual, near.jacobian, near.parameter_derivative),
                )
            )
        )

    def _linearise(self, x: np.ndarray, omega: float, p: float) -> Linearisation:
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

    def derivative_base(self, p: float) -> tuple[float, float]:
        """(p_q, h): where and with which step a Jacobian's p-column is differenced. p_q is p
        on a grid of DERIVATIVE_GRID box widths: a corrector's iterates then share two cached
        problems instead of assembling two per iterate (the column only steers Newton and the
        tangent, an offset of 1e-3 box widths changes neither noticeably)."""
        grid = DERIVATIVE_GRID * self.axis.span
        p_q = min(max(round(p / grid) * grid, 0.0), self.axis.span)
        h = self.parameter_step()
        return p_q, (h if p_q + h <= self.axis.span else -h)

    def parameter_derivative(self, x: np.ndarray, omega: float, p: float) -> np.ndarray:
        """dR/dp (scaled p) by a forward difference at ``derivative_base(p)``."""
        p_q, h = self.derivative_base(p)
        return (self.residual(x, omega, p_q + h) - self.residual(x, omega, p_q)) / h

    def deflection(self, x: np.ndarray, omega: float, p: float, phases: np.ndarray) -> np.ndarray:
        """Mesh deflections (phases x n_mesh, m) of x at base phases (rad); continued linearly
        beyond the box as ``linearise`` is."""
        outside = self._outside(p)
        if outside is None:
            return self.problem(p).deflection_at(self.to_local(x, p), omega, phases)
        edge, dp = outside
        h = self.parameter_step() * (1.0 if edge == 0.0 else -1.0)
        at = self.deflection(x, omega, edge, phases)
        return at + dp / h * (self.deflection(x, omega, edge + h, phases) - at)

    def half_backlash(self, p: float) -> np.ndarray:
        """b/2 per mesh (m) at p, continued linearly beyond the box."""
        outside = self._outside(p)
        if outside is None:
            return self.problem(p).system.half_backlash
        edge, dp = outside
        h = self.parameter_step() * (1.0 if edge == 0.0 else -1.0)
        at = self.problem(edge).system.half_backlash
        return at + dp / h * (self.problem(edge + h).system.half_backlash - at)

    def deflection_gradient(self, p: float, mesh: int, phase: float) -> np.ndarray:
        """d delta_mesh(theta) / dx (m per scaled unknown) at a fixed base phase: delta is
        G E a(theta) minus the TE, linear in the coefficients a = x x_scale."""
        prob = self.problem(min(max(p, 0.0), self.axis.span))
        from harness.hbm.fourier import synthesis_at

        row = synthesis_at(prob.harmonics, np.array([phase]))[0]
        return np.kron(prob.ge[mesh], row) * self.reference.x_scale

    def length(self) -> float:
        """b_d of the reference design, m (the unit of the grazing margin)."""
        return self.reference.scales.length

    def with_period(self, period: int) -> DesignFamily:
        return DesignFamily(self.design, self.axis, self.options, period)


#: Interior nodes (fractions of the box) at which affinity in p is checked, and its tolerance
#: relative to each field's largest magnitude.
AFFINE_NODES = (0.3, 0.7)
AFFINE_TOLERANCE = 1e-12
#: cached bases of an assembled system and the fields they derive from: an affine family whose
#: p changes none of those fields shares them (each costs a correctly rounded decomposition)
DERIVED_FIELDS = {
    "mass_inverse": ("mass",),
    "rigid_modes": ("mesh_matrix", "support_stiffness"),
    "kinematic_modes": ("mesh_matrix",),
    "elastic_basis": ("mesh_matrix", "support_stiffness", "mass"),
}


def _affine_systems(family: DesignFamily, span: float):
    """If every array of the assembled system is affine in p (checked at the box ends and two
    interior nodes, as for a TE amplitude, backlash, damping ratio or torque), a function that
    builds the system at any p from the ends exactly, without validating and assembling the
    network again (most of the cost of a problem); else None. Fields such as a stiffness that
    move w_d or enter under a root are not affine and are assembled per p."""
    nodes = (0.0, *(f * span for f in AFFINE_NODES), span)
    systems = [gearset.assemble(family.design_at(p).network()) for p in nodes]
    first, last = systems[0], systems[-1]
    if len({gearset.scales(s.network) for s in systems}) != 1:
        return None
    changing = {}
    for f in dataclasses.fields(first):
        a, b = getattr(first, f.name), getattr(last, f.name)
        if not isinstance(a, np.ndarray):
            if f.name != "network" and a != b:
                return None
            continue
        if a.shape != b.shape:
            return None
        tol = AFFINE_TOLERANCE * max(
            float(np.abs(a).max(initial=0.0)), float(np.abs(b).max(initial=0.0)), 1e-300
        )
        for p, s in zip(nodes[1:-1], systems[1:-1]):
            if not np.allclose(getattr(s, f.name), a + p / span * (b - a), rtol=0.0, atol=tol):
                return None
        if not np.array_equal(a, b):
            changing[f.name] = (a, b - a)

    kept = {
        name: getattr(first, name)
        for name, inputs in DERIVED_FIELDS.items()
        if isinstance(getattr(type(first), name, None), functools.cached_property)
        and not set(inputs) & changing.keys()
    }

    def system_at(p: float) -> gearset.GearSystem:
        system = dataclasses.replace(first, **{k: a + p / span * d for k, (a, d) in changing.items()})
        system.__dict__.update(kept)  # cached bases whose inputs p leaves alone: the same arrays
        return system

    return system_at


def box_span(omega_low: float, omega_high: float) -> float:
    """The scaled width of the parameter box that makes the (Omega, p) box square."""
    width = omega_high - omega_low
    return width if math.isfinite(width) and width > 0 else 1.0
