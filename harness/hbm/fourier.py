"""Truncated Fourier series in the phase theta = w t and their time samples.

Harmonic layout (used everywhere in harness.hbm): for one coordinate the coefficient vector is

    c = [a0, a1, b1, a2, b2, ..., aH, bH]        (length 2H + 1)
    x(theta) = a0 + sum_h a_h cos(h theta) + b_h sin(h theta)

and a vector of n coordinates is stored coordinate-major: x = [c_0, c_1, ..., c_{n-1}], i.e.
``x.reshape(n, 2H + 1)`` gives one row per coordinate.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

#: Default samples per harmonic in AFT: the dead zone has a kink, so its Fourier coefficients
#: converge slowly with the sample count (N >= 32 H; the kink correction of the AFT rule
#: makes the fold set independent of N well below that).
SAMPLES_PER_HARMONIC = 32


def n_coefficients(harmonics: int) -> int:
    return 2 * harmonics + 1


@dataclass(frozen=True, eq=False)
class FourierBasis:
    """Sampling of H harmonics at N equally spaced phases theta_s = 2 pi s / N (rad).

    harmonics: H >= 0. samples: N >= 2H + 1 (otherwise the analysis is not the inverse of
    the synthesis on the truncated space).
    """

    harmonics: int
    samples: int

    def __post_init__(self) -> None:
        if self.harmonics < 0:
            raise ValueError(f"harmonics must be >= 0, got {self.harmonics}")
        if self.samples < n_coefficients(self.harmonics):
            raise ValueError(
                f"samples = {self.samples} < 2H + 1 = {n_coefficients(self.harmonics)}: the time "
                "grid cannot resolve the harmonics"
            )

    @property
    def size(self) -> int:
        """Coefficients per coordinate, 2H + 1."""
        return n_coefficients(self.harmonics)

    @cached_property
    def phases(self) -> np.ndarray:
        """theta_s, rad (N)."""
        return 2.0 * np.pi * np.arange(self.samples) / self.samples

    @cached_property
    def synthesis(self) -> np.ndarray:
        """Gamma (N x (2H+1)): samples = Gamma @ c."""
        return synthesis_at(self.harmonics, self.phases)

    @cached_property
    def analysis(self) -> np.ndarray:
        """P ((2H+1) x N) with P @ Gamma = I: the discrete Fourier projection."""
        p = self.synthesis.T * (2.0 / self.samples)
        p[0] *= 0.5
        return p

    @cached_property
    def derivative(self) -> np.ndarray:
        """D ((2H+1) x (2H+1)): coefficients of dx/dtheta = D @ c."""
        return derivative_matrix(self.harmonics)

    def to_time(self, coefficients: np.ndarray) -> np.ndarray:
        """Samples (N x n) of coefficient rows (n x (2H+1))."""
        return self.synthesis @ np.atleast_2d(coefficients).T

    def to_frequency(self, samples: np.ndarray) -> np.ndarray:
        """Coefficient rows (n x (2H+1)) of samples (N x n)."""
        return (self.analysis @ samples).T

    def harmonic_index(self, h: int) -> tuple[int, int]:
        """Positions of (a_h, b_h) in a coordinate's coefficient vector (h >= 1)."""
        return 2 * h - 1, 2 * h


def synthesis_at(harmonics: int, phases: np.ndarray) -> np.ndarray:
    """Rows [1, cos theta, sin theta, ..., cos H theta, sin H theta] at arbitrary phases (rad)."""
    theta = np.asarray(phases, dtype=float)
    g = np.empty((theta.size, n_coefficients(harmonics)))
    g[:, 0] = 1.0
    for h in range(1, harmonics + 1):
        g[:, 2 * h - 1] = np.cos(h * theta)
        g[:, 2 * h] = np.sin(h * theta)
    return g


def derivative_matrix(harmonics: int) -> np.ndarray:
    """D ((2H+1) x (2H+1)): coefficients of dx/dtheta = D @ c."""
    d = np.zeros((n_coefficients(harmonics),) * 2)
    for h in range(1, harmonics + 1):
        d[2 * h - 1, 2 * h] = h  # a_h' = h b_h
        d[2 * h, 2 * h - 1] = -h  # b_h' = -h a_h
    return d


def coefficient_labels(harmonics: int) -> list[str]:
    """['a0', 'a1', 'b1', ..., 'aH', 'bH']."""
    out = ["a0"]
    for h in range(1, harmonics + 1):
        out += [f"a{h}", f"b{h}"]
    return out


def resize(coefficients: np.ndarray, harmonics: int) -> np.ndarray:
    """Coefficient rows (n x (2H_old+1)) truncated or zero-padded to ``harmonics``."""
    c = np.atleast_2d(coefficients)
    out = np.zeros((c.shape[0], n_coefficients(harmonics)))
    k = min(c.shape[1], out.shape[1])
    out[:, :k] = c[:, :k]
    return out


def default_samples(harmonics: int) -> int:
    return max(SAMPLES_PER_HARMONIC * max(harmonics, 1), n_coefficients(harmonics))
