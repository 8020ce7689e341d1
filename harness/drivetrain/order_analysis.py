"""Order analysis of a run-up: short-time spectra against speed (waterfall / Campbell diagram),
order tracks, and an angle-domain order spectrum.

A run-up is a signal x(t) recorded while a reference shaft turns at w(t) (rad/s) through angle
theta(t). Order k is the component at k w(t), i.e. k cycles per revolution. Two views:
- ``waterfall``: Hann-windowed blocks, one amplitude spectrum (Hz) per block, with the block's
  mean speed: resonances are horizontal lines, orders are rays from the origin.
- ``order_spectrum``: x resampled at equal steps of theta, so every order is a sharp line at its
  order whatever the speed does (computed order tracking).
Amplitudes are of the cosine: a block of A cos(2 pi f t) gives A at f.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class Waterfall:
    """times: block centres, s. speeds: mean reference speed per block, rad/s.
    frequencies: Hz. amplitude: (blocks x frequencies), signal units."""

    times: np.ndarray
    speeds: np.ndarray
    frequencies: np.ndarray
    amplitude: np.ndarray


def waterfall(time: np.ndarray, signal: np.ndarray, speed: np.ndarray, block: float, hop: float) -> Waterfall:
    """Short-time amplitude spectra of ``signal`` (uniformly sampled) in blocks of ``block`` s
    every ``hop`` s; the block mean is removed so the static load does not leak into low bins."""
    dt = float(time[1] - time[0])
    n, step = int(round(block / dt)), max(1, int(round(hop / dt)))
    window = np.hanning(n)
    starts = np.arange(0, len(signal) - n + 1, step)
    amp = np.empty((len(starts), n // 2 + 1))
    for i, s in enumerate(starts):
        x = signal[s : s + n]
        amp[i] = 2.0 * np.abs(np.fft.rfft((x - x.mean()) * window)) / window.sum()
    centres = time[starts] + 0.5 * (n - 1) * dt
    speeds = np.array([speed[s : s + n].mean() for s in starts])
    return Waterfall(centres, speeds, np.fft.rfftfreq(n, dt), amp)


def order_track(wf: Waterfall, order: float, half_width_bins: float = 1.5) -> np.ndarray:
    """Amplitude of ``order`` per block: the largest bin within ``half_width_bins`` of k w / 2 pi
    (the order smears over a bin or so while the speed changes within a block)."""
    df = wf.frequencies[1] - wf.frequencies[0]
    out = np.zeros(len(wf.speeds))
    for i, w in enumerate(wf.speeds):
        f = abs(order * w) / (2 * np.pi)
        lo, hi = int(np.floor(f / df - half_width_bins)), int(np.ceil(f / df + half_width_bins))
        lo, hi = max(lo, 1), min(hi, len(wf.frequencies) - 1)
        out[i] = wf.amplitude[i, lo : hi + 1].max() if hi >= lo else 0.0
    return out


def order_spectrum(
    angle: np.ndarray, signal: np.ndarray, samples_per_rev: int = 256
) -> tuple[np.ndarray, np.ndarray]:
    """(orders, amplitude): the spectrum of ``signal`` resampled at equal angle steps of the
    reference shaft (``angle`` in rad, monotonic). Resolution: 1 / revolutions."""
    theta = np.abs(angle - angle[0])
    revs = theta[-1] / (2 * np.pi)
    n = int(np.floor(revs)) * samples_per_rev
    grid = np.arange(n) * (2 * np.pi / samples_per_rev)
    x = np.interp(grid, theta, signal)
    window = np.hanning(n)
    amp = 2.0 * np.abs(np.fft.rfft((x - x.mean()) * window)) / window.sum()
    return np.fft.rfftfreq(n, 1.0 / samples_per_rev), amp


def find_orders(
    orders: np.ndarray, amplitude: np.ndarray, count: int, min_separation: float = 0.5
) -> np.ndarray:
    """The ``count`` strongest peaks of an order spectrum, at least ``min_separation`` apart,
    ascending, with the peak position refined by a parabola through the top three bins."""
    found: list[float] = []
    for i in np.argsort(amplitude)[::-1]:
        if i == 0 or i == len(amplitude) - 1:
            continue
        if amplitude[i] < amplitude[i - 1] or amplitude[i] < amplitude[i + 1]:
            continue
        a, b, c = np.log(amplitude[i - 1 : i + 2] + 1e-300)
        shift = 0.5 * (a - c) / (a - 2 * b + c) if (a - 2 * b + c) != 0 else 0.0
        k = orders[i] + shift * (orders[1] - orders[0])
        if all(abs(k - f) >= min_separation for f in found):
            found.append(float(k))
        if len(found) == count:
            break
    return np.sort(np.array(found))


def plot_campbell(
    path: str | Path,
    panels: list[tuple[str, Waterfall]],
    orders: dict[str, float],
    natural_frequencies: np.ndarray,
    f_max: float,
) -> Path:
    """Waterfall panels (speed in rpm vs frequency in Hz, amplitude in dB) with the order rays,
    the natural frequencies (dashed) and their crossings (circles)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(panels), figsize=(7 * len(panels), 5.5), squeeze=False)
    for ax, (title, wf) in zip(axes[0], panels):
        keep = wf.frequencies <= f_max
        rpm = np.abs(wf.speeds) * 60 / (2 * np.pi)
        db = 20 * np.log10(np.maximum(wf.amplitude[:, keep], 1e-12))
        top = db.max()
        mesh = ax.pcolormesh(
            rpm, wf.frequencies[keep], db.T, shading="nearest", cmap="viridis", vmin=top - 80, vmax=top
        )
        fig.colorbar(mesh, ax=ax, label="amplitude, dB re 1 (signal units)")
        speed_max = rpm.max()
        for fn in natural_frequencies:
            if fn / (2 * np.pi) <= f_max:
                ax.axhline(fn / (2 * np.pi), color="w", ls="--", lw=0.8)
        for (label, k), colour in zip(orders.items(), ("r", "orange", "c", "m", "y")):
            ax.plot(
                [0, speed_max],
                [0, k * speed_max / 60],
                color=colour,
                lw=1.0,
                label=f"{label} (order {k:.4g})",
            )
            for fn in natural_frequencies:
                rpm_cross = fn / k * 60 / (2 * np.pi)
                if rpm_cross <= speed_max and fn / (2 * np.pi) <= f_max:
                    ax.plot(rpm_cross, fn / (2 * np.pi), "o", mfc="none", mec=colour, ms=9)
        ax.set(
            xlabel="input speed, rpm",
            ylabel="frequency, Hz",
            title=title,
            ylim=(0, f_max),
            xlim=(0, speed_max),
        )
        ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
