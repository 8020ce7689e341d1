"""Corrector: Newton's method with the analytic Jacobian, or the paper's single-rank inverse
Broyden update (one analytic Jacobian, then rank-one updates of its inverse)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from harness.hbm.options import NewtonOptions

#: fun(x) -> (residual, jacobian)
System = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]

CONVERGED = "converged"
MAX_ITERATIONS = "max_iterations"
SINGULAR = "singular_jacobian"
NONFINITE = "nonfinite"


@dataclass(frozen=True, eq=False)
class NewtonResult:
    """x: last iterate. converged: residual and step below tolerance. iterations: count.
    residual_norm: max-norm of the last residual (scaled units). status / message: why it stopped.
    jacobian: the last analytic Jacobian evaluated (None for Broyden)."""

    x: np.ndarray
    converged: bool
    iterations: int
    residual_norm: float
    status: str
    message: str
    jacobian: np.ndarray | None = None


def solve(fun: System, x0: np.ndarray, options: NewtonOptions = NewtonOptions()) -> NewtonResult:
    """Solve fun(x)[0] = 0 from ``x0`` by ``options.method`` ('newton' or 'broyden')."""
    if options.method == "broyden":
        return _broyden(fun, x0, options)
    x = np.array(x0, dtype=float, copy=True)
    r, jac = fun(x)
    norm = float(np.abs(r).max()) if r.size else 0.0
    for it in range(1, options.max_iterations + 1):
        if not np.all(np.isfinite(r)):
            return NewtonResult(x, False, it - 1, np.inf, NONFINITE, "non-finite residual")
        try:
            step = np.linalg.solve(jac, -r)
        except np.linalg.LinAlgError:
            return NewtonResult(x, False, it - 1, norm, SINGULAR, "singular Jacobian", jac)
        step = _limit(step, x, options.max_step)
        x, r, jac, step = _line_search(fun, x, r, jac, step, options.line_search)
        norm = float(np.abs(r).max())
        if norm <= options.tolerance and np.abs(step).max() <= options.step_tolerance * (
            1.0 + np.abs(x).max()
        ):
            return NewtonResult(x, True, it, norm, CONVERGED, "converged", jac)
    return NewtonResult(
        x,
        False,
        options.max_iterations,
        norm,
        MAX_ITERATIONS,
        f"no convergence in {options.max_iterations} iterations (|R| = {norm:.3g})",
        jac,
    )


def _line_search(
    fun: System, x: np.ndarray, r: np.ndarray, jac: np.ndarray, step: np.ndarray, tries: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Backtracking on |R|_2: halve the step up to ``tries`` times until the residual drops.
    A piecewise-linear residual (contact on/off) makes full steps cycle far from a solution.
    If no fraction reduces the residual, the full step is taken (non-monotone escape from a
    local minimum of |R|, where tiny steps would stall)."""
    base = float(r @ r)
    full = None
    alpha = 1.0
    for _ in range(tries + 1):
        x_new = x + alpha * step
        r_new, jac_new = fun(x_new)
        finite = bool(np.all(np.isfinite(r_new)))
        if full is None:
            full = (x_new, r_new, jac_new, step)
        if finite and float(r_new @ r_new) < (1 - 1e-4 * alpha) * base:
            return x_new, r_new, jac_new, alpha * step
        alpha *= 0.5
    return full


def _limit(step: np.ndarray, x: np.ndarray, max_step: float) -> np.ndarray:
    """Cap the step (max-norm, relative to 1 + |x|): a piecewise-linear residual can throw a
    full Newton step far outside the basin."""
    bound = max_step * (1.0 + float(np.abs(x).max()))
    size = float(np.abs(step).max())
    return step if size <= bound else step * (bound / size)


def _broyden(fun: System, x0: np.ndarray, options: NewtonOptions) -> NewtonResult:
    """Good-Broyden inverse update H+ = H + (s - H y) s^T H / (s^T H y), H0 = J(x0)^-1."""
    x = np.array(x0, dtype=float, copy=True)
    r, jac = fun(x)
    try:
        inv = np.linalg.inv(jac)
    except np.linalg.LinAlgError:
        return NewtonResult(x, False, 0, float(np.abs(r).max()), SINGULAR, "singular Jacobian")
    norm = float(np.abs(r).max())
    for it in range(1, options.max_iterations + 1):
        step = _limit(-inv @ r, x, options.max_step)
        x_new = x + step
        r_new, _ = fun(x_new)
        if not np.all(np.isfinite(r_new)):
            return NewtonResult(x, False, it, np.inf, NONFINITE, "non-finite residual")
        y = r_new - r
        hy = inv @ y
        denom = float(step @ hy)
        if abs(denom) > 1e-300:
            inv = inv + np.outer(step - hy, step @ inv) / denom
        x, r = x_new, r_new
        norm = float(np.abs(r).max())
        if norm <= options.tolerance and np.abs(step).max() <= options.step_tolerance * (
            1.0 + np.abs(x).max()
        ):
            return NewtonResult(x, True, it, norm, CONVERGED, "converged")
    return NewtonResult(
        x,
        False,
        options.max_iterations,
        norm,
        MAX_ITERATIONS,
        f"Broyden: no convergence in {options.max_iterations} iterations (|R| = {norm:.3g})",
    )
