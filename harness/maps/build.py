"""The map's boundaries: seed lines, the starts they give, and every boundary traced from them.

Order of work: the seed lines (one-parameter responses at fixed p, highest p first), then for
each start found on them, unless a boundary of the same kind already passes through it, the
two-parameter continuation of its augmented system. Period-doubling curves join the doublings
localised on the seed lines (see ``harness.hbm.augmented`` for why).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import partial

import numpy as np

from harness.hbm.augmented import (
    BACK_FLANK_REACHED,
    DRIVE_FLANK_OPENS,
    FoldSystem,
    GrazingSystem,
    null_vector,
)
from harness.hbm.continuation import correct
from harness.hbm.family import DesignFamily
from harness.hbm.options import ContinuationOptions
from harness.hbm.output import PointRecord
from harness.hbm.threads import single_threaded_blas
from harness.maps.boundaries import (
    FOLD,
    GRAZING,
    PERIOD_DOUBLING,
    Boundary,
    Tracer,
    fold_meetings,
)
from harness.maps.seeds import SeedLine, branch_pairs, margins, seed_line

#: a start within this distance (scaled plane units) of a traced boundary of its kind is on it
SAME_CURVE = 5e-3
#: largest Omega jump (scaled) between doublings of neighbouring seed lines on one curve
DOUBLING_LINK = 0.15


@dataclass(frozen=True)
class Start:
    """Where a boundary begins: kind, grazing kind and mesh index (grazing), p (scaled), the
    augmented unknowns y0."""

    kind: str
    p: float
    y0: np.ndarray
    grazing_kind: str = ""
    mesh: int = -1


@dataclass(frozen=True, eq=False)
class MapBoundaries:
    """Seed lines (the boundaries' starts; the last one the box's low edge, a line for the region
    labels only) and boundaries (in the order traced)."""

    seeds: tuple[SeedLine, ...]
    boundaries: tuple[Boundary, ...]
    skipped: int = 0
    notes: tuple[str, ...] = field(default_factory=tuple)


def _x_of(family: DesignFamily, rec: PointRecord, p: float) -> np.ndarray:
    prob = family.problem(p)
    local = prob.pack(np.linalg.lstsq(prob.elastic_basis, rec.rotation, rcond=None)[0])
    return family.from_local(local, p)


def grazing_starts(family: DesignFamily, line: SeedLine) -> list[Start]:
    """Crossings of zero of the smallest margin over the meshes along the seed line's period-1
    branches, one start per crossing, for the mesh that grazes first."""
    prob = family.problem(line.p)
    hb, length = prob.system.half_backlash, family.length()
    if not np.any(hb > 0):
        return []
    out = []
    for a, b in branch_pairs(line):
        ma, mb = margins(a, hb, length), margins(b, hb, length)
        for kind, ga, gb in ((DRIVE_FLANK_OPENS, ma[0], mb[0]), (BACK_FLANK_REACHED, ma[1], mb[1])):
            ga, gb = np.where(hb > 0, ga, np.inf), np.where(hb > 0, gb, np.inf)
            lo_a, lo_b = float(ga.min()), float(gb.min())
            if lo_a * lo_b >= 0 or not np.isfinite(lo_a * lo_b):
                continue
            mesh = int(np.argmin(ga if abs(lo_a) < abs(lo_b) else gb))
            f = lo_a / (lo_a - lo_b)
            x = (1 - f) * _x_of(family, a, line.p) + f * _x_of(family, b, line.p)
            omega = (1 - f) * a.omega + f * b.omega
            out.append(Start(GRAZING, line.p, np.append(x, omega), kind, mesh))
    return out


def fold_starts(family: DesignFamily, line: SeedLine) -> list[Start]:
    out = []
    for omega, rec in line.folds():
        x = _x_of(family, rec, line.p)
        v = null_vector(family.linearise(x, omega, line.p).jacobian)
        out.append(Start(FOLD, line.p, np.concatenate([x, v, [omega]])))
    return out


def _system(family: DesignFamily, start: Start, sign: float):
    if start.kind == FOLD:
        return FoldSystem(family)
    return GrazingSystem(family, start.mesh, start.grazing_kind, sign)


def trace_boundaries(
    family: DesignFamily,
    omega_range: tuple[float, float],
    seeds: list[float],
    options: ContinuationOptions,
    doublings: bool = False,
    seed_points: int = 600,
    max_boundaries: int = 16,
    report: Callable[[str], None] = lambda _: None,
    kinds: tuple[str, ...] = (GRAZING, FOLD),
    on_boundary: Callable[[int, Boundary], None] | None = None,
    done: tuple[Boundary, ...] = (),
) -> MapBoundaries:
    """Seed lines at the scaled values ``seeds`` and the boundaries of ``kinds`` traced from them;
    ``on_boundary(index, boundary)`` as each is finished (to write it at once). done: boundaries
    an interrupted run traced (their starts are skipped as on them)."""
    box = (*omega_range, 0.0, family.axis.span)
    lines: list[SeedLine] = []
    boundaries: list[Boundary] = list(done)
    if done:
        report(f"resumed {len(done)} boundaries traced before")
    skipped, notes = 0, []
    with single_threaded_blas():
        for i, p in enumerate(seeds):
            line = seed_line(family, p, omega_range, doublings, seed_points)
            lines.append(line)
            report(
                f"seed line {i + 1}/{len(seeds)} at {family.axis.key} = {family.axis.physical(p):.6g}: "
                f"{len(line.period_one())} points, {len(line.folds())} folds, "
                f"{len(line.doublings())} period doublings"
            )
        if min(seeds) > 0.0:
            # the box's low edge as well, for the region labels only (no starts): below the
            # lowest seed line a label carried down from it crosses curves no seed line met
            edge = seed_line(family, 0.0, omega_range, doublings, seed_points)
            report(
                f"label line at {family.axis.key} = {family.axis.physical(0.0):.6g} (the box's low edge): "
                f"{len(edge.period_one())} points"
            )
        for line in lines:
            starts = (grazing_starts(family, line) if GRAZING in kinds else []) + (
                fold_starts(family, line) if FOLD in kinds else []
            )
            for start in starts:
                if len(boundaries) >= max_boundaries:
                    notes.append(f"boundary budget of {max_boundaries} reached: further starts skipped")
                    break
                same = [
                    b for b in boundaries if b.kind == start.kind and b.grazing_kind == start.grazing_kind
                ]
                if any(b.distance_to(float(start.y0[-1]), start.p) < SAME_CURVE for b in same):
                    skipped += 1
                    continue
                t0 = time.perf_counter()
                others = _joinable(family, same)
                boundary = _trace_start(family, start, box, options, others)
                if boundary is None:
                    notes.append(
                        f"{start.kind} start at Omega = {start.y0[-1]:.6g}, p = {start.p:.6g} failed"
                    )
                    continue
                boundaries.append(boundary)
                if on_boundary is not None:
                    on_boundary(len(boundaries) - 1, boundary)
                report(
                    f"boundary {len(boundaries)}: {boundary.label}, {len(boundary.omega)} points, "
                    f"{boundary.status} ({time.perf_counter() - t0:.1f} s)"
                    + (_meeting_text(boundary.meetings) if boundary.meetings else "")
                )
    if doublings:  # from the seed lines (the label line only labels)
        boundaries += doubling_curves(lines)
    if min(seeds) > 0.0:
        lines.append(edge)
    return MapBoundaries(tuple(lines), tuple(boundaries), skipped, tuple(dict.fromkeys(notes)))


def _meeting_text(meetings) -> str:
    cusps = sum(m.cusp for m in meetings)
    return f", {len(meetings)} turning point(s) in p, {cusps} cusp(s)"


def _joinable(family: DesignFamily, boundaries: list[Boundary]) -> tuple[np.ndarray, ...]:
    """States [y, p] of traced boundaries a new way may run onto; a fold's with v and -v (the
    null vector's sign is arbitrary, so one curve traced from two starts may carry either)."""
    out = []
    n = family.size
    for b in boundaries:
        if not b.states:
            continue
        states = np.column_stack([np.array(b.states), b.p])
        out.append(states)
        if b.kind == FOLD:
            flipped = states.copy()
            flipped[:, n : 2 * n] *= -1.0
            out.append(flipped)
    return tuple(out)


def _trace_start(
    family: DesignFamily, start: Start, box, options: ContinuationOptions, others: tuple[np.ndarray, ...] = ()
) -> Boundary | None:
    sign = 1.0
    if start.kind == GRAZING:
        from harness.hbm.augmented import flank_sign

        sign = flank_sign(family, start.y0[:-1], float(start.y0[-1]), start.p, start.mesh)
    system = _system(family, start, sign)
    first = correct(system, start.y0, start.p)
    if not first.converged:
        return None
    labels = {}
    if start.kind == GRAZING:
        mesh = family.reference.system.mesh_names[start.mesh]
        labels = {"grazing_kind": start.grazing_kind, "mesh": mesh, "sign": sign}
    tracer = Tracer(system, box, options, others)
    boundary, points = tracer.trace(first.x, start.p, start.kind, **labels)
    if not points:  # both ways failed at their first step: no curve (noted as a failed start)
        return None
    if start.kind == GRAZING:
        from harness.maps.leading import leading

        return replace(boundary, leading=leading(family, boundary))
    if start.kind == FOLD:
        from harness.hbm.augmented import fold_side
        from harness.maps.boundaries import boundary_from_points
        from harness.maps.cusps import is_cusp
        from harness.maps.reseed import continue_past_kinks

        points, ends, bridges = continue_past_kinks(family, tracer, points, list(boundary.ends))
        boundary = boundary_from_points(FOLD, points, ends, boundary.origin, bridges)
        sides = _monotone_majority(
            np.array([fold_side(family, pt.x, pt.lam) for pt in points]),
            np.array([pt.tangent[-1] for pt in points]),
        )
        meetings = fold_meetings(system, points, options, partial(is_cusp, family))
        boundary = replace(boundary, meetings=meetings, sides=sides)
    return boundary


def _monotone_majority(sides: np.ndarray, dp: np.ndarray) -> np.ndarray:
    """The side per run of points along which p is monotone, by majority: along such a run the
    curve is a graph Omega(p) and its double-valued side cannot change (it changes only where the
    curve turns in p); a majority rides over single points where the curvature estimate is
    unreliable (a contact switch at the fold point)."""
    out = sides.copy()
    cut = np.nonzero(np.sign(dp[1:]) != np.sign(dp[:-1]))[0] + 1
    for run in np.split(np.arange(sides.size), cut):
        if run.size:
            out[run] = 1.0 if sides[run].sum() >= 0 else -1.0
    return out


def system_of(family: DesignFamily, boundary: Boundary):
    """The augmented system a traced grazing or fold boundary solves."""
    if boundary.kind == FOLD:
        return FoldSystem(family)
    if boundary.kind != GRAZING:
        raise ValueError(f"a {boundary.kind} curve has no augmented system")
    mesh = family.reference.system.mesh_names.index(boundary.mesh)
    return GrazingSystem(family, mesh, boundary.grazing_kind, boundary.sign)


def doubling_curves(lines: list[SeedLine]) -> list[Boundary]:
    """Period-doubling curves: the doublings of neighbouring seed lines joined in p order when
    their Omega differs by less than DOUBLING_LINK."""
    ordered = sorted(lines, key=lambda line: line.p)
    chains: list[list[tuple[float, float]]] = []
    for line in ordered:
        for omega in line.doublings():
            ends = [c for c in chains if c[-1][1] < line.p and abs(c[-1][0] - omega) < DOUBLING_LINK]
            if ends:
                min(ends, key=lambda c: abs(c[-1][0] - omega)).append((omega, line.p))
            else:
                chains.append([(omega, line.p)])
    out = []
    for c in chains:
        om, p = np.array([q[0] for q in c]), np.array([q[1] for q in c])
        arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(om), np.diff(p)))])
        origin = (float(p[0]), float(om[0]))
        ends = (("family", f"{len(c)} seed lines"),)
        out.append(Boundary(PERIOD_DOUBLING, om, p, arc, "family", ends, origin))
    return out
