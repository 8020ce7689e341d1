"""Small dense linear algebra whose result is the same on every machine.

LAPACK and BLAS (numpy's ``@``, ``solve``, ``inv``, ``eigh``, ``lstsq``, scipy's ``null_space``)
pick CPU-specific kernels at run time, and those sum in different orders: the same set-up gives
results a few ulps apart on two CPUs, and a chaotic trajectory started from them parts. Every
set-up computation that feeds the time-domain stepping (the mass inverse, the rigid-body and
elastic bases, the static equilibrium, the natural-frequency step bound) goes through these
routines instead: plain Python floats in a fixed order, sums by ``math.fsum`` (correctly
rounded), square roots by ``math.sqrt`` (correctly rounded). The matrices are a few dozen rows
at most; the costly factorisations (``svd``, ``generalized_sym_eig``, ``inv``) remember their
last results by the exact bytes of their inputs, so a sweep that rebuilds the same model at
every point pays for them once.
"""

from __future__ import annotations

import functools
import math
import operator

import numpy as np

EPS = float(np.finfo(np.float64).eps)
#: sweeps of the Jacobi methods before giving up (they converge quadratically, in under 15)
MAX_SWEEPS = 60


#: results each factorisation remembers (a few models' worth)
_REMEMBERED = 64


def _remembered(routine):
    """``routine`` of float64 arrays, computed once per distinct input (bytes and shape) and
    handed out as fresh copies: the result is a pure function of the input's bits."""

    @functools.lru_cache(maxsize=_REMEMBERED)
    def by_key(*key):
        args = [np.frombuffer(data, dtype=np.float64).reshape(shape) for data, shape in key]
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


def _rows(a) -> list[list[float]]:
    return [[float(x) for x in row] for row in np.atleast_2d(np.asarray(a, dtype=np.float64))]


def dot(x, y) -> float:
    """Inner product: the rounded products summed with one rounding (math.fsum)."""
    if isinstance(x, np.ndarray):
        x = x.tolist()
    if isinstance(y, np.ndarray):
        y = y.tolist()
    return math.fsum(map(operator.mul, x, y))


def norm(x) -> float:
    """Euclidean norm."""
    return math.sqrt(dot(x, x))


def matvec(a, x) -> np.ndarray:
    """A x."""
    xs = [float(v) for v in np.asarray(x, dtype=np.float64)]
    return np.array([dot(row, xs) for row in _rows(a)])


def matmul(a, b) -> np.ndarray:
    """A B."""
    rows = _rows(a)
    cols = [list(c) for c in zip(*_rows(b))]
    return np.array([[dot(r, c) for c in cols] for r in rows]).reshape(len(rows), len(cols))


def solve(a, b) -> np.ndarray:
    """x with A x = b (square A; b a vector or a matrix of right-hand sides): Gaussian
    elimination with partial pivoting. Raises ValueError for a singular A."""
    m = _rows(a)
    n = len(m)
    vector = np.ndim(b) == 1
    rhs = [[float(v)] for v in b] if vector else _rows(b)
    for k in range(n):
        p = max(range(k, n), key=lambda i: abs(m[i][k]))
        if m[p][k] == 0.0:
            raise ValueError("singular matrix")
        m[k], m[p], rhs[k], rhs[p] = m[p], m[k], rhs[p], rhs[k]
        for i in range(k + 1, n):
            f = m[i][k] / m[k][k]
            if f != 0.0:
                m[i] = [m[i][j] - f * m[k][j] if j >= k else m[i][j] for j in range(n)]
                rhs[i] = [r - f * s for r, s in zip(rhs[i], rhs[k])]
    x = [[0.0] * len(rhs[0]) for _ in range(n)]
    for i in reversed(range(n)):
        for c in range(len(rhs[0])):
            s = math.fsum([rhs[i][c]] + [-m[i][j] * x[j][c] for j in range(i + 1, n)])
            x[i][c] = s / m[i][i]
    out = np.array(x)
    return out[:, 0] if vector else out


@_remembered
def inv(a) -> np.ndarray:
    """A^-1 (square, nonsingular)."""
    n = np.shape(a)[0]
    return solve(a, np.eye(n))


@_remembered
def svd(a) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(U, s, V) with A = U diag(s) V^T by one-sided Jacobi rotations on A's columns (m x n A;
    U is m x n, its columns unit vectors where s > 0; s >= 0 descending; V n x n orthogonal).
    Small singular values come out to high relative accuracy, so rank decisions are sharp."""
    u = [list(c) for c in zip(*_rows(a))]  # the columns
    n = len(u)
    v = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]  # columns of V
    squares = [dot(col, col) for col in u]
    for _ in range(MAX_SWEEPS):
        rotated = False
        for p in range(n - 1):
            for q in range(p + 1, n):
                alpha, beta, gamma = squares[p], squares[q], dot(u[p], u[q])
                if gamma == 0.0 or abs(gamma) <= EPS * math.sqrt(alpha * beta):
                    continue
                rotated = True
                zeta = (beta - alpha) / (2.0 * gamma)
                t = math.copysign(1.0, zeta) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                c = 1.0 / math.sqrt(1.0 + t * t)
                s = c * t
                for vec in (u, v):
                    x, y = vec[p], vec[q]
                    vec[p] = [c * xi - s * yi for xi, yi in zip(x, y)]
                    vec[q] = [s * xi + c * yi for xi, yi in zip(x, y)]
                squares[p], squares[q] = dot(u[p], u[p]), dot(u[q], u[q])
        if not rotated:
            break
    norms = [math.sqrt(dot(col, col)) for col in u]
    order = sorted(range(n), key=lambda j: -norms[j])
    s = np.array([norms[j] for j in order])
    m = len(u[0]) if u else 0
    big_u = np.zeros((m, n))
    for k, j in enumerate(order):
        if norms[j] > 0.0:
            big_u[:, k] = [x / norms[j] for x in u[j]]
    big_v = np.array([v[j] for j in order]).T.reshape(n, n)
    return big_u, s, big_v


def _ranked_svd(a, rcond: float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[bool]]:
    """svd(A) and, per singular value, whether it counts as nonzero: above ``rcond`` times the
    largest (default max(m, n) * eps, as numpy's and scipy's)."""
    a = np.atleast_2d(np.asarray(a, dtype=np.float64))
    rcond = max(a.shape) * EPS if rcond is None else rcond
    u, s, v = svd(a)
    top = float(s[0]) if s.size else 0.0
    return u, s, v, [bool(x > rcond * top) for x in s]


def null_space(a, rcond: float | None = None) -> np.ndarray:
    """Orthonormal basis (columns) of A's null space: the right singular vectors of the
    singular values that count as zero (see ``_ranked_svd``)."""
    _, _, v, nonzero = _ranked_svd(a, rcond)
    keep = [j for j, big in enumerate(nonzero) if not big]
    return v[:, keep].reshape(v.shape[0], len(keep))


def lstsq(a, b, rcond: float | None = None) -> np.ndarray:
    """Minimum-norm least-squares solution of A x = b (singular values that count as zero are
    left out, see ``_ranked_svd``)."""
    u, s, v, nonzero = _ranked_svd(a, rcond)
    n = v.shape[0]
    bs = [float(x) for x in b]
    coef = [dot(u[:, j], bs) / s[j] if nonzero[j] else 0.0 for j in range(n)]
    return np.array([math.fsum(v[i, j] * coef[j] for j in range(n)) for i in range(n)])


def sym_eig(a) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (ascending) and orthonormal eigenvectors (columns) of a symmetric matrix, by
    cyclic Jacobi rotations in a fixed order."""
    m = _rows(a)
    n = len(m)
    v = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    for _ in range(MAX_SWEEPS):
        off = math.fsum(m[i][j] * m[i][j] for i in range(n) for j in range(n) if i != j)
        scale = math.fsum(m[i][i] * m[i][i] for i in range(n))
        if off <= (EPS * EPS) * scale or off == 0.0:
            break
        for p in range(n - 1):
            for q in range(p + 1, n):
                if m[p][q] == 0.0:
                    continue
                theta = (m[q][q] - m[p][p]) / (2.0 * m[p][q])
                t = math.copysign(1.0, theta) / (abs(theta) + math.sqrt(1.0 + theta * theta))
                c = 1.0 / math.sqrt(1.0 + t * t)
                s = c * t
                for k in range(n):  # columns p, q
                    mkp, mkq = m[k][p], m[k][q]
                    m[k][p], m[k][q] = c * mkp - s * mkq, s * mkp + c * mkq
                for k in range(n):  # rows p, q
                    mpk, mqk = m[p][k], m[q][k]
                    m[p][k], m[q][k] = c * mpk - s * mqk, s * mpk + c * mqk
                for k in range(n):
                    vkp, vkq = v[k][p], v[k][q]
                    v[k][p], v[k][q] = c * vkp - s * vkq, s * vkp + c * vkq
    order = sorted(range(n), key=lambda j: m[j][j])
    values = np.array([m[j][j] for j in order])
    vectors = np.array([[v[i][j] for j in order] for i in range(n)]).reshape(n, n)
    return values, vectors


def cholesky(a) -> np.ndarray:
    """Lower-triangular L with A = L L^T (symmetric positive definite A)."""
    m = _rows(a)
    n = len(m)
    lo = [[0.0] * n for _ in range(n)]
    for j in range(n):
        d = m[j][j] - math.fsum(lo[j][k] * lo[j][k] for k in range(j))
        if not d > 0.0:
            raise ValueError("matrix is not positive definite")
        lo[j][j] = math.sqrt(d)
        for i in range(j + 1, n):
            lo[i][j] = (m[i][j] - math.fsum(lo[i][k] * lo[j][k] for k in range(j))) / lo[j][j]
    return np.array(lo).reshape(n, n)


@_remembered
def generalized_sym_eig(k, m) -> tuple[np.ndarray, np.ndarray]:
    """w2 and vectors X (columns, X^T M X = I) with K X = M X diag(w2): symmetric K, symmetric
    positive definite M (through M = L L^T and L^-1 K L^-T)."""
    lo = cholesky(m)
    n = lo.shape[0]
    li = solve(lo, np.eye(n))  # L^-1
    c = matmul(matmul(li, k), li.T)
    c = 0.5 * (c + c.T)  # exactly symmetric
    w2, y = sym_eig(c)
    return w2, matmul(li.T, y)
