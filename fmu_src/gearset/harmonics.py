"""Harmonic series in the mesh phase, shared by stiffness, transmission error and torque.

A harmonic of order h contributes ``amplitude * cos(h * (phi + offset) + phase)``, where phi is
the global mesh phase (rad, 2*pi per tooth) and offset is a mesh's own phase offset.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from .jit import register_jitable
from .trig import sin_cos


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


@register_jitable
def add_harmonic(
    cos: np.ndarray, sin: np.ndarray, order: int, amplitude: float, phase: float, offset: float, scale: float
) -> None:
    """Add scale * amplitude * cos(order (phi + offset) + phase) to the coefficients (c_h, s_h),
    h = 1..H, of sum_h c_h cos(h phi) + s_h sin(h phi) (gearset.trig: the same bits on every
    machine)."""
    sin_a, cos_a = sin_cos(order * offset + phase)
    cos[order - 1] += scale * amplitude * cos_a
    sin[order - 1] -= scale * amplitude * sin_a


def cos_sin_coefficients(
    series: tuple[Harmonic, ...], n_orders: int, offset: float = 0.0, scale: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """Coefficients (c_h, s_h), h = 1..n_orders, with sum_h c_h cos(h phi) + s_h sin(h phi)
    equal to scale * sum amplitude cos(h (phi + offset) + phase)."""
    c = np.zeros(n_orders)
    s = np.zeros(n_orders)
    for harm in series:
        add_harmonic(c, s, harm.order, float(harm.amplitude), float(harm.phase), float(offset), float(scale))
    return c, s


def packed(series: tuple[tuple[Harmonic, ...], ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(orders, amplitudes, phases), one row per series, padded with order 0 (no harmonic): the
    series as compiled code takes them."""
    width = max(1, max((len(s) for s in series), default=0))
    orders = np.zeros((len(series), width), dtype=np.int64)
    amplitudes, phases = np.zeros((len(series), width)), np.zeros((len(series), width))
    for i, s in enumerate(series):
        for j, h in enumerate(s):
            orders[i, j], amplitudes[i, j], phases[i, j] = h.order, h.amplitude, h.phase
    return orders, amplitudes, phases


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
