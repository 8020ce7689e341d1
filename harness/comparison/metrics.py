"""Metrics of an FMU sweep against the harmonic-balance reference, built to say no.

- Amplitude error: every robust steady FMU point against the harmonic-balance solution of the same
  period corrected from that point's own state (its projection), relative to the HBM amplitude
  or, where that is smaller (an antiresonance), to ``amplitude_floor``.
- Jumps: consecutive sweep points whose amplitudes differ by more than ``jump_relative`` of the
  larger (and ``jump_absolute``) where the sweep leaves a hysteresis: before the jump the other
  sweep direction found a different amplitude, after it the same (a steep flank of a branch,
  single-valued or inside the hysteresis, is no jump). Each is matched,
  one to one, to a fold on the branch the sweep was on before the jump, lying between the two
  sweep points (so within one sweep step). A jump without such a fold is unmatched; so is a fold
  that ends a stable piece the sweep was on without a jump there (an unmatched stable-branch
  end). A jump from a point that is not steady has no branch to leave: it is listed apart, as a
  change of attractor.
- Coexisting attractors: aperiodic FMU points where a stable HBM solution exists.

Counts are taken over robust points only: a point whose label is fragile (it flips with the last
bits of the run, ``SweepPoint.fragile``), and a jump from or to one, is listed and counted apart.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from harness.comparison.types import APERIODIC, NOT_SETTLED, HbmBranch, HbmReference, SweepPoint


@dataclass(frozen=True)
class MetricOptions:
    """jump_relative / jump_absolute: a change of amplitude between neighbouring sweep points
    larger than both jump_relative x the larger amplitude and jump_absolute (b_d) is a jump, if
    the sweep directions differ (by more than hysteresis_relative x the larger amplitude plus
    hysteresis_absolute, b_d) before it and agree after it. amplitude_floor: smallest amplitude
    (b_d) a relative error is taken against (1e-3 b_d is 50 nm for b_d = 50 um, the size of the
    sweeps' steady-state tolerance)."""

    amplitude_floor: float = 1e-3
    jump_relative: float = 0.2
    jump_absolute: float = 0.02
    hysteresis_relative: float = 0.05
    hysteresis_absolute: float = 0.005


def solutions_at(branches: tuple[HbmBranch, ...], omega: float) -> list[dict[str, Any]]:
    """Every HBM solution at ``omega``, linearly interpolated on each branch piece that brackets
    it: amplitude, stable (only if both neighbours are), period and branch."""
    out = []
    for b in branches:
        pts = b.points
        for p, q in zip(pts, pts[1:]):
            lo, hi = sorted((p.omega, q.omega))
            if lo <= omega <= hi and hi > lo:
                f = (omega - p.omega) / (q.omega - p.omega)
                out.append(
                    {
                        "amplitude": p.amplitude + f * (q.amplitude - p.amplitude),
                        "stable": bool(p.stable and q.stable),
                        "period": b.period,
                        "branch": b.index,
                    }
                )
    return out


def sweep_jumps(
    points: list[SweepPoint], options: MetricOptions, other: list[SweepPoint] | None = None
) -> list[tuple[SweepPoint, SweepPoint]]:
    """Neighbouring points of one sweep direction (in sweep order) with an amplitude jump that
    leaves a hysteresis: before it the ``other`` direction found a different amplitude, after it
    the same one (the sweep fell onto the branch the other direction was on). Without ``other``
    every large change counts."""
    there = {round(p.omega, 9): p.amplitude for p in other or []}

    def differs(p: SweepPoint) -> bool:
        q = there.get(round(p.omega, 9))
        if q is None:
            return False
        tol = options.hysteresis_relative * max(p.amplitude, q) + options.hysteresis_absolute
        return abs(p.amplitude - q) > tol

    out = []
    for a, b in zip(points, points[1:]):
        change = abs(b.amplitude - a.amplitude)
        big = change > options.jump_absolute and change > options.jump_relative * max(
            a.amplitude, b.amplitude
        )
        if big and (other is None or (differs(a) and not differs(b))):
            out.append((a, b))
    return out


def compare(
    sweeps: dict[str, list[SweepPoint]], reference: HbmReference, options: MetricOptions = MetricOptions()
) -> dict[str, Any]:
    """The metrics as JSON-able data (see the module docstring)."""
    errors = []
    steady = [p for pts in sweeps.values() for p in pts if p.steady and not p.fragile]
    for p in steady:
        proj = reference.projection(p.direction, p.index)
        if proj is None or not proj.converged:
            continue
        errors.append(
            {
                "direction": p.direction,
                "omega": p.omega,
                "period": p.order,
                "fmu": p.amplitude,
                "hbm": proj.amplitude,
                "branch": proj.branch,
                "relative": abs(p.amplitude - proj.amplitude)
                / max(abs(proj.amplitude), options.amplitude_floor),
            }
        )
    jumps, unsteady, used = [], [], set()
    for direction, pts in sweeps.items():
        others = [q for d, q in sweeps.items() if d != direction]
        for a, b in sweep_jumps(pts, options, others[0] if others else None):
            if a.steady:
                jumps.append(
                    _match_jump(direction, a, b, reference, used) | {"fragile": a.fragile or b.fragile}
                )
            else:  # no branch to leave: a change of attractor, not a fold jump
                unsteady.append(
                    {
                        "direction": direction,
                        "omega_from": a.omega,
                        "omega_to": b.omega,
                        "status_from": a.status,
                        "amplitude_from": a.amplitude,
                        "amplitude_to": b.amplitude,
                    }
                )
    ends = []
    for direction, pts in sweeps.items():
        ends += _crossed_folds(
            direction, pts, reference, {(j["direction"], j["omega_from"]) for j in jumps}, options
        )
    coexisting = []
    for pts in sweeps.values():
        for p in pts:
            if p.status == APERIODIC:
                stable = [s for s in solutions_at(reference.branches, p.omega) if s["stable"]]
                if stable:
                    coexisting.append(
                        {
                            "direction": p.direction,
                            "omega": p.omega,
                            "fmu": p.amplitude,
                            "stable_hbm": [s["amplitude"] for s in stable],
                            "fragile": p.fragile,
                        }
                    )
    rel = np.array([e["relative"] for e in errors])
    every = [p for pts in sweeps.values() for p in pts]
    robust_jumps = [j for j in jumps if not j["fragile"]]
    return {
        "hbm": {
            "harmonics": reference.harmonics,
            "branches": len(reference.branches),
            "periods": sorted({b.period for b in reference.branches}),
            **reference.work,
        },
        "points": {
            "all": len(every),
            "steady": len(steady),
            "steady_with_hbm": len(errors),
            "not_settled": sum(p.status == NOT_SETTLED and not p.fragile for p in every),
            "aperiodic": sum(p.status == APERIODIC and not p.fragile for p in every),
            "fragile": sum(p.fragile for p in every),
            "fragile_steady": sum(p.steady and p.fragile for p in every),
        },
        "amplitude_error": {
            "median_relative": float(np.median(rel)) if rel.size else math.nan,
            "max_relative": float(rel.max()) if rel.size else math.nan,
            "points": errors,
        },
        "jumps": robust_jumps,
        "unmatched_jumps": sum(j["matched_fold"] is None for j in robust_jumps),
        "fragile_jumps": [j for j in jumps if j["fragile"]],
        "jumps_from_unsteady_motion": unsteady,
        "unmatched_branch_ends": ends,
        "aperiodic_with_stable_hbm": {
            "count": sum(not c["fragile"] for c in coexisting),
            "fragile": sum(c["fragile"] for c in coexisting),
            "points": coexisting,
        },
        "options": asdict(options),
    }


def _match_jump(
    direction: str, a: SweepPoint, b: SweepPoint, reference: HbmReference, used: set[tuple[int, float]]
) -> dict[str, Any]:
    """A jump and the fold it is matched to (None with a reason if there is none)."""
    out = {
        "direction": direction,
        "omega_from": a.omega,
        "omega_to": b.omega,
        "amplitude_from": a.amplitude,
        "amplitude_to": b.amplitude,
        "matched_fold": None,
        "branch": None,
        "reason": "",
    }
    proj = reference.projection(direction, a.index) if a.steady else None
    if proj is None or proj.branch is None:
        out["reason"] = (
            "no HBM branch before the jump (the point before it is not steady)"
            if not a.steady
            else ("the steady point before the jump has no HBM branch")
        )
        return out
    out["branch"] = proj.branch
    lo, hi = sorted((a.omega, b.omega))
    folds = [
        f
        for f in reference.branch(proj.branch).folds
        if lo <= f.omega <= hi and (proj.branch, f.omega) not in used
    ]
    if not folds:
        out["reason"] = f"no fold of branch {proj.branch} between Omega {lo:g} and {hi:g}"
        return out
    # the fold the sweep reaches first: nearest along the branch to the point before the jump
    fold = min(folds, key=lambda f: abs(f.arclength - proj.arclength))
    used.add((proj.branch, fold.omega))
    out["matched_fold"] = fold.omega
    return out


def _crossed_folds(
    direction: str,
    points: list[SweepPoint],
    reference: HbmReference,
    jumped: set[tuple[str, float]],
    options: MetricOptions,
) -> list[dict[str, Any]]:
    """Folds that end a stable piece the sweep was on without the sweep jumping: two neighbouring
    steady points sit, stable, on one branch, and a fold between them along the branch lies
    outside their Omega interval, so the sweep left the piece before it ended. (A loop of folds
    narrower than the sweep step, lying inside the interval, can be stepped over unnoticed.)"""
    out = []
    for a, b in zip(points, points[1:]):
        if not (a.steady and b.steady) or a.fragile or b.fragile or (direction, a.omega) in jumped:
            continue
        pa, pb = reference.projection(direction, a.index), reference.projection(direction, b.index)
        if (
            pa is None
            or pb is None
            or pa.branch is None
            or pa.branch != pb.branch
            or not (pa.stable and pb.stable)
        ):
            continue
        s_lo, s_hi = sorted((pa.arclength, pb.arclength))
        om_lo, om_hi = sorted((a.omega, b.omega))
        tol = 1e-9 * max(1.0, om_hi)
        for f in reference.branch(pa.branch).folds:
            if s_lo < f.arclength < s_hi and not om_lo - tol <= f.omega <= om_hi + tol:
                out.append(
                    {
                        "direction": direction,
                        "omega": f.omega,
                        "branch": pa.branch,
                        "between": [a.omega, b.omega],
                    }
                )
    return out
