"""The three answers a claim of the paper is judged on, behind one interface.

- ``BranchAnswer``: solution branches in arclength order with their folds, from the paper's own
  method (describing functions, one harmonic, no stability) or from the converged multi-harmonic
  HBM (with Floquet stability). Double-valued ranges are the Omega spans between consecutive
  folds of a branch that are wider than ``MIN_RANGE_WIDTH`` and, where stability is known,
  separate a stable outer stretch from an unstable middle one; a hardening range leans right
  (its upper fold lies at the larger Omega).
- ``SweepAnswer``: the FMU's stepped sweeps up and down. Double-valued ranges are where the two
  directions found different steady amplitudes (hysteresis); hardening is an up sweep that drops
  at the right end of a hysteresis, softening one that rises there.

Every amplitude is the half peak-to-peak of the mesh deflection in b_d, every extreme in b_d,
Omega is w / w_d. Only steady (FMU) or, where stability is known, stable (HBM) solutions enter
an amplitude comparison; double-valued ranges follow the definition of each method.

A resonance peak (``resonance_peak``) is a local maximum of the named resonance: along a branch
(or a sweep, in its order), a counted solution inside the resonance's window whose two
neighbours are known and lower; the largest such. A path whose largest point in the window
rises across the window's edge has no maximum of that resonance ("edge"); one whose rise runs
into points without a counted solution (unstable, aperiodic, the end of a branch) gives no
evidence ("gap").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from harness.intervals import merge
from harness.sweeps.postprocess import DOUBLE_SIDED, NO_IMPACT, SINGLE_SIDED, impact_regime

HARDENING, SOFTENING = "hardening", "softening"
#: A double-valued range of a branch must be wider than this (Omega): the finest step of the
#: FMU's sweeps in ``figures``, below which no stepped sweep can show two motions.
MIN_RANGE_WIDTH = 0.005
PEAK, EDGE, GAP = "peak", "edge", "gap"


@dataclass(frozen=True)
class Solution:
    """One periodic response at one Omega: amplitude, minimum and maximum of the deflection
    (b_d), and stability (None where the method has none)."""

    omega: float
    amplitude: float
    minimum: float
    maximum: float
    stable: bool | None = None

    def regime(self, half_gap: float) -> str:
        return impact_regime(self.minimum, self.maximum, half_gap)


@dataclass(frozen=True)
class Branch:
    """A solution branch in arclength order. folds: indices i of the points after which the
    branch turns in Omega (the fold lies between points i and i + 1)."""

    omega: np.ndarray
    amplitude: np.ndarray
    minimum: np.ndarray
    maximum: np.ndarray
    stable: np.ndarray  # 1 stable, 0 unstable, NaN unknown
    period: int = 1

    @property
    def folds(self) -> list[int]:
        d = np.sign(np.diff(self.omega))
        nz = np.flatnonzero(d)
        return [int(nz[k]) + 1 for k in range(len(nz) - 1) if d[nz[k]] != d[nz[k + 1]]]

    def solution(self, i: int) -> Solution:
        s = self.stable[i]
        return Solution(
            float(self.omega[i]),
            float(self.amplitude[i]),
            float(self.minimum[i]),
            float(self.maximum[i]),
            None if math.isnan(s) else bool(s),
        )

    def crossings(self, omega: float) -> list[Solution]:
        """The branch's solutions at Omega, linearly interpolated between its points."""
        out = []
        w = self.omega
        for i in range(len(w) - 1):
            lo, hi = sorted((w[i], w[i + 1]))
            if lo <= omega <= hi and hi > lo and not (omega == w[i + 1] and i + 2 < len(w)):
                f = (omega - w[i]) / (w[i + 1] - w[i])
                pick = i if f < 0.5 else i + 1

                def mix(a: np.ndarray, i: int = i, f: float = f) -> float:
                    return float(a[i] + f * (a[i + 1] - a[i]))

                s = self.stable[pick]
                out.append(
                    Solution(
                        omega,
                        mix(self.amplitude),
                        mix(self.minimum),
                        mix(self.maximum),
                        None if math.isnan(s) else bool(s),
                    )
                )
        return out


@dataclass(frozen=True)
class Window:
    """An Omega window [lo, hi] in which a resonance peak is looked for."""

    lo: float
    hi: float

    def __contains__(self, omega: float) -> bool:
        return self.lo <= omega <= self.hi


@dataclass(frozen=True)
class ResonancePeak:
    """What was found of a resonance's peak: status PEAK (solution: the local maximum), EDGE
    (still rising where the path leaves the window: the resonance has no maximum of its own) or
    GAP (rising into points without a counted solution: no evidence)."""

    status: str
    solution: Solution | None = None


@dataclass(frozen=True)
class PathPoint:
    """One point of a path a climb follows: Omega, amplitude (b_d; NaN where unknown, e.g. an
    aperiodic sweep point) and whether its solution counts (stable or steady)."""

    omega: float
    amplitude: float
    counted: bool
    solution: Solution


def climb(path: list[PathPoint], resonance: float, window: Window) -> ResonancePeak | None:
    """The resonance's peak on one path: its largest local maximum inside ``window`` (a counted
    point whose two neighbours along the path are known and lower); else EDGE where the path's
    largest counted point there rises across the window's edge, else GAP; None when the path
    has no counted point in the window. ``resonance`` names the window's resonance."""
    inside = [i for i, p in enumerate(path) if p.counted and p.omega in window]
    if not inside:
        return None
    maxima = [i for i in inside if _local_maximum(path, i)]
    if maxima:
        return ResonancePeak(PEAK, path[max(maxima, key=lambda k: path[k].amplitude)].solution)
    top = max(inside, key=lambda k: path[k].amplitude)
    beyond = [path[j] for j in (top - 1, top + 1) if 0 <= j < len(path) and path[j].omega not in window]
    if any(n.amplitude >= path[top].amplitude for n in beyond if math.isfinite(n.amplitude)):
        return ResonancePeak(EDGE)
    return ResonancePeak(GAP)


def _local_maximum(path: list[PathPoint], i: int) -> bool:
    """Point i is a maximum along the path: the flat run of equal amplitude it starts has known,
    lower neighbours on both sides."""
    here = path[i].amplitude
    if i > 0 and path[i - 1].amplitude == here:
        return False  # counted once, at the run's first point
    j = i
    while j + 1 < len(path) and path[j + 1].amplitude == here:
        j += 1
    if i == 0 or j == len(path) - 1:
        return False
    return all(math.isfinite(path[k].amplitude) and path[k].amplitude < here for k in (i - 1, j + 1))


def best_peak(found: list[ResonancePeak | None]) -> ResonancePeak | None:
    """Of the climbs of every path: the largest maximum; else EDGE if any path left the window
    rising; else GAP if any ran into missing data; else None (no path was in the window)."""
    peaks = [f for f in found if f is not None and f.status == PEAK]
    if peaks:
        return max(peaks, key=lambda f: f.solution.amplitude)
    for status in (EDGE, GAP):
        if any(f is not None and f.status == status for f in found):
            return ResonancePeak(status)
    return None


class Answer:
    """What every claim asks of an answer. Subclasses carry ``method`` (its name in claims.json)
    and ``half_gap`` (b/2 in b_d, against which a regime is read)."""

    method: str
    half_gap: float

    def solutions(self) -> list[Solution]:
        """Every solution that counts for an amplitude (stable or steady)."""
        raise NotImplementedError

    def double_valued_ranges(self) -> list[list[float]]:
        raise NotImplementedError

    def solutions_at(self, omega: float) -> list[Solution]:
        raise NotImplementedError

    def peak(self, window: Window) -> Solution | None:
        """The largest-amplitude counted solution in the window."""
        inside = [s for s in self.solutions() if s.omega in window]
        return max(inside, key=lambda s: s.amplitude) if inside else None

    def paths(self) -> list[list[PathPoint]]:
        """The sequences a resonance is followed along (branches, or sweeps in their order)."""
        raise NotImplementedError

    def resonance_peak(self, resonance: float, window: Window) -> ResonancePeak | None:
        """The local maximum of the resonance at ``resonance`` (linear, Omega), followed along
        every path from its counted point nearest it within ``window`` (see ``climb``)."""
        return best_peak([climb(p, resonance, window) for p in self.paths()])

    def max_amplitude(self) -> float:
        sols = self.solutions()
        return max(s.amplitude for s in sols) if sols else math.nan

    def regimes_in(self, lo: float, hi: float) -> set[str]:
        return {s.regime(self.half_gap) for s in self.solutions() if lo <= s.omega <= hi}

    def covers(self, lo: float, hi: float) -> bool:
        """Whether the answer has a solution of the kind a range is read from at every Omega of
        [lo, hi] (a branch method within its budget may not have reached it; a sweep may be
        aperiodic there): where it has not, its double-valued ranges there are unknown."""
        raise NotImplementedError

    def effect_folds(self, lo: float = -math.inf, hi: float = math.inf) -> list[tuple[str, Solution]]:
        """Per double-valued range meeting [lo, hi]: its effect (hardening / softening) and the
        solution on its upper branch at the jump (the larger-amplitude fold, or the sweep point
        at the jump's top)."""
        raise NotImplementedError

    def effects(self, lo: float = -math.inf, hi: float = math.inf) -> list[str]:
        """Hardening / softening of the ranges that meet [lo, hi]."""
        return sorted({e for e, _ in self.effect_folds(lo, hi)})


@dataclass(frozen=True)
class BranchAnswer(Answer):
    """Branches of one method (``describing_function`` or ``hbm``); half_gap in b_d."""

    method: str
    branches: tuple[Branch, ...]
    half_gap: float

    def _period1(self) -> list[Branch]:
        return [b for b in self.branches if b.period == 1]

    def solutions(self) -> list[Solution]:
        out = []
        for b in self._period1():
            for i in range(len(b.omega)):
                s = b.solution(i)
                if s.stable is not False:
                    out.append(s)
        return out

    def fold_pairs(self) -> list[tuple[Solution, Solution]]:
        """The folds that bound each stretch a period-1 branch runs against its first direction
        in Omega (the middle of an S: folds 1-2, 3-4, ...), as the solutions at the turns; only
        pairs wider than MIN_RANGE_WIDTH and, where stability is known, with an unstable middle
        between stable outer neighbours (a stable-unstable pair at each fold)."""
        pairs = []
        for b in self._period1():
            f = b.folds
            for i, j in zip(f[0::2], f[1::2]):
                if abs(b.omega[j] - b.omega[i]) <= MIN_RANGE_WIDTH:
                    continue
                if not _stable_unstable(b.stable, i, j):
                    continue
                pairs.append((b.solution(i), b.solution(j)))
        return pairs

    def paths(self) -> list[list[PathPoint]]:
        out = []
        for b in self._period1():
            sols = [b.solution(i) for i in range(len(b.omega))]
            out.append([PathPoint(s.omega, s.amplitude, s.stable is not False, s) for s in sols])
        return out

    def double_valued_ranges(self) -> list[list[float]]:
        return merge([sorted([a.omega, b.omega]) for a, b in self.fold_pairs()])

    def effect_folds(self, lo: float = -math.inf, hi: float = math.inf) -> list[tuple[str, Solution]]:
        out = []
        for a, b in self.fold_pairs():
            if max(a.omega, b.omega) < lo or min(a.omega, b.omega) > hi:
                continue
            upper, lower = (a, b) if a.amplitude > b.amplitude else (b, a)
            out.append((HARDENING if upper.omega > lower.omega else SOFTENING, upper))
        return out

    def solutions_at(self, omega: float) -> list[Solution]:
        out = []
        for b in self._period1():
            out += [s for s in b.crossings(omega) if s.stable is not False]
        return out

    def covers(self, lo: float, hi: float) -> bool:
        """Every Omega of [lo, hi] lies on a stretch of counted (stable or, without stability,
        any) period-1 solutions: an unstable-only span shows no motion a range is read from."""
        runs = []
        for b in self._period1():
            counted = [not (s == 0) for s in b.stable]
            start = None
            for i, c in enumerate([*counted, False]):
                if c and start is None:
                    start = i
                elif not c and start is not None:
                    w = b.omega[start:i]
                    runs.append((float(w.min()), float(w.max())))
                    start = None
        return any(a <= lo and hi <= b for a, b in merge(runs))


def _stable_unstable(stable: np.ndarray, i: int, j: int) -> bool:
    """Whether folds i < j of a branch bound an unstable middle with stable points outside (True
    where stability is unknown: the describing function has none)."""
    middle = stable[i + 1 : j]
    outer = [stable[k] for k in (i - 1, j + 1) if 0 <= k < len(stable)]
    known = [*middle, *outer]
    if not known or all(math.isnan(x) for x in known):
        return True
    return bool(len(middle)) and bool(np.any(middle == 0)) and len(outer) == 2 and all(x == 1 for x in outer)


@dataclass(frozen=True)
class SweepPointRow:
    """One FMU sweep point: Omega, steady (period-1..n found), period n, amplitude, extremes (b_d)."""

    omega: float
    steady: bool
    order: int
    amplitude: float
    minimum: float
    maximum: float

    def solution(self) -> Solution:
        return Solution(self.omega, self.amplitude, self.minimum, self.maximum, True)


@dataclass(frozen=True)
class SweepAnswer(Answer):
    """FMU sweeps: up and down (each in its own sweep order); half_gap in b_d.
    hysteresis_relative / hysteresis_absolute: amplitudes of the two directions differ when
    they differ by more than the relative part of the larger plus the absolute part (b_d)."""

    up: tuple[SweepPointRow, ...]
    down: tuple[SweepPointRow, ...]
    half_gap: float
    hysteresis_relative: float = 0.05
    hysteresis_absolute: float = 0.005
    method: str = field(default="fmu")

    def solutions(self) -> list[Solution]:
        return [p.solution() for p in (*self.up, *self.down) if p.steady and p.order == 1]

    def covers(self, lo: float, hi: float) -> bool:
        """The grid spans [lo, hi] and both directions found a steady period-1 motion at every
        grid point in it (hysteresis is read from those pairs only)."""
        have, total = self.coverage(lo, hi)
        grid = [p.omega for p in self.up]
        spans = bool(grid) and min(grid) <= lo + 1e-9 and hi <= max(grid) + 1e-9
        return spans and total > 0 and have == total

    def coverage(self, lo: float, hi: float) -> tuple[int, int]:
        """(grid points of [lo, hi] with a steady period-1 motion both ways, grid points there)."""
        grid = {round(p.omega, 9) for p in self.up if lo - 1e-9 <= p.omega <= hi + 1e-9}
        both = {round(p.omega, 9) for p, _ in self._pairs()}
        return len(grid & both), len(grid)

    def paths(self) -> list[list[PathPoint]]:
        """Each direction in its sweep order; steady points of any period count (a period-n
        motion has an amplitude too), aperiodic ones are unknown."""
        return [
            [PathPoint(p.omega, p.amplitude if p.steady else math.nan, p.steady, p.solution()) for p in rows]
            for rows in (self.up, self.down)
        ]

    def _differs(self, a: SweepPointRow, b: SweepPointRow) -> bool:
        tol = self.hysteresis_relative * max(a.amplitude, b.amplitude) + self.hysteresis_absolute
        return abs(a.amplitude - b.amplitude) > tol

    def _pairs(self) -> list[tuple[SweepPointRow, SweepPointRow]]:
        """(up, down) at each Omega both directions reached with a steady period-1 motion,
        ascending in Omega."""
        down = {round(p.omega, 9): p for p in self.down}
        out = []
        for p in sorted(self.up, key=lambda p: p.omega):
            q = down.get(round(p.omega, 9))
            if q is not None and p.steady and q.steady and p.order == 1 and q.order == 1:
                out.append((p, q))
        return out

    def double_valued_ranges(self) -> list[list[float]]:
        """Runs of neighbouring grid points (in the sweeps' own grid) where up and down differ."""
        grid = sorted({round(p.omega, 9) for p in self.up})
        position = {w: i for i, w in enumerate(grid)}
        runs: list[list[float]] = []
        last = None
        for p, q in self._pairs():
            if not self._differs(p, q):
                continue
            i = position[round(p.omega, 9)]
            if runs and last is not None and i == last + 1:
                runs[-1][1] = p.omega
            else:
                runs.append([p.omega, p.omega])
            last = i
        return runs

    def effect_folds(self, lo: float = -math.inf, hi: float = math.inf) -> list[tuple[str, Solution]]:
        """From the up sweep's jumps out of a hysteresis (the last differing point, then the
        first agreeing neighbour) within [lo, hi]; a drop there is hardening (its top: the last
        differing point), a rise softening (its top: the agreeing one)."""
        pairs = self._pairs()
        down = {round(q.omega, 9): q for _, q in pairs}
        ups = sorted((p for p, _ in pairs), key=lambda p: p.omega)
        out = []
        for a, b in zip(ups, ups[1:]):
            qa, qb = down[round(a.omega, 9)], down[round(b.omega, 9)]
            if self._differs(a, qa) and not self._differs(b, qb) and lo <= a.omega <= hi:
                rise = b.amplitude > a.amplitude
                out.append((SOFTENING, b.solution()) if rise else (HARDENING, a.solution()))
        return out

    def solutions_at(self, omega: float) -> list[Solution]:
        out = []
        for rows in (self.up, self.down):
            near = min(rows, key=lambda p: abs(p.omega - omega), default=None)
            if near is not None and abs(near.omega - omega) <= 1e-9 + 1e-6 * omega and near.steady:
                out.append(near.solution())
        return out


REGIMES = (NO_IMPACT, SINGLE_SIDED, DOUBLE_SIDED)

__all__ = [
    "EDGE",
    "GAP",
    "HARDENING",
    "MIN_RANGE_WIDTH",
    "PEAK",
    "PathPoint",
    "ResonancePeak",
    "REGIMES",
    "SOFTENING",
    "Answer",
    "Branch",
    "BranchAnswer",
    "Solution",
    "SweepAnswer",
    "SweepPointRow",
    "Window",
]
