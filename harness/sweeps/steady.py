"""Steady-state detection and whole-period statistics of sampled mesh signals.

Signals are sampled at an integer number of samples per mesh period, so period k is exactly
the block ``x[k*spp:(k+1)*spp]`` and comparing blocks compares the same mesh phases. A motion is
period-n when the last blocks of n periods repeat; a transient that still decays is told apart
from aperiodic (chaotic or quasi-periodic) motion by the trend of the block differences. Points
that never settle are labelled as such and never reported as steady.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from harness.sweeps.postprocess import impact_regime

PERIOD_PREFIX = "period-"
NOT_SETTLED = "not_settled"  # block differences still shrink: a transient cut off by max_periods
APERIODIC = "aperiodic"  # no repeat up to max_order periods and no decaying trend

#: Clip of the estimated per-block decay ratio: the extrapolated distance to the limit cycle is
#: at most 1 / (1 - RATIO_CAP) times the last block difference.
RATIO_CAP = 0.99


@dataclass(frozen=True)
class SteadyOptions:
    """How a point is settled."""

    samples_per_period: int = 32
    """Samples per mesh period (an integer, so blocks line up with the phase)."""
    tolerance: float = 1e-3
    """Accepted distance from the repeating motion, in the signal's units (for the
    dimensionless deflection delta_bar that is b_d; 1e-3 b_d = 50 nm for the reference set)."""
    rel_tolerance: float = 1e-4
    """Added tolerance relative to the peak-to-peak value of the last period, -."""
    min_periods: int = 20
    """Mesh periods always integrated before testing (the transient starts decaying)."""
    max_periods: int = 200
    """Mesh periods after which a point that has not repeated is given up on."""
    max_order: int = 8
    """Largest n tried for period-n motion."""
    confirm: int = 2
    """Consecutive n-period block pairs that must agree (guards against near-misses)."""
    keep_periods: int = 8
    """Whole periods the statistics are taken over (rounded up to a multiple of n)."""
    check_every: int = 2
    """Periods between detector calls while stepping (detection costs about as much as
    stepping a period when it runs every period)."""

    def __post_init__(self) -> None:
        problems = []
        if self.samples_per_period < 4:
            problems.append(f"samples_per_period = {self.samples_per_period}: must be >= 4")
        if not self.tolerance > 0:
            problems.append(f"tolerance = {self.tolerance}: must be positive")
        if not self.rel_tolerance >= 0:
            problems.append(f"rel_tolerance = {self.rel_tolerance}: must be >= 0")
        for name in ("max_order", "confirm", "keep_periods", "check_every"):
            if getattr(self, name) < 1:
                problems.append(f"{name} = {getattr(self, name)}: must be >= 1")
        if not 1 <= self.min_periods <= self.max_periods:
            problems.append(
                f"min_periods = {self.min_periods}, max_periods = {self.max_periods}: "
                "need 1 <= min_periods <= max_periods"
            )
        if problems:
            from gearset.errors import ParameterError

            raise ParameterError(problems, "steady-state options")

    @property
    def history_periods(self) -> int:
        """Periods the detector looks back over (the largest order, confirmed, plus the trend)."""
        return max(self.max_order * (self.confirm + 2), self.keep_periods * self.max_order)


@dataclass(frozen=True)
class Verdict:
    """label: 'period-n', 'not_settled' or 'aperiodic'. order: n (0 unless periodic).
    settled: True only for period-n. residual: estimated distance from the repeating motion
    (signal units) for the best order tried. ratio: estimated decay ratio of period-1 block
    differences per period (< 1: still converging). periods: periods examined."""

    label: str
    order: int
    settled: bool
    residual: float
    ratio: float
    periods: int


def period_label(order: int) -> str:
    return f"{PERIOD_PREFIX}{order}"


def _block_differences(x: np.ndarray, spp: int, order: int, count: int) -> np.ndarray:
    """max |x(t) - x(t - order T)| over each of the last ``count`` blocks of ``order`` periods,
    oldest first. x: (samples,) or (samples, channels)."""
    width = order * spp
    out = np.empty(count)
    n = x.shape[0]
    for j in range(count):
        end = n - (count - 1 - j) * width
        a, b = x[end - width : end], x[end - 2 * width : end - width]
        out[j] = float(np.max(np.abs(a - b)))
    return out


def _extrapolated(diffs: np.ndarray) -> tuple[float, float]:
    """(distance to the limit, ratio) of a geometrically shrinking sequence of block differences
    d_j: the remaining offset of a decay with ratio r is d / (1 - r), so a slow decay with small
    steps is still far from its limit. The worse of the last two ratios is used."""
    ratios = [diffs[i] / diffs[i - 1] for i in range(max(1, len(diffs) - 2), len(diffs)) if diffs[i - 1] > 0]
    ratio = float(max(ratios)) if ratios else 0.0
    return float(diffs[-1]) / (1.0 - min(ratio, RATIO_CAP)), ratio


def detect(x: np.ndarray, options: SteadyOptions, scale: float | None = None) -> Verdict:
    """Classify the end of a record ``x`` (samples [x channels]) sampled at
    ``options.samples_per_period``; its length must be a whole number of periods. ``scale``:
    the signal's range the relative tolerance applies to (default: the peak-to-peak value of
    the last period's samples)."""
    spp = options.samples_per_period
    x = np.asarray(x, dtype=float)
    if x.shape[0] % spp:
        raise ValueError(f"{x.shape[0]} samples is not a whole number of {spp}-sample periods")
    periods = x.shape[0] // spp
    if not np.all(np.isfinite(x)):
        return Verdict(APERIODIC, 0, False, math.inf, math.nan, periods)
    if scale is None:
        scale = float(np.ptp(x[-spp:], axis=0).max()) if periods else 0.0
    tol = options.tolerance + options.rel_tolerance * scale
    best = (math.inf, 1)
    for order in range(1, options.max_order + 1):
        count = options.confirm + 1  # one extra pair for the decay ratio
        if periods < order * (count + 1):
            break
        diffs = _block_differences(x, spp, order, count)
        residual, _ = _extrapolated(diffs)
        if residual < best[0]:
            best = (residual, order)
        if np.all(diffs[1:] <= tol) and residual <= tol and _proper(x, spp, order, options.confirm, tol):
            return Verdict(period_label(order), order, True, residual, _trend(x, spp, order)[0], periods)
    ratio, falling = _trend(x, spp, best[1])
    # a transient's block differences shrink nearly every block; chaos goes up as often as down
    decaying = ratio < 1.0 and falling >= TREND_FALLING
    return Verdict(NOT_SETTLED if decaying else APERIODIC, 0, False, best[0], ratio, periods)


#: A period-n answer (n > 1) needs every divisor's block differences above this many
#: tolerances: a beating transient can pass a longer block test by chance before it settles.
SUBHARMONIC_MARGIN = 10.0


def _proper(x: np.ndarray, spp: int, order: int, confirm: int, tol: float) -> bool:
    """True when no proper divisor m of ``order`` nearly repeats (so n is the least period)."""
    for m in range(1, order):
        if order % m == 0:
            d = _block_differences(x, spp, m, confirm * order // m)
            if d.min() <= SUBHARMONIC_MARGIN * tol:
                return False
    return True


#: Smallest fraction of consecutive block differences that must shrink for a record that has
#: not repeated to count as a decaying transient (not_settled) rather than aperiodic motion.
TREND_FALLING = 0.8


def _trend(x: np.ndarray, spp: int, order: int, span: int = 10) -> tuple[float, float]:
    """(decay ratio per period, fraction of shrinking steps) of the ``order``-period block
    differences over up to ``span`` blocks: a decaying transient gives ratio < 1 and nearly
    every step shrinking; chaos scatters around ratio 1 with about half the steps shrinking."""
    periods = x.shape[0] // spp
    count = min(span, periods // order - 1)
    if count < 3:
        return math.nan, 0.0
    # math.log and a closed-form fit, not numpy's SIMD log and LAPACK's least squares: the
    # verdict must not turn on the CPU's vector width or BLAS kernels
    d = [math.log(max(float(v), 1e-300)) for v in _block_differences(x, spp, order, count)]
    k = [i * order for i in range(count)]
    k_mean, d_mean = math.fsum(k) / count, math.fsum(d) / count
    slope = math.fsum((a - k_mean) * (b - d_mean) for a, b in zip(k, d)) / math.fsum(
        (a - k_mean) ** 2 for a in k
    )
    return float(math.exp(slope)), sum(b < a for a, b in zip(d, d[1:])) / (count - 1)


@dataclass(frozen=True)
class PeriodStats:
    """Statistics of one channel over whole periods (signal units; harmonics are amplitudes of
    the mesh-frequency harmonics 1..H, i.e. |X_h| with x ~ mean + sum |X_h| cos(h w t + p_h)).
    regime: impact regime from min/max against +-half_backlash (same units)."""

    mean: float
    minimum: float
    maximum: float
    amplitude: float
    rms: float
    rms_ac: float
    harmonics: tuple[float, ...]
    regime: str

    @classmethod
    def of(
        cls,
        mean: float,
        minimum: float,
        maximum: float,
        rms: float,
        harmonics: tuple[float, ...],
        half_backlash: float,
        rms_ac: float | None = None,
    ) -> PeriodStats:
        """From the mean, extremes, rms and harmonics: the amplitude is half the peak-to-peak,
        the AC rms (unless given) follows from rms^2 = mean^2 + rms_ac^2, the regime from the
        extremes."""
        regime = impact_regime(minimum, maximum, half_backlash) if math.isfinite(half_backlash) else ""
        if rms_ac is None:
            rms_ac = math.sqrt(max(rms * rms - mean * mean, 0.0))
        return cls(mean, minimum, maximum, 0.5 * (maximum - minimum), rms, rms_ac, harmonics, regime)


def window(x: np.ndarray, spp: int, order: int, keep_periods: int) -> np.ndarray:
    """The last whole periods of ``x``: keep_periods rounded up to a multiple of ``order`` (so a
    period-n motion is covered by complete n-period cycles), at most the whole record."""
    order = max(order, 1)
    periods = x.shape[0] // spp
    keep = min(order * math.ceil(keep_periods / order), periods)
    keep -= keep % order if keep >= order else 0
    return x[x.shape[0] - keep * spp :]


def period_stats(x: np.ndarray, spp: int, harmonics: int = 4, half_backlash: float = math.nan) -> PeriodStats:
    """Statistics of a 1-D record of whole periods sampled at ``spp`` per period."""
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size == 0 or x.size % spp:
        raise ValueError("need a non-empty 1-D record of whole periods")
    periods = x.size // spp
    lo, hi, mean = float(x.min()), float(x.max()), float(x.mean())
    spectrum = np.fft.rfft(x) / x.size
    # harmonic h of the mesh frequency sits in bin h * periods (whole periods: no leakage)
    amps = tuple(
        float(2 * abs(spectrum[h * periods])) if h * periods < spectrum.size else math.nan
        for h in range(1, harmonics + 1)
    )
    rms, rms_ac = float(np.sqrt(np.mean(x**2))), float(np.std(x))  # std: no cancellation
    return PeriodStats.of(mean, lo, hi, rms, amps, half_backlash, rms_ac)


def detect_cycles(features: np.ndarray, options: SteadyOptions) -> Verdict:
    """Classify the end of a record of per-period features (periods x features x channels) with
    the block test of ``detect``: a period-n motion repeats every feature of every period after
    n periods. Features 1 and 2 must be each period's minimum and maximum: the relative
    tolerance applies to the last period's range max - min, as for samples."""
    f = np.asarray(features, dtype=float)
    periods, per, channels = f.shape
    opts = dataclasses.replace(options, samples_per_period=per)
    scale = float(np.max(f[-1, 2] - f[-1, 1])) if periods else 0.0
    return detect(f.reshape(periods * per, channels), opts, scale)


def cycle_stats(
    mean: np.ndarray,
    minimum: np.ndarray,
    maximum: np.ndarray,
    rms: np.ndarray,
    cos: np.ndarray,
    sin: np.ndarray,
    half_backlash: float = math.nan,
) -> PeriodStats:
    """Statistics over whole periods from each period's statistics (arrays over periods; cos and
    sin: periods x harmonics, x ~ mean + a_h cos(h phi) + b_h sin(h phi)), as ``period_stats``
    gives them from samples: extremes of the extremes, means of the means and mean squares, and
    harmonic amplitudes of the mean complex coefficient (the whole-window DFT bin)."""
    lo, hi, m = float(np.min(minimum)), float(np.max(maximum)), float(np.mean(mean))
    with np.errstate(over="ignore"):  # a motion growing without bound: its mean square is inf
        square = float(np.mean(np.asarray(rms) ** 2))
    # math.hypot: numpy's complex absolute is CPU-dispatched (AVX2 and baseline differ)
    mean_cos, mean_sin = np.mean(np.asarray(cos), axis=0), np.mean(np.asarray(sin), axis=0)
    amps = tuple(math.hypot(float(a), float(b)) for a, b in zip(mean_cos, mean_sin))
    return PeriodStats.of(m, lo, hi, math.sqrt(square), amps, half_backlash)


def once_per_period_spread(x: np.ndarray, spp: int, periods: int) -> float:
    """Peak-to-peak spread of the once-per-period (Poincare) samples over the last ``periods``
    periods: ~0 for period-1, finite for period-n, scattered for chaos."""
    samples = np.asarray(x)[spp - 1 :: spp][-periods:]
    return float(np.ptp(samples)) if samples.size else math.nan


__all__ = [
    "APERIODIC",
    "NOT_SETTLED",
    "PeriodStats",
    "SteadyOptions",
    "Verdict",
    "cycle_stats",
    "detect",
    "detect_cycles",
    "once_per_period_spread",
    "period_label",
    "period_stats",
    "window",
]
