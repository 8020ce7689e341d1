"""Parametric stability of the gear set with every mesh in contact.

With every mesh in contact (on either flank: both have the stiffness k(w t)) the model is the
linear time-periodic system M q'' + C q' + K(w t) q = 0, whose only time dependence is the
mesh-stiffness variation (the TE only forces it). Its Floquet multipliers over one mesh period
say where the stiffness variation pumps energy into a mode (the Ince-Strutt tongues near
w = 2 w_n / j, and the combination tongues near (w_i + w_j) / j).

Why it matters: the piecewise-linear model has no amplitude limit but its gap. Far above the gap
a mesh spends almost all of its time in contact on one flank or the other, where the force is
k(w t)(delta -+ b/2), so a large motion obeys this system. Inside a tongue, a motion that has grown
large enough is no longer detuned by the gap and grows without bound; from rest it may stay
bounded and rattle. The multipliers come from the model's own variational equation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .assembly import GearSystem, assemble
from .network import GearNetwork
from .scales import scales
from .simulate import Simulator, StepPolicy

#: a multiplier this far above 1 counts as growth (the undamped system sits on |mu| = 1 to
#: round-off, so a smaller margin would call neutral motion unstable)
GROWTH_MARGIN = 1e-6


@dataclass(frozen=True)
class ContactStability:
    """Floquet multipliers of the in-contact system at each mesh frequency.

    mesh_frequencies: w, rad/s. largest: the largest |mu| per frequency, over one mesh period.
    A value above 1 + GROWTH_MARGIN is a parametric instability (growth by that factor per mesh
    period, once the motion is large against the gap).
    """

    mesh_frequencies: np.ndarray
    largest: np.ndarray

    @property
    def unstable(self) -> np.ndarray:
        return self.largest > 1.0 + GROWTH_MARGIN

    def unstable_spans(self) -> list[tuple[float, float]]:
        """Runs of neighbouring unstable frequencies as (first, last) pairs, rad/s."""
        spans: list[tuple[float, float]] = []
        start = None
        for i, bad in enumerate(self.unstable):
            if bad and start is None:
                start = i
            if start is not None and (not bad or i == len(self.unstable) - 1):
                end = i if bad else i - 1
                spans.append((float(self.mesh_frequencies[start]), float(self.mesh_frequencies[end])))
                start = None
        return spans


def contact_monodromy(simulator: Simulator, mesh_frequency: float, steps_per_period: int = 0) -> np.ndarray:
    """Monodromy matrix (2 n_e x 2 n_e, elastic [a, a']) of the in-contact system over one mesh
    period 2 pi / w, from the model's variational equation with every mesh in contact.
    ``steps_per_period`` (0: the simulator's step choice, at least 64) sets the RK4 steps."""
    system = simulator.system
    w = float(mesh_frequency)
    if not (math.isfinite(w) and w > 0):
        raise ValueError(f"mesh_frequency must be positive and finite, got {mesh_frequency!r} rad/s")
    period = 2.0 * math.pi / w
    steps = steps_per_period or max(64, math.ceil(period / simulator.max_step(w, StepPolicy())))
    times = np.linspace(0.0, period, steps + 1)
    # any deflection past b/2 puts the element in contact (the other flank has the same slope);
    # the rate only matters for contact damping, which is on for a compressed mesh at rest
    past_flank = system.half_backlash + np.maximum(system.half_backlash, 1e-6)
    deflection = np.tile(past_flank, (steps, 1))
    rate = np.zeros_like(deflection)
    e = system.elastic_basis
    n, ne = e.shape
    start = np.zeros((2 * n, 2 * ne))
    start[:n, :ne] = e
    start[n:, ne:] = e
    end = simulator.propagate_variations(start, times, deflection, rate, w)
    return np.vstack([e.T @ end[:n], e.T @ end[n:]])


def contact_stability(
    system: GearSystem, mesh_frequencies: np.ndarray, steps_per_period: int = 0
) -> ContactStability:
    """The largest Floquet multiplier of the in-contact system at each mesh frequency (rad/s)."""
    simulator = Simulator(system)
    w = np.asarray(mesh_frequencies, dtype=float)
    largest = np.array(
        [np.abs(np.linalg.eigvals(contact_monodromy(simulator, x, steps_per_period))).max() for x in w]
    )
    return ContactStability(w, largest)


def tongues(network: GearNetwork, omegas: np.ndarray) -> list[dict[str, float]]:
    """The unstable spans of the in-contact system on a grid of dimensionless mesh frequencies
    Omega = w / w_d: per span its first and last unstable Omega and the largest |mu| in it."""
    omegas = np.asarray(omegas, dtype=float)
    frequency = scales(network).frequency
    stability = contact_stability(assemble(network), omegas * frequency)
    out = []
    for lo, hi in stability.unstable_spans():
        inside = (stability.mesh_frequencies >= lo) & (stability.mesh_frequencies <= hi)
        out.append(
            {
                "omega_first": lo / frequency,
                "omega_last": hi / frequency,
                "largest_multiplier": float(stability.largest[inside].max()),
            }
        )
    return out


__all__ = ["GROWTH_MARGIN", "ContactStability", "contact_monodromy", "contact_stability", "tongues"]
