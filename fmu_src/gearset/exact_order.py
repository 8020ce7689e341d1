"""Small dense linear algebra whose result is the same on every machine.

LAPACK and BLAS (numpy's ``@``, ``solve``, ``inv``, ``eigh``, ``lstsq``, scipy's ``null_space``)
pick CPU-specific kernels at run time, and those sum in different orders: the same set-up gives
results a few ulps apart on two CPUs, and a chaotic trajectory started from them parts. Every
set-up computation that feeds the time-domain stepping (the mass inverse, the rigid-body and
elastic bases, the static equilibrium, the natural-frequency step bound) goes through these
routines instead: float64 arithmetic in a fixed order, sums correctly rounded (math.fsum's
algorithm), square roots correctly rounded, no fused multiply-add. The arithmetic is
``exact_linalg``'s, compiled by numba when present (the same source interpreted otherwise, with
the same bits); this module is its Python face: any array-like input, a vector or a matrix of
right-hand sides, ``rcond=None`` for the default. The matrices are a few dozen rows at most; the
costly factorisations (``svd``, ``generalized_sym_eig``, ``inv``) remember their last results
by the exact bytes of their inputs, so a sweep that rebuilds the same model at every point pays
for them once.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from . import exact_linalg
from .exact_linalg import EPS, MAX_SWEEPS
from .jit import HAVE_NUMBA, compiled

__all__ = [
    "EPS",
    "MAX_SWEEPS",
    "cholesky",
    "dot",
    "generalized_sym_eig",
    "inv",
    "lstsq",
    "matmul",
    "matvec",
    "norm",
    "null_space",
    "solve",
    "svd",
    "sym_eig",
]

#: the exact_linalg routines this module calls, compiled (numba caches them next to
#: exact_linalg.py, whose own source is all they are built from) or as they are. Few of them:
#: a process loads each from numba's cache once, at about 2 ms apiece, so the products (dot,
#: norm, matvec) go through matmul and a vector right-hand side through solve's matrix one.
_ROUTINES = (
    "matmul",
    "solve",
    "svd",
    "null_columns",
    "lstsq_from_svd",
    "sym_eig",
    "cholesky",
    "generalized_sym_eig",
)


def _interpreted(routine):
    """``routine`` run on numpy scalars, silent where Python floats and compiled code are (an
    overflow to inf, say): the values are the same, numpy only warns."""

    @functools.wraps(routine)
    def quiet(*args):
        with np.errstate(all="ignore"):
            return routine(*args)

    return quiet


_L = {name: (compiled if HAVE_NUMBA else _interpreted)(getattr(exact_linalg, name)) for name in _ROUTINES}

#: results each factorisation remembers (a few models' worth)
_REMEMBERED = 64


def _remembered(routine):
    """``routine`` of float64 arrays, computed once per distinct input (bytes and shape) and
    handed out as fresh copies: the result is a pure function of the input's bits."""

    @functools.lru_cache(maxsize=_REMEMBERED)
    def by_key(*key):
        # writable copies: numba compiles a read-only array's signature apart (a second load)
        args = [np.frombuffer(data, dtype=np.float64).reshape(shape).copy() for data, shape in key]
        return routine(*args)

    @functools.wraps(routine)
    def wrapper(*arrays):
        key = []
        for a in arrays:
            a = np.ascontiguousarray(a, dtype=np.float64)
            key.append((a.tobytes(), a.shape))
        result = by_key(*key)
        return tuple(r.copy() for r in result) if isinstance(result, tuple) else result.copy()

    return wrapper


def _vector(x) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=np.float64)


def _matrix(a) -> np.ndarray:
    """``a`` as a C-ordered 2-D float64 array (a vector as one row)."""
    return np.ascontiguousarray(np.atleast_2d(np.asarray(a, dtype=np.float64)))


def _rcond(rcond: float | None) -> float:
    """exact_linalg's rcond: negative for the default."""
    if rcond is None:
        return -1.0
    rcond = float(rcond)
    if not rcond >= 0.0:
        raise ValueError(f"rcond must be None (the default) or >= 0, not {rcond}")
    return rcond


def dot(x, y) -> float:
    """Inner product: the rounded products summed with one rounding (math.fsum's), over the
    shorter of the two."""
    x, y = _vector(x), _vector(y)
    if x.size == 0 or y.size == 0:
        return 0.0  # the empty sum (matmul would read no column from an empty y)
    return float(_L["matmul"](x[None, :], y[:, None])[0, 0])


def norm(x) -> float:
    """Euclidean norm."""
    return math.sqrt(dot(x, x))


def matvec(a, x) -> np.ndarray:
    """A x."""
    a, x = _matrix(a), _vector(x)
    if x.size == 0:
        return np.zeros(a.shape[0])  # empty sums (matmul would read no column from an empty x)
    return _L["matmul"](a, x[:, None])[:, 0]


def matmul(a, b) -> np.ndarray:
    """A B."""
    return _L["matmul"](_matrix(a), _matrix(b))


def solve(a, b) -> np.ndarray:
    """x with A x = b (square A; b a vector or a matrix of right-hand sides): Gaussian
    elimination with partial pivoting. Raises ValueError for a singular A."""
    if np.ndim(b) == 1:
        return _L["solve"](_matrix(a), _vector(b)[:, None])[:, 0]
    return _L["solve"](_matrix(a), _matrix(b))


@_remembered
def inv(a) -> np.ndarray:
    """A^-1 (square, nonsingular)."""
    a = _matrix(a)
    return _L["solve"](a, np.eye(a.shape[0]))


@_remembered
def svd(a) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(U, s, V) with A = U diag(s) V^T by one-sided Jacobi rotations on A's columns (m x n A;
    U is m x n, its columns unit vectors where s > 0; s >= 0 descending; V n x n orthogonal).
    Small singular values come out to high relative accuracy, so rank decisions are sharp."""
    return _L["svd"](_matrix(a))


def null_space(a, rcond: float | None = None) -> np.ndarray:
    """Orthonormal basis (columns) of A's null space: the right singular vectors of the
    singular values at most ``rcond`` times the largest (default max(m, n) * eps, as numpy's
    and scipy's). Column-major, as a column selection of V is in numpy."""
    a = _matrix(a)
    _, s, v = svd(a)
    cut = exact_linalg.cutoff(a.shape[0], a.shape[1], _rcond(rcond))
    return np.asfortranarray(_L["null_columns"](s, v, cut))


def lstsq(a, b, rcond: float | None = None) -> np.ndarray:
    """Minimum-norm least-squares solution of A x = b (singular values that count as zero, as
    in ``null_space``, are left out)."""
    a = _matrix(a)
    u, s, v = svd(a)
    cut = exact_linalg.cutoff(a.shape[0], a.shape[1], _rcond(rcond))
    return _L["lstsq_from_svd"](u, s, v, _vector(b), cut)


def sym_eig(a) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (ascending) and orthonormal eigenvectors (columns) of a symmetric matrix, by
    cyclic Jacobi rotations in a fixed order."""
    return _L["sym_eig"](_matrix(a))


def cholesky(a) -> np.ndarray:
    """Lower-triangular L with A = L L^T (symmetric positive definite A)."""
    return _L["cholesky"](_matrix(a))


@_remembered
def generalized_sym_eig(k, m) -> tuple[np.ndarray, np.ndarray]:
    """w2 and vectors X (columns, X^T M X = I) with K X = M X diag(w2): symmetric K, symmetric
    positive definite M (through M = L L^T and L^-1 K L^-T)."""
    return _L["generalized_sym_eig"](_matrix(k), _matrix(m))
