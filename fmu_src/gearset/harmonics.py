"""Harmonic series in the mesh phase, shared by stiffness, transmission error and torque.

A harmonic of order h contributes ``amplitude * cos(h * (phi + offset) + phase)``, where phi is
the global mesh phase (rad, 2*pi per tooth) and offset is a mesh's own phase offset.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Harmonic:
    """One harmonic of the mesh phase.

    order: harmonic number h >= 1 (1 = mesh frequency).
    amplitude: amplitude in the unit of the series it belongs to (ratio, m, or N m).
    phase: phase angle in rad; the term is amplitude * cos(h*phi + phase).
    """

    order: int
    amplitude: float
    phase: float = 0.0


def max_order(series: tuple[tuple[Harmonic, ...], ...]) -> int:
    """Highest harmonic order appearing in any of the series (0 if none)."""
    return max((h.order for s in series for h in s), default=0)


def cos_sin_coefficients(
    series: tuple[Harmonic, ...], n_orders: int, offset: float = 0.0, scale: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients (c_h, s_h), h = 1..n_orders, with sum_h c_h cos(h phi) + s_h sin(h phi)
    equal to scale * sum amplitude cos(h (phi + offset) + phase)."""
    c = np.zeros(n_orders)
    s = np.zeros(n_orders)
    for harm in series:
        angle = harm.order * offset + harm.phase
        c[harm.order - 1] += scale * harm.amplitude * math.cos(angle)  # libm: no CPU dispatch
        s[harm.order - 1] -= scale * harm.amplitude * math.sin(angle)
    return c, s


def series_values(cos: np.ndarray, sin: np.ndarray, phi) -> np.ndarray:
    """sum over h = 1..H of cos[..., h-1] cos(h phi) + sin[..., h-1] sin(h phi), at the phase(s)
    phi (rad): coefficient rows (e.g. one per mesh) against phases (a scalar or an array)."""
    h = np.arange(1, np.shape(cos)[-1] + 1)
    angles = np.multiply.outer(h, np.asarray(phi, dtype=float))
    return np.tensordot(cos, np.cos(angles), axes=1) + np.tensordot(sin, np.sin(angles), axes=1)


@functools.lru_cache(maxsize=256)
def series_minimum(series: tuple[Harmonic, ...], samples: int = 4096) -> float:
    """Minimum over one period of 1 + sum of the series (used to check k(t) > 0); remembered,
    since every assembly of a model validates the same series again."""
    if not series:
        return 1.0
    c, s = cos_sin_coefficients(series, max_order((series,)))
    phi = np.linspace(0.0, 2.0 * np.pi, samples, endpoint=False)
    return float((1.0 + series_values(c, s, phi)).min())
