"""Fold curves continued past a contact switch by re-seeding from a one-parameter fold.

Where a fold curve's point meets a contact switch of a time sample, the Jacobian R_x of the
harmonic balance jumps, so the fold condition R_x v = 0 has no solution in a narrow band of p
and the two-parameter corrector stalls there. R itself stays continuous, so one-parameter
continuation in Omega crosses the band: at p a little beyond the stall (RESEED_JUMP of the box,
along the curve's direction of travel) the frequency response is continued locally from the
stalled fold's x, its turning point in Omega located, and the fold curve traced on from there.
The two pieces are joined by a straight segment across the band (a bridge: its error in the
plane is of the order of the band's width, at most RESEED_JUMP).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from harness.hbm.augmented import fold_side, null_vector
from harness.hbm.continuation import Arclength, Point, correct, localise_on_arclength
from harness.hbm.family import DesignFamily
from harness.hbm.options import ContinuationOptions
from harness.hbm.problem import Linearisation
from harness.maps.boundaries import JOIN_TOLERANCE, STALLED, Tracer, state_distance

#: the far side's line: this share of the box's p width beyond the stall
RESEED_JUMP = 0.01
#: the local frequency response starts this far (Omega) on the solutions' side of the predicted fold
RESEED_OFFSET = 0.01
#: a fold found further than this (Omega) from the predicted one is another fold
RESEED_TOLERANCE = 0.05
#: re-seeds per way at most
MAX_RESEEDS = 24
#: points over which the secant direction is taken where the tangent has too little part in p
SECANT = 5
#: a way moving in p by less than this share of its plane direction is not re-seeded on a p line
MIN_P_SHARE = 0.05
LOCAL = ContinuationOptions(step=0.01, min_step=1e-5, max_step=1.0, max_parameter_step=0.001, max_points=200)


class FrequencyAtP:
    """R(x, Omega) at a fixed p: the one-parameter problem of a frequency response, lam = Omega."""

    def __init__(self, family: DesignFamily, p: float) -> None:
        self.family, self.p = family, p

    @property
    def size(self) -> int:
        return self.family.size

    def linearise(self, x: np.ndarray, lam: float) -> Linearisation:
        return self.family.linearise(x, lam, self.p)

    def residual(self, x: np.ndarray, lam: float) -> np.ndarray:
        return self.family.residual(x, lam, self.p)


def far_fold(
    family: DesignFamily, end: Point, travel: np.ndarray, omega_range: tuple[float, float]
) -> tuple[np.ndarray, float] | None:
    """The fold [x, v, Omega] and its p on the line RESEED_JUMP beyond a stalled end, moving along
    ``travel`` (the unit tangent in [x, v, Omega, p] oriented along the way), or None."""
    n, span = family.size, family.axis.span
    d_omega, d_p = float(travel[-2]), float(travel[-1])
    if abs(d_p) < MIN_P_SHARE * math.hypot(d_omega, d_p):
        return None
    jump = math.copysign(RESEED_JUMP * span, d_p)
    p_new = end.lam + jump
    if not 0.0 <= p_new <= span:
        return None
    x, v = end.x[:n], end.x[n : 2 * n]
    predicted = float(end.x[-1]) + d_omega / d_p * jump
    side = fold_side(family, end.x, end.lam)  # the two solutions lie at larger Omega when +1
    problem = FrequencyAtP(family, p_new)
    # from the predicted fold, else from the stalled one's Omega (its x is closest there)
    for centre, offset in ((predicted, RESEED_OFFSET), (float(end.x[-1]), RESEED_OFFSET), (predicted, 0.0)):
        start = float(np.clip(centre + side * offset, *omega_range))
        cont = Arclength(problem, x, start, omega_range, LOCAL, direction=-int(side))
        previous = None
        for pt in cont:
            if previous is not None and previous.tangent[-1] * pt.tangent[-1] < 0:
                fold = localise_on_arclength(problem, previous, pt, lambda z, t: float(t[-1]), LOCAL, 8, 1e-8)
                if abs(fold.lam - predicted) > RESEED_TOLERANCE:
                    break
                v_new = null_vector(family.linearise(fold.x, fold.lam, p_new).jacobian)
                v_new = v_new if v_new @ v >= 0 else -v_new
                return np.concatenate([fold.x, v_new, [fold.lam]]), p_new
            previous = pt
    return None


def continue_past_kinks(
    family: DesignFamily, tracer: Tracer, points: list[Point], ends: list[tuple[str, str]]
) -> tuple[list[Point], list[tuple[str, str]], int]:
    """A fold curve's points (arclength order) and its ways' ends (forward, back), traced by
    ``tracer`` (a FoldSystem's), with each stalled way continued past its kinks: (points, ends,
    bridges)."""
    system = tracer.problem
    points, ends = list(points), list(ends)
    bridges = 0
    for way, sign in ((0, 1.0), (1, -1.0)):
        for _ in range(MAX_RESEEDS):
            if way >= len(ends) or ends[way][0] != STALLED:
                break
            end = points[-1] if sign > 0 else points[0]
            found = far_fold(family, end, _travel(points, sign), tracer.box[:2])
            if found is None:
                break
            y0, p_new = found
            own = np.array([np.append(p.x, p.lam) for p in points])
            if state_distance(own, np.append(y0, p_new)) < JOIN_TOLERANCE:
                break  # the fold found is the curve's own (its other arm, next to a cusp)
            first = correct(system, y0, p_new)
            if not first.converged:
                break
            direction = 1 if sign * end.tangent[-1] > 0 else -1
            piece, status, message = tracer.one_way(first.x, p_new, direction)
            if len(piece) < 2:
                break
            bridges += 1
            ends[way] = (status, message)
            if sign > 0:
                points = points + piece
            else:
                points = [replace(p, tangent=-p.tangent) for p in piece[::-1]] + points
    return _renumbered(points), ends, bridges


def _travel(points: list[Point], sign: float) -> np.ndarray:
    """The way's direction at its end: the tangent, or where that has too little part in p
    (just past a cusp, where the curve runs along x) the secant over its last SECANT points."""
    end = points[-1] if sign > 0 else points[0]
    t = sign * end.tangent
    if abs(t[-1]) >= MIN_P_SHARE * math.hypot(t[-2], t[-1]) or len(points) < 2:
        return t
    inner = points[-min(SECANT, len(points))] if sign > 0 else points[min(SECANT, len(points)) - 1]
    return np.append(end.x, end.lam) - np.append(inner.x, inner.lam)


def _renumbered(points: list[Point]) -> list[Point]:
    """Arclength along the joined points (full-space chords), zero where it was zero."""
    z = np.array([np.append(p.x, p.lam) for p in points])
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(z, axis=0), axis=1))])
    zero = int(np.argmin([abs(p.arclength) for p in points]))
    return [replace(p, arclength=float(v - s[zero])) for p, v in zip(points, s)]
