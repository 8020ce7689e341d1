"""Pseudo-arclength continuation and natural-parameter sweeps of R(x, lam) = 0.

Mechanics-free: it sees only a Problem (``problem.py``). Unknowns and parameter are expected
in the problem's scaled units (order one), so the arclength weights both alike.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from harness.hbm.newton import CONVERGED, solve
from harness.hbm.options import ContinuationOptions, NewtonOptions, check_range
from harness.hbm.problem import Problem

# Branch end states.
REACHED_END = "reached_end"
MIN_STEP = "min_step"  # corrector failed at the minimum step: the branch ends there
MAX_POINTS = "max_points"
MAX_ARCLENGTH = "max_arclength"
CLOSED = "closed"  # the branch came back to its start (an isola, or a loop through images)
REJOINED = "rejoined"  # a symmetry-breaking branch returned to the symmetric solutions
START_FAILED = "start_failed"
RUNNING = "running"


@dataclass(frozen=True, eq=False)
class Point:
    """One solution attempt. x: scaled unknowns. lam: parameter. converged: Newton converged.
    iterations: corrector iterations. residual_norm: max-norm of the scaled residual.
    status / message: the corrector's. tangent: unit tangent in (x, lam) (continuation only).
    arclength: cumulative arclength along the branch (continuation only)."""

    x: np.ndarray
    lam: float
    converged: bool
    iterations: int
    residual_norm: float
    status: str = CONVERGED
    message: str = ""
    tangent: np.ndarray | None = None
    arclength: float = float("nan")


def _natural(problem: Problem, lam: float) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
    def fun(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        lin = problem.linearise(x, lam)
        return lin.residual, lin.jacobian

    return fun


def correct(problem: Problem, x0: np.ndarray, lam: float, options: NewtonOptions = NewtonOptions()) -> Point:
    """Solve R(x, lam) = 0 at fixed lam from x0."""
    res = solve(_natural(problem, lam), x0, options)
    return Point(res.x, lam, res.converged, res.iterations, res.residual_norm, res.status, res.message)


def tangent(problem: Problem, x: np.ndarray, lam: float, previous: np.ndarray) -> np.ndarray:
    """Unit null vector of [dR/dx, dR/dlam], oriented along ``previous`` (t . previous > 0)."""
    lin = problem.linearise(x, lam)
    aug = np.vstack([np.column_stack([lin.jacobian, lin.parameter_derivative]), previous])
    rhs = np.zeros(aug.shape[0])
    rhs[-1] = 1.0
    t = np.linalg.solve(aug, rhs)
    return t / np.linalg.norm(t)


def correct_on_hyperplane(
    problem: Problem, z: np.ndarray, t: np.ndarray, ds: float, options: NewtonOptions = NewtonOptions()
) -> tuple[np.ndarray, int, float, np.ndarray] | None:
    """Pseudo-arclength corrector: Newton on R(x, lam) = 0, t . (z' - z - ds t) = 0 from the
    predictor z + ds t (z = [x, lam]). Returns the solution, the iterations, the residual norm and
    the new unit tangent (oriented along t), or None if Newton fails."""
    pred = z + ds * t

    def fun(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        lin = problem.linearise(y[:-1], y[-1])
        r = np.append(lin.residual, t @ (y - pred))
        jac = np.vstack([np.column_stack([lin.jacobian, lin.parameter_derivative]), t])
        return r, jac

    res = solve(fun, pred, options)
    if not res.converged:
        return None
    # the last bordered Jacobian [dR/dx, dR/dlam; t] is at the solution: its solve with e_n
    # is the new tangent (oriented along t), so no extra evaluation of the model is needed
    rhs = np.zeros(z.size)
    rhs[-1] = 1.0
    try:
        if res.jacobian is None:  # Broyden keeps no Jacobian
            raise np.linalg.LinAlgError
        t_new = np.linalg.solve(res.jacobian, rhs)
    except np.linalg.LinAlgError:
        t_new = tangent(problem, res.x[:-1], res.x[-1], t)
    return res.x, res.iterations, res.residual_norm, t_new / np.linalg.norm(t_new)


class Arclength:
    """Pseudo-arclength continuation as an iterator of converged Points.

    Starts by correcting (x0, lam0) at fixed lam0, then steps along the tangent (initially
    towards increasing lam for direction = +1). The step adapts to the corrector's iteration
    count; a failed corrector halves it, and failure at ``min_step`` ends the branch with
    status MIN_STEP (that point is never yielded). When lam leaves [lam_min, lam_max] the
    branch is closed with a point corrected exactly at the bound (status REACHED_END).
    After iteration, ``status`` and ``message`` say why it ended.

    start_tangent: begin along this direction in (x, lam) instead of the tangent at the start,
        from a start that is already a solution (it is not corrected again): a branch switch.
    equivalents: points (x) that stand for the same solution as the start, e.g. its time
        shifts; coming back to the start or one of them ends the branch with status CLOSED.
    symmetry_breaking: maps x to the part that breaks a symmetry (e.g. the subharmonics of a
        period-n solution). When its projection on the start's part changes sign, the branch has
        passed through a symmetric solution and ends there with status REJOINED.
    """

    def __init__(
        self,
        problem: Problem,
        x0: np.ndarray,
        lam0: float,
        lam_range: tuple[float, float],
        options: ContinuationOptions = ContinuationOptions(),
        direction: int = 1,
        start_tangent: np.ndarray | None = None,
        equivalents: Sequence[np.ndarray] = (),
        symmetry_breaking: Callable[[np.ndarray], np.ndarray] | None = None,
    ) -> None:
        if not lam_range[0] < lam_range[1]:
            check_range(*lam_range)
        if direction not in (1, -1):
            raise ValueError(f"direction must be +1 or -1, got {direction}")
        self.problem = problem
        self.x0 = np.asarray(x0, dtype=float)
        self.lam0 = float(lam0)
        self.lam_range = lam_range
        self.options = options
        self.direction = direction
        self.start_tangent = None if start_tangent is None else np.asarray(start_tangent, dtype=float)
        self.equivalents = [np.asarray(e, dtype=float) for e in equivalents]
        self.symmetry_breaking = symmetry_breaking
        self.status = RUNNING
        self.message = ""
        self.last_step: tuple[np.ndarray, np.ndarray] | None = None

    def _end(self, status: str, message: str) -> None:
        self.status, self.message = status, message

    def _start(self) -> tuple[Point | None, np.ndarray]:
        p, opt = self.problem, self.options
        if self.start_tangent is not None:
            t = self.start_tangent / np.linalg.norm(self.start_tangent)
            return Point(self.x0.copy(), self.lam0, True, 0, 0.0, tangent=t, arclength=0.0), t
        # the start may be far from the branch (a static guess): allow a full Newton budget
        start_opt = dataclasses.replace(opt.newton, max_iterations=max(30, opt.newton.max_iterations))
        start = correct(p, self.x0, self.lam0, start_opt)
        if not start.converged:
            self._end(START_FAILED, f"start point at lam = {self.lam0:g}: {start.message}")
            return None, np.zeros(0)
        seed = np.zeros(p.size + 1)
        seed[-1] = self.direction
        t = tangent(p, start.x, start.lam, seed)
        pt = Point(start.x, start.lam, True, start.iterations, start.residual_norm, tangent=t, arclength=0.0)
        return pt, t

    def __iter__(self) -> Iterator[Point]:
        opt, p = self.options, self.problem
        lo, hi = self.lam_range
        start, t = self._start()
        if start is None:
            return
        z = np.append(start.x, start.lam)
        s = 0.0
        yield start
        starts = [z] + [np.append(e, start.lam) for e in self.equivalents]
        breaking = self._breaking_reference(start)
        ds = opt.step
        count = 1
        while True:
            if count >= opt.max_points:
                self._end(MAX_POINTS, f"stopped after {count} points")
                return
            if s >= opt.max_arclength:
                self._end(MAX_ARCLENGTH, f"stopped after arclength {s:.6g}")
                return
            # a flat stretch of the curve must still be sampled in lam
            ds = min(ds, opt.max_parameter_step / max(abs(t[-1]), 1e-12))
            res = correct_on_hyperplane(p, z, t, ds, opt.newton)
            if res is None:
                ds *= 0.5
                if ds < opt.min_step:
                    self._end(
                        MIN_STEP,
                        f"corrector failed at the minimum step {opt.min_step:g} after lam = {z[-1]:.6g}",
                    )
                    return
                continue
            z_new, iters, norm, t_new = res
            angle = float(np.arccos(np.clip(t_new @ t, -1.0, 1.0)))
            if angle > 3.0 * opt.target_angle and ds > opt.min_step:
                # turned too far in one step: a fold pair or a branch jump may hide in it
                ds = max(0.5 * ds, opt.min_step)
                continue
            lam_new = z_new[-1]
            if not lo <= lam_new <= hi:
                bound = hi if lam_new > hi else lo
                yield from self._close(z, z_new, bound, s)
                return
            step = float(np.linalg.norm(z_new - z))
            if s > 2.0 * step and _passes_near(z, z_new, starts):
                self.last_step = (z, z_new)
                self._end(CLOSED, f"the branch closed on itself at lam = {lam_new:.6g} (arclength {s:.6g})")
                return
            if breaking is not None and float(breaking @ self.symmetry_breaking(z_new[:-1])) < 0:
                self.last_step = (z, z_new)
                self._end(REJOINED, f"returned to the symmetric solutions near lam = {lam_new:.6g}")
                return
            s += step
            z, t = z_new, t_new
            count += 1
            yield Point(z[:-1].copy(), float(z[-1]), True, iters, norm, tangent=t, arclength=s)
            grow = min(opt.target_iterations / max(iters, 1), opt.target_angle / max(angle, 1e-9))
            ds = float(np.clip(ds * np.clip(grow, 0.5, 2.0), opt.min_step, opt.max_step))

    def _breaking_reference(self, start: Point) -> np.ndarray | None:
        """The start's symmetry-breaking part (or the start tangent's, at a branch point)."""
        if self.symmetry_breaking is None:
            return None
        ref = self.symmetry_breaking(start.x)
        if not np.any(ref) and start.tangent is not None:
            ref = self.symmetry_breaking(start.tangent[:-1])
        norm = float(np.linalg.norm(ref))
        return ref / norm if norm > 0 else None

    def _close(self, z: np.ndarray, z_new: np.ndarray, bound: float, s: float) -> Iterator[Point]:
        """Correct at lam = bound from the secant interpolation between z and z_new."""
        frac = (bound - z[-1]) / (z_new[-1] - z[-1])
        guess = z[:-1] + frac * (z_new[:-1] - z[:-1])
        end = correct(self.problem, guess, bound, self.options.newton)
        if end.converged:
            s += float(np.linalg.norm(np.append(end.x, bound) - z))
            t = tangent(self.problem, end.x, bound, z_new - z)
            yield Point(end.x, bound, True, end.iterations, end.residual_norm, tangent=t, arclength=s)
            self._end(REACHED_END, f"reached lam = {bound:g}")
        else:
            self._end(REACHED_END, f"left the range at lam = {z_new[-1]:.6g}; the bound: {end.message}")


def _passes_near(z: np.ndarray, z_new: np.ndarray, targets: Sequence[np.ndarray]) -> bool:
    """Whether the step from z to z_new passes within a quarter of its length of a target."""
    seg = z_new - z
    length2 = float(seg @ seg)
    for target in targets:
        f = float(np.clip((target - z) @ seg / length2, 0.0, 1.0)) if length2 > 0 else 0.0
        if np.linalg.norm(z + f * seg - target) <= 0.25 * np.sqrt(length2):
            return True
    return False


def iter_sweep(
    problem: Problem,
    x0: np.ndarray,
    lams: Sequence[float],
    options: NewtonOptions = NewtonOptions(),
    fallback: Callable[[float], np.ndarray] | None = None,
    jump: ContinuationOptions | None = None,
    accept: Callable[[np.ndarray, float], bool] | None = None,
) -> Iterator[Point]:
    """Natural-parameter stepping through ``lams`` in the given order, each solve warm-started
    from the last converged solution (what a slow physical sweep follows, jumps included).

    When Newton fails (typically just past a fold, where the warm start is far from the branch
    the motion jumps to), ``fallback(lam)`` is tried as a second guess, then, if ``jump`` is
    given, the jump is made by arclength continuation from the last converged point to the
    first later crossing of lam that ``accept(x, lam)`` admits (e.g. a stable one). A point
    that still fails is yielded with converged = False and its status."""
    x = np.asarray(x0, dtype=float)
    last: tuple[np.ndarray, float] | None = None
    span = (float(np.min(lams)), float(np.max(lams)))
    for lam in lams:
        lam = float(lam)
        pt = correct(problem, x, lam, options)
        if not pt.converged and fallback is not None:
            retry = correct(problem, fallback(lam), lam, options)
            pt = retry if retry.converged else pt
        if not pt.converged and jump is not None and last is not None:
            pt = _jump(problem, last, lam, span, jump, accept) or pt
        if pt.converged:
            x = pt.x
            last = (pt.x, lam)
        yield pt


def _jump(
    problem: Problem,
    last: tuple[np.ndarray, float],
    lam: float,
    span: tuple[float, float],
    options: ContinuationOptions,
    accept: Callable[[np.ndarray, float], bool] | None,
) -> Point | None:
    x_last, lam_last = last
    width = span[1] - span[0]
    lo, hi = span[0] - 0.05 * width, span[1] + 0.05 * width
    cont = Arclength(problem, x_last, lam_last, (lo, hi), options, 1 if lam > lam_last else -1)
    prev = None
    for cur in cont:
        if prev is not None and (prev.lam - lam) * (cur.lam - lam) <= 0 and prev.lam != cur.lam:
            frac = (lam - prev.lam) / (cur.lam - prev.lam)
            pt = correct(problem, prev.x + frac * (cur.x - prev.x), lam, options.newton)
            if pt.converged and not np.allclose(pt.x, x_last) and (accept is None or accept(pt.x, lam)):
                return dataclasses.replace(pt, message="reached by continuation (jump)")
        prev = cur
    return None


def localise_on_arclength(
    problem: Problem,
    before: Point,
    after: Point,
    indicator: Callable[[np.ndarray, np.ndarray], float],
    options: ContinuationOptions = ContinuationOptions(),
    iterations: int = 30,
    tolerance: float = 1e-10,
) -> Point:
    """The branch point between ``before`` and ``after`` where ``indicator(z, tangent)`` (z = [x,
    lam]) changes sign: regula falsi (Illinois variant) on the arclength step s from ``before``,
    each trial corrected on the pseudo-arclength hyperplane. A failed corrector counts as the
    far side (it fails beyond a fold). Returns the end point with the smaller |indicator| when
    the ends do not bracket a sign change."""
    z0 = np.append(before.x, before.lam)
    t0 = before.tangent
    lo, f_lo = 0.0, indicator(z0, t0)
    hi = float(t0 @ (np.append(after.x, after.lam) - z0))  # ``after`` in the same coordinate
    f_hi = indicator(np.append(after.x, after.lam), after.tangent)
    best = after if abs(f_hi) < abs(f_lo) else before
    if not (hi > 0 and math.isfinite(f_lo) and math.isfinite(f_hi) and f_lo * f_hi < 0):
        return best
    side = 0
    for _ in range(iterations):
        mid = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        if not lo < mid < hi:
            mid = 0.5 * (lo + hi)
        res = correct_on_hyperplane(problem, z0, t0, mid, options.newton)
        if res is None:
            hi, side = mid, 0
            continue
        z, iters, norm, t = res
        f = indicator(z, t)
        best = Point(z[:-1].copy(), float(z[-1]), True, iters, norm, tangent=t)
        if not math.isfinite(f) or abs(f) < tolerance or hi - lo < 1e-12 * (1.0 + np.linalg.norm(z0)):
            break
        if f * f_lo > 0:
            lo, f_lo = mid, f
            f_hi *= 0.5 if side == -1 else 1.0  # Illinois: halve the stale end's value
            side = -1
        else:
            hi, f_hi = mid, f
            f_lo *= 0.5 if side == 1 else 1.0
            side = 1
    return best


def refine_fold(
    problem: Problem,
    before: Point,
    after: Point,
    options: ContinuationOptions = ContinuationOptions(),
    iterations: int = 30,
) -> float:
    """The parameter of the turning point between two branch points whose tangents have opposite
    dlam/ds. lam is quadratic in s at a fold, so a few regula-falsi steps give lam to near
    machine precision (bisection needed ~30 correctors per fold)."""
    return localise_on_arclength(problem, before, after, lambda z, t: float(t[-1]), options, iterations).lam
