"""Two-parameter continuation of one boundary (grazing or fold) in the (Omega, p) plane.

A boundary is traced both ways from a start on a seed line, by the pseudo-arclength
continuation of its augmented system (``harness.hbm.augmented``) in the parameter p. It ends by
rule: the plane box is left (p by the continuation's range, Omega by a check here), it closes on
itself, or the budget in points or arclength (scaled plane units) is spent. Where a fold curve
turns in p, the turning point is localised and reported; it is a cusp (two folds meet and end)
only when one-parameter runs on both sides say so (``harness.maps.cusps``).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from harness.hbm.continuation import (
    CLOSED,
    MAX_ARCLENGTH,
    MAX_POINTS,
    REACHED_END,
    Arclength,
    Point,
    localise_on_arclength,
)
from harness.hbm.options import ContinuationOptions

LEFT_BOX = "left_box"
BUDGET = "budget"
STALLED = "stalled"  # the corrector failed at the minimum step (or at the start)
JOINED = "joined"  # ran onto a boundary traced before (the rest of it is that one)
STATUSES = (CLOSED, LEFT_BOX, BUDGET, STALLED, JOINED)
#: distance (scaled full-space units) at which a way has reached a boundary traced before
JOIN_TOLERANCE = 2e-3

GRAZING = "grazing"
FOLD = "fold"
PERIOD_DOUBLING = "period_doubling"
#: regula-falsi steps that localise a meeting (dp/ds is linear in s there: a few suffice)
MEETING_ITERATIONS = 8


#: The maps' continuation, in scaled units (Omega and scaled p). max_points and max_arclength
#: hold per direction, the arclength in the full space of the augmented unknowns. min_step: a
#: corrector failing at this step ends the way (STALLED): a fold curve stalls where its point
#: meets a contact switch (the residual is only once differentiable there;
#: ``harness.maps.reseed`` continues it past), and halving on to small steps there costs much
#: and gains nothing visible.
MAP_CONTINUATION = ContinuationOptions(
    step=0.01,
    min_step=1e-3,
    max_step=0.05,
    target_angle=0.1,
    max_parameter_step=0.03,
    max_points=200,
    max_arclength=50.0,
)


def trace_options(**changes: Any) -> ContinuationOptions:
    """The budget per boundary and the steps of its continuation: the maps' defaults with
    ``changes`` (fields of ``ContinuationOptions``)."""
    return replace(MAP_CONTINUATION, **changes)


@dataclass(frozen=True)
class Meeting:
    """Where a fold curve turns in p: omega, p (scaled), cusp: whether it is a cusp (checked by
    one-parameter runs on both sides, ``harness.maps.cusps``), planar: the unit tangent's part
    in the plane there (small at a cusp, where the fold curve runs along x, but also wherever
    it runs far in x for a small change in the plane)."""

    omega: float
    p: float
    cusp: bool
    planar: float


@dataclass(frozen=True, eq=False)
class Boundary:
    """A traced boundary. kind: GRAZING (with grazing_kind and mesh), FOLD or PERIOD_DOUBLING.
    omega / p: the curve in the plane (p scaled), in arclength order. arclength: along it.
    status: CLOSED, LEFT_BOX, BUDGET, STALLED or JOINED (the worse of both ways); ends: each way's
    (status, message). origin: the seed line's p (scaled) and start Omega. meetings: fold
    turning points (cusps)."""

    kind: str
    omega: np.ndarray
    p: np.ndarray
    arclength: np.ndarray
    status: str
    ends: tuple[tuple[str, str], ...]
    origin: tuple[float, float]
    grazing_kind: str = ""
    mesh: str = ""
    meetings: tuple[Meeting, ...] = ()
    sign: float = 1.0  # grazing: the driving flank's sign
    sides: np.ndarray | None = None  # fold: +1 where the two solutions lie at larger Omega
    states: tuple[np.ndarray, ...] = ()  # the augmented unknowns y per point (not written out)
    bridges: int = 0  # fold: contact-switch bands crossed by re-seeding (``harness.maps.reseed``)
    leading: np.ndarray | None = None  # grazing: per point, its mesh grazes first (the region's edge)

    @property
    def label(self) -> str:
        return f"{self.grazing_kind} ({self.mesh})" if self.kind == GRAZING else self.kind

    def distance_to(self, omega: float, p: float) -> float:
        """Distance in the scaled plane from (omega, p) to the polyline."""
        return polyline_distance(self.omega, self.p, omega, p)


def polyline_distance(xs: np.ndarray, ys: np.ndarray, x: float, y: float) -> float:
    pts = np.column_stack([xs, ys])
    if len(pts) == 0:
        return math.inf
    if len(pts) == 1:
        return float(np.hypot(*(pts[0] - (x, y))))
    a, b = pts[:-1], pts[1:]
    seg = b - a
    length2 = np.maximum((seg * seg).sum(axis=1), 1e-300)
    f = np.clip(((np.array([x, y]) - a) * seg).sum(axis=1) / length2, 0.0, 1.0)
    near = a + f[:, None] * seg
    return float(np.hypot(near[:, 0] - x, near[:, 1] - y).min())


def _status(status: str) -> str:
    if status == CLOSED:
        return CLOSED
    if status == REACHED_END:
        return LEFT_BOX
    if status in (MAX_POINTS, MAX_ARCLENGTH):
        return BUDGET
    return STALLED


@dataclass(frozen=True)
class Tracer:
    """What every way of one boundary shares: the augmented ``problem``, the plane box
    (Omega low, high, p low, high; scaled), the budget, and ``others``: the states [y, p] of
    boundaries of the same kind already traced (reaching one ends a way with status JOINED)."""

    problem: object
    box: tuple[float, float, float, float]
    options: ContinuationOptions
    others: tuple[np.ndarray, ...] = ()

    def one_way(self, y0: np.ndarray, p0: float, direction: int) -> tuple[list[Point], str, str]:
        """Points of one way from (y0, p0), the Omega box enforced here; (points, status,
        message). A way joins another boundary in the full space of the augmented unknowns
        (two fold curves may cross in the plane)."""
        omega_lo, omega_hi, p_lo, p_hi = self.box
        cont = Arclength(self.problem, y0, p0, (p_lo, p_hi), self.options, direction)
        points: list[Point] = []
        for pt in cont:
            omega = float(pt.x[-1])
            if not omega_lo <= omega <= omega_hi:
                if points:
                    bound = omega_hi if omega > omega_hi else omega_lo
                    points.append(_clip_to_omega(points[-1], pt, bound))
                return points, LEFT_BOX, f"left the Omega range at p = {pt.lam:.6g}"
            points.append(pt)
            z = np.append(pt.x, pt.lam)
            if len(points) > 1 and any(state_distance(o, z) < JOIN_TOLERANCE for o in self.others):
                return points, JOINED, f"met a boundary traced before at p = {pt.lam:.6g}"
        return points, _status(cont.status), cont.message

    def trace(self, y0: np.ndarray, p0: float, kind: str, **labels: object) -> tuple[Boundary, list[Point]]:
        """The boundary through the solution (y0, p0) traced both ways, and its points in
        arclength order (for localising meetings)."""
        forward, st_f, msg_f = self.one_way(y0, p0, 1)
        ends = [(st_f, msg_f)]
        points = forward
        if st_f != CLOSED:
            back, st_b, msg_b = self.one_way(y0, p0, -1)
            ends.append((st_b, msg_b))
            back = [replace(p, arclength=-p.arclength, tangent=-p.tangent) for p in back[1:]]
            points = back[::-1] + forward
        boundary = boundary_from_points(kind, points, ends, (float(p0), float(y0[-1])), **labels)
        return boundary, points


def state_distance(states: np.ndarray, z: np.ndarray) -> float:
    """Distance from z to the polyline through the rows of ``states``."""
    if len(states) < 2:
        return float(np.linalg.norm(states - z, axis=1).min()) if len(states) else math.inf
    a, seg = states[:-1], np.diff(states, axis=0)
    f = np.clip(((z - a) * seg).sum(axis=1) / np.maximum((seg * seg).sum(axis=1), 1e-300), 0.0, 1.0)
    return float(np.linalg.norm(a + f[:, None] * seg - z, axis=1).min())


def _clip_to_omega(a: Point, b: Point, bound: float) -> Point:
    """The point on the chord a-b at Omega = bound (for drawing; the curve leaves the box)."""
    f = (bound - a.x[-1]) / (b.x[-1] - a.x[-1])
    x = a.x + f * (b.x - a.x)
    x[-1] = bound
    return replace(
        a,
        x=x,
        lam=float(a.lam + f * (b.lam - a.lam)),
        arclength=a.arclength + f * (b.arclength - a.arclength),
    )


def boundary_from_points(
    kind: str,
    points: list[Point],
    ends: list[tuple[str, str]],
    origin: tuple[float, float],
    bridges: int = 0,
    **labels: object,
) -> Boundary:
    """The Boundary of points in arclength order; its status the worse of its ways' ends."""
    statuses = [s for s, _ in ends]
    status = next((s for s in (STALLED, BUDGET, CLOSED, JOINED) if s in statuses), LEFT_BOX)
    return Boundary(
        kind,
        np.array([float(p.x[-1]) for p in points]),
        np.array([p.lam for p in points]),
        np.array([p.arclength for p in points]),
        status,
        tuple(ends),
        origin,
        **labels,
        states=tuple(p.x for p in points),
        bridges=bridges,
    )


def fold_meetings(
    problem, points: list[Point], options: ContinuationOptions, is_cusp: Callable[..., bool]
) -> tuple[Meeting, ...]:
    """Turning points in p of a fold curve (sign changes of dp/ds), localised on the curve;
    is_cusp(x, omega, p, side) says whether one is a cusp (side: where the curve lies in p)."""
    out = []
    cont = options
    n = (len(points[0].x) - 1) // 2 if points else 0
    for a, b in zip(points[:-1], points[1:]):
        if a.tangent is None or b.tangent is None or a.tangent[-1] * b.tangent[-1] >= 0:
            continue
        if not (math.isfinite(a.arclength) and math.isfinite(b.arclength)) or b.arclength <= a.arclength:
            continue
        at = localise_on_arclength(problem, a, b, lambda z, t: float(t[-1]), cont, MEETING_ITERATIONS, 1e-8)
        t = at.tangent if at.tangent is not None else a.tangent
        planar = float(np.hypot(t[-2], t[-1]))
        side = 1.0 if a.lam + b.lam > 2.0 * at.lam else -1.0
        cusp = is_cusp(at.x[:n], float(at.x[-1]), float(at.lam), side)
        out.append(Meeting(float(at.x[-1]), float(at.lam), cusp, planar))
    return tuple(out)


def omega_at(problem, boundary: Boundary, p: float) -> list[float]:
    """Omega of every crossing of the boundary with the line p (scaled), each corrected on the
    augmented system at that fixed p from the chord between the bracketing points."""
    from harness.hbm.continuation import correct

    out = []
    ps = boundary.p
    for i in range(len(ps) - 1):
        if (ps[i] - p) * (ps[i + 1] - p) > 0 or ps[i] == ps[i + 1]:
            continue
        f = (p - ps[i]) / (ps[i + 1] - ps[i])
        guess = (1 - f) * boundary.states[i] + f * boundary.states[i + 1]
        pt = correct(problem, guess, p)
        if pt.converged:
            out.append(float(pt.x[-1]))
    return sorted(set(out))
