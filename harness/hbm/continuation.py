"""Pseudo-arclength continuation and natural-parameter sweeps of R(x, lam) = 0.

Mechanics-free: it sees only a Problem (``problem.py``). Unknowns and parameter are expected
in the problem's scaled units (order one), so the arclength weights both alike.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from .newton import CONVERGED, solve
from .options import ContinuationOptions, NewtonOptions, check_range
from .problem import Problem

# Branch end states.
REACHED_END = "reached_end"
MIN_STEP = "min_step"  # corrector failed at the minimum step: the branch ends there
MAX_POINTS = "max_points"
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


class Arclength:
    """Pseudo-arclength continuation as an iterator of converged Points.

    Starts by correcting (x0, lam0) at fixed lam0, then steps along the tangent (initially
    towards increasing lam for direction = +1). The step adapts to the corrector's iteration
    count; a failed corrector halves it, and failure at ``min_step`` ends the branch with
    status MIN_STEP (that point is never yielded). When lam leaves [lam_min, lam_max] the
    branch is closed with a point corrected exactly at the bound (status REACHED_END).
    After iteration, ``status`` and ``message`` say why it ended.
    """

    def __init__(
        self, problem: Problem, x0: np.ndarray, lam0: float, lam_range: tuple[float, float],
        options: ContinuationOptions = ContinuationOptions(), direction: int = 1,
    ) -> None:  # fmt: skip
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
        self.status = RUNNING
        self.message = ""

    def _end(self, status: str, message: str) -> None:
        self.status, self.message = status, message

    def __iter__(self) -> Iterator[Point]:
        opt, p = self.options, self.problem
        lo, hi = self.lam_range
        # the start may be far from the branch (a static guess): allow a full Newton budget
        start_opt = dataclasses.replace(opt.newton, max_iterations=max(30, opt.newton.max_iterations))
        start = correct(p, self.x0, self.lam0, start_opt)
        if not start.converged:
            self._end(START_FAILED, f"start point at lam = {self.lam0:g}: {start.message}")
            return
        n = p.size
        seed = np.zeros(n + 1)
        seed[-1] = self.direction
        t = tangent(p, start.x, start.lam, seed)
        z = np.append(start.x, start.lam)
        s = 0.0
        yield Point(start.x, start.lam, True, start.iterations, start.residual_norm, tangent=t, arclength=s)
        ds = opt.step
        count = 1
        while True:
            if count >= opt.max_points:
                self._end(MAX_POINTS, f"stopped after {count} points")
                return
            # a flat stretch of the curve must still be sampled in lam
            ds = min(ds, opt.max_parameter_step / max(abs(t[-1]), 1e-12))
            res = self._corrector(z, t, ds)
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
            s += float(np.linalg.norm(z_new - z))
            z, t = z_new, t_new
            count += 1
            yield Point(z[:-1].copy(), float(z[-1]), True, iters, norm, tangent=t, arclength=s)
            grow = min(opt.target_iterations / max(iters, 1), opt.target_angle / max(angle, 1e-9))
            ds = float(np.clip(ds * np.clip(grow, 0.5, 2.0), opt.min_step, opt.max_step))

    def _corrector(
        self, z: np.ndarray, t: np.ndarray, ds: float
    ) -> tuple[np.ndarray, int, float, np.ndarray] | None:
        """Newton on the pseudo-arclength hyperplane from the predictor z + ds t. Returns the
        solution, iterations, residual norm and the new unit tangent, or None on failure."""
        pred = z + ds * t
        p = self.problem

        def fun(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            lin = p.linearise(y[:-1], y[-1])
            r = np.append(lin.residual, t @ (y - pred))
            jac = np.vstack([np.column_stack([lin.jacobian, lin.parameter_derivative]), t])
            return r, jac

        res = solve(fun, pred, self.options.newton)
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
            t_new = tangent(p, res.x[:-1], res.x[-1], t)
        return res.x, res.iterations, res.residual_norm, t_new / np.linalg.norm(t_new)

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


def iter_sweep(
    problem: Problem, x0: np.ndarray, lams: Sequence[float], options: NewtonOptions = NewtonOptions(),
    fallback: Callable[[float], np.ndarray] | None = None, jump: ContinuationOptions | None = None,
    accept: Callable[[np.ndarray, float], bool] | None = None,
) -> Iterator[Point]:  # fmt: skip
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
    problem: Problem, last: tuple[np.ndarray, float], lam: float, span: tuple[float, float],
    options: ContinuationOptions, accept: Callable[[np.ndarray, float], bool] | None,
) -> Point | None:  # fmt: skip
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


def sweep(
    problem: Problem, x0: np.ndarray, lams: Sequence[float], options: NewtonOptions = NewtonOptions(),
    fallback: Callable[[float], np.ndarray] | None = None, jump: ContinuationOptions | None = None,
    accept: Callable[[np.ndarray, float], bool] | None = None,
) -> list[Point]:  # fmt: skip
    """``iter_sweep`` collected into a list."""
    return list(iter_sweep(problem, x0, lams, options, fallback, jump, accept))


def refine_fold(
    problem: Problem, before: Point, after: Point, options: ContinuationOptions = ContinuationOptions(),
    iterations: int = 30,
) -> float:  # fmt: skip
    """Localise a turning point between two branch points whose tangents have opposite
    dlam/ds: regula falsi (Illinois variant) on dlam/ds as a function of the arclength step s
    from ``before``, each trial corrected on the pseudo-arclength hyperplane. lam is quadratic
    in s at a fold, so a few iterations give lam to near machine precision; bisection needed
    ~30 correctors per fold, which on a branch with hundreds of folds dominated the run."""
    z0 = np.append(before.x, before.lam)
    t0 = before.tangent
    lo, f_lo = 0.0, float(t0[-1])
    hi = float(t0 @ (np.append(after.x, after.lam) - z0))  # ``after`` in the same coordinate
    f_hi = float(after.tangent[-1])
    best = after.lam if abs(f_hi) < abs(f_lo) else before.lam
    if not (hi > 0 and f_lo * f_hi < 0):
        return float(best)
    dummy = Arclength(problem, before.x, before.lam, (-np.inf, np.inf), options)
    side = 0
    for _ in range(iterations):
        mid = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        if not lo < mid < hi:
            mid = 0.5 * (lo + hi)
        res = dummy._corrector(z0, t0, mid)
        if res is None:
            hi, side = mid, 0  # the corrector fails beyond the fold: treat as the far side
            continue
        z, t = res[0], res[3]
        f = float(t[-1])
        best = float(z[-1])
        if abs(f) < 1e-10 or hi - lo < 1e-12 * (1.0 + np.linalg.norm(z0)):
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
