"""The three answers a claim of the paper is judged on, behind one interface.

- ``BranchAnswer``: solution branches in arclength order with their folds, from the paper's own
  method (describing functions, one harmonic, no stability) or from the converged multi-harmonic
  HBM (with Floquet stability). Double-valued ranges are the Omega spans between consecutive
  folds of a branch; a hardening range leans right (its upper fold lies at the larger Omega).
- ``SweepAnswer``: the FMU's stepped sweeps up and down. Double-valued ranges are where the two
  directions found different steady amplitudes (hysteresis); hardening is an up sweep that drops
  at the right end of a hysteresis, softening one that rises there.

Every amplitude is the half peak-to-peak of the mesh deflection in b_d, every extreme in b_d,
Omega is w / w_d. Only steady (FMU) or, where stability is known, stable (HBM) solutions enter
an amplitude comparison; double-valued ranges follow the definition of each method.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from harness.intervals import merge
from harness.sweeps.postprocess import DOUBLE_SIDED, NO_IMPACT, SINGLE_SIDED, impact_regime

HARDENING, SOFTENING = "hardening", "softening"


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

    def effects(self) -> list[str]:
        raise NotImplementedError

    def solutions_at(self, omega: float) -> list[Solution]:
        raise NotImplementedError

    def peak(self, window: Window) -> Solution | None:
        """The largest-amplitude counted solution in the window."""
        inside = [s for s in self.solutions() if s.omega in window]
        return max(inside, key=lambda s: s.amplitude) if inside else None

    def max_amplitude(self) -> float:
        sols = self.solutions()
        return max(s.amplitude for s in sols) if sols else math.nan

    def regimes_in(self, lo: float, hi: float) -> set[str]:
        return {s.regime(self.half_gap) for s in self.solutions() if lo <= s.omega <= hi}

    def covers(self, lo: float, hi: float) -> bool:
        """Whether the answer looked at every Omega of [lo, hi] (a branch method within its
        budget may not have: its double-valued ranges there are then unknown)."""
        raise NotImplementedError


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
        in Omega (the middle of an S: folds 1-2, 3-4, ...), as the solutions at the turns."""
        pairs = []
        for b in self._period1():
            f = b.folds
            pairs += [(b.solution(i), b.solution(j)) for i, j in zip(f[0::2], f[1::2])]
        return pairs

    def double_valued_ranges(self) -> list[list[float]]:
        return merge([sorted([a.omega, b.omega]) for a, b in self.fold_pairs()])

    def effects(self) -> list[str]:
        found = set()
        for a, b in self.fold_pairs():
            if a.omega == b.omega:
                continue
            upper, lower = (a, b) if a.amplitude > b.amplitude else (b, a)
            found.add(HARDENING if upper.omega > lower.omega else SOFTENING)
        return sorted(found)

    def solutions_at(self, omega: float) -> list[Solution]:
        out = []
        for b in self._period1():
            out += [s for s in b.crossings(omega) if s.stable is not False]
        return out

    def covers(self, lo: float, hi: float) -> bool:
        spans = merge((float(b.omega.min()), float(b.omega.max())) for b in self._period1() if b.omega.size)
        return any(a <= lo and hi <= b for a, b in spans)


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
        grid = [p.omega for p in self.up]
        return bool(grid) and min(grid) <= lo + 1e-9 and hi <= max(grid) + 1e-9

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

    def effects(self) -> list[str]:
        """From the up sweep's jumps out of a hysteresis: the last differing point, then the
        first agreeing neighbour; a drop there is hardening, a rise softening."""
        pairs = self._pairs()
        down = {round(q.omega, 9): q for _, q in pairs}
        ups = sorted((p for p, _ in pairs), key=lambda p: p.omega)
        found = set()
        for a, b in zip(ups, ups[1:]):
            qa, qb = down[round(a.omega, 9)], down[round(b.omega, 9)]
            if self._differs(a, qa) and not self._differs(b, qb):
                found.add(SOFTENING if b.amplitude > a.amplitude else HARDENING)
        return sorted(found)

    def solutions_at(self, omega: float) -> list[Solution]:
        out = []
        for rows in (self.up, self.down):
            near = min(rows, key=lambda p: abs(p.omega - omega), default=None)
            if near is not None and abs(near.omega - omega) <= 1e-9 + 1e-6 * omega and near.steady:
                out.append(near.solution())
        return out


REGIMES = (NO_IMPACT, SINGLE_SIDED, DOUBLE_SIDED)

__all__ = [
    "HARDENING",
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
