"""Small dense linear algebra in a fixed order, compilable: the arithmetic of ``exact_order``.

Every routine is ``register_jitable`` over float64 arrays, so compiled code (the set-up, the
native library) calls it directly and without numba the same source runs interpreted, with the
same bits. The results are those of the machine-independent rules ``exact_order`` states: each
sum is correctly rounded (``fsum``, CPython's ``math.fsum`` to the bit), each square root is
IEEE's (correctly rounded), no BLAS or LAPACK, no fused multiply-add (numba emits none without
fast-math), and every loop runs in the order ``exact_order``'s description gives.

Sums accumulate in an *accumulator* (``accumulator()``): Shewchuk's non-overlapping partials
followed by the sums of the non-finite summands. A routine allocates one and reuses it for all
its sums, so a matrix product allocates once, not once per entry.

Orderings (the singular values descending, the eigenvalues ascending) are stable insertion
sorts: for keys without NaN the same permutation Python's ``sorted`` gives. With a NaN key the
order is unspecified (Python's own then depends on its merge strategy).
"""

from __future__ import annotations

import math

import numpy as np

from .jit import register_jitable

EPS = float(np.finfo(np.float64).eps)
#: sweeps of the Jacobi methods before giving up (they converge quadratically, in under 15)
MAX_SWEEPS = 60

#: room for the partials of a sum. They are non-overlapping doubles, each nonzero, so each one
#: holds bits of its own among the 2098 binary places from 2^-1074 to 2^1023: at most
#: ceil(2098 / 53) = 40 of them at once; 64 leaves a margin and is never exceeded.
PARTIALS = 64
#: the accumulator's slot for the sum of the non-finite summands (inf, -inf, nan)
SPECIAL = PARTIALS
#: the slot for the sum of the infinite ones (nan once both signs came)
INFINITE = PARTIALS + 1
#: an accumulator's length
ACCUMULATOR = PARTIALS + 2


# --- correctly rounded sums ------------------------------------------------------------------


@register_jitable
def accumulator():
    """A fresh, empty accumulator (its count of partials is the 0 ``start`` returns)."""
    return np.zeros(ACCUMULATOR)


@register_jitable
def start(acc) -> int:
    """Empty ``acc`` for a new sum; returns its count of partials (0)."""
    acc[SPECIAL] = 0.0
    acc[INFINITE] = 0.0
    return 0


@register_jitable
def add(acc, n: int, x: float) -> int:
    """Add ``x`` to the sum in ``acc`` holding ``n`` partials; returns the new count. CPython's
    math.fsum loop: partials that stay exact, a non-finite summand set aside, an overflow of
    finite summands an OverflowError."""
    original = x
    i = 0
    for j in range(n):
        y = acc[j]
        if abs(x) < abs(y):
            x, y = y, x
        hi = x + y
        lo = y - (hi - x)
        if lo != 0.0:
            acc[i] = lo
            i += 1
        x = hi
    n = i
    if x != 0.0:
        if not math.isfinite(x):
            if math.isfinite(original):
                raise OverflowError("intermediate overflow in fsum")
            if math.isinf(original):
                acc[INFINITE] += original
            acc[SPECIAL] += original
            n = 0
        else:
            acc[n] = x
            n += 1
    return n


@register_jitable
def total(acc, n: int) -> float:
    """The correctly rounded value of the sum in ``acc`` (``n`` partials): CPython's math.fsum
    ending, with its half-even correction across partials."""
    if acc[SPECIAL] != 0.0:
        if math.isnan(acc[INFINITE]):
            raise ValueError("-inf + inf in fsum")
        return acc[SPECIAL]
    hi = 0.0
    lo = 0.0
    if n > 0:
        n -= 1
        hi = acc[n]
        while n > 0:  # from the top, until the sum becomes inexact
            x = hi
            n -= 1
            y = acc[n]
            hi = x + y
            lo = y - (hi - x)
            if lo != 0.0:
                break
        if n > 0 and ((lo < 0.0 and acc[n - 1] < 0.0) or (lo > 0.0 and acc[n - 1] > 0.0)):
            y = lo * 2.0  # the partials below push the half-way case away from even
            x = hi + y
            if y == x - hi:
                hi = x
    return hi


@register_jitable
def fsum(values) -> float:
    """The correctly rounded sum of the 1-D ``values``: math.fsum's value, bit for bit."""
    acc = accumulator()
    n = start(acc)
    for k in range(values.shape[0]):
        n = add(acc, n, values[k])
    return total(acc, n)


@register_jitable
def _dot(acc, x, y) -> float:
    """Sum of the rounded products x[k] * y[k] over the shorter of the two, in ``acc``."""
    n = start(acc)
    for k in range(min(x.shape[0], y.shape[0])):
        n = add(acc, n, x[k] * y[k])
    return total(acc, n)


@register_jitable
def dot(x, y) -> float:
    """Inner product of the 1-D ``x`` and ``y``: the rounded products summed with one rounding
    (over the shorter, as Python's ``map`` pairs them)."""
    return _dot(accumulator(), x, y)


@register_jitable
def norm(x) -> float:
    """Euclidean norm of the 1-D ``x``."""
    return math.sqrt(dot(x, x))


@register_jitable
def matvec(a, x):
    """A x (2-D A, 1-D x)."""
    acc = accumulator()
    out = np.zeros(a.shape[0])
    for i in range(a.shape[0]):
        out[i] = _dot(acc, a[i], x)
    return out


@register_jitable
def matmul(a, b):
    """A B (2-D both): each entry the row of A and the column of B (over the shorter) summed.
    A B with no rows of B has no columns either (B's columns are read from its rows)."""
    rows = a.shape[0]
    cols = b.shape[1] if b.shape[0] > 0 else 0
    inner = min(a.shape[1], b.shape[0])
    acc = accumulator()
    out = np.zeros((rows, cols))
    for i in range(rows):
        for j in range(cols):
            n = start(acc)
            for k in range(inner):
                n = add(acc, n, a[i, k] * b[k, j])
            out[i, j] = total(acc, n)
    return out


# --- Gaussian elimination --------------------------------------------------------------------


@register_jitable
def solve(a, b):
    """X with A X = B (square A, 2-D B of right-hand sides): Gaussian elimination with partial
    pivoting (the first of equal pivots), back substitution by correctly rounded sums. Raises
    ValueError for a singular A."""
    n = a.shape[0]
    if a.shape[1] < n or b.shape[0] < n:
        raise ValueError("solve: A must be square and B have as many rows")
    r = b.shape[1]
    m = a[:, :n].copy()
    rhs = b[:n].copy()
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(m[i, k]) > abs(m[p, k]):
                p = i
        if m[p, k] == 0.0:
            raise ValueError("singular matrix")
        if p != k:
            for j in range(n):
                m[k, j], m[p, j] = m[p, j], m[k, j]
            for c in range(r):
                rhs[k, c], rhs[p, c] = rhs[p, c], rhs[k, c]
        for i in range(k + 1, n):
            f = m[i, k] / m[k, k]
            if f != 0.0:
                for j in range(k, n):  # column k too: the multiplier leaves no exact zero
                    m[i, j] = m[i, j] - f * m[k, j]
                for c in range(r):
                    rhs[i, c] = rhs[i, c] - f * rhs[k, c]
    acc = accumulator()
    x = np.zeros((n, r))
    for i in range(n - 1, -1, -1):
        for c in range(r):
            count = add(acc, start(acc), rhs[i, c])
            for j in range(i + 1, n):
                count = add(acc, count, -m[i, j] * x[j, c])
            x[i, c] = total(acc, count) / m[i, i]
    return x


@register_jitable
def solve_vector(a, b):
    """x with A x = b for a 1-D b."""
    rhs = np.zeros((b.shape[0], 1))
    for i in range(b.shape[0]):
        rhs[i, 0] = b[i]
    return solve(a, rhs)[:, 0].copy()


@register_jitable
def inv(a):
    """A^-1 (square, nonsingular)."""
    return solve(a, np.eye(a.shape[0]))


# --- orderings -------------------------------------------------------------------------------


@register_jitable
def stable_order(keys):
    """The indices of ``keys`` in ascending order, equal keys in index order (Python's
    ``sorted(range(n), key=keys.__getitem__)``): an insertion sort, which moves an index only
    past strictly larger keys."""
    n = keys.shape[0]
    order = np.arange(n)
    for i in range(1, n):
        j = order[i]
        k = i
        while k > 0 and keys[j] < keys[order[k - 1]]:
            order[k] = order[k - 1]
            k -= 1
        order[k] = j
    return order


# --- singular value decomposition ------------------------------------------------------------


@register_jitable
def _rotate(w, p: int, q: int, c: float, s: float) -> None:
    """Rows p and q of ``w`` (columns of the matrix it stores) turned by (c, s)."""
    for k in range(w.shape[1]):
        x = w[p, k]
        y = w[q, k]
        w[p, k] = c * x - s * y
        w[q, k] = s * x + c * y


@register_jitable
def svd(a):
    """(U, s, V) with A = U diag(s) V^T by one-sided Jacobi rotations on A's columns (2-D m x n
    A; U is m x n, its columns unit vectors where s > 0; s >= 0 descending; V n x n orthogonal).
    An A with no rows or no columns has nothing to decompose: all three come out empty (0 x 0,
    0, 0 x 0)."""
    m, n = a.shape
    if m == 0 or n == 0:
        return np.zeros((0, 0)), np.zeros(0), np.zeros((0, 0))
    u = a.T.copy()  # row j: column j of A, as it is rotated
    v = np.eye(n)  # row j: column j of V
    acc = accumulator()
    squares = np.zeros(n)
    for j in range(n):
        squares[j] = _dot(acc, u[j], u[j])
    for _ in range(MAX_SWEEPS):
        rotated = False
        for p in range(n - 1):
            for q in range(p + 1, n):
                alpha = squares[p]
                beta = squares[q]
                gamma = _dot(acc, u[p], u[q])
                if gamma == 0.0 or abs(gamma) <= EPS * math.sqrt(alpha * beta):
                    continue
                rotated = True
                zeta = (beta - alpha) / (2.0 * gamma)
                t = math.copysign(1.0, zeta) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                c = 1.0 / math.sqrt(1.0 + t * t)
                s = c * t
                _rotate(u, p, q, c, s)
                _rotate(v, p, q, c, s)
                squares[p] = _dot(acc, u[p], u[p])
                squares[q] = _dot(acc, u[q], u[q])
        if not rotated:
            break
    norms = np.zeros(n)
    for j in range(n):
        norms[j] = math.sqrt(_dot(acc, u[j], u[j]))
    order = stable_order(-norms)
    s_out = np.zeros(n)
    u_out = np.zeros((m, n))
    v_out = np.zeros((n, n))
    for k in range(n):
        j = order[k]
        s_out[k] = norms[j]
        if norms[j] > 0.0:
            for i in range(m):
                u_out[i, k] = u[j, i] / norms[j]
        for i in range(n):
            v_out[i, k] = v[j, i]
    return u_out, s_out, v_out


@register_jitable
def cutoff(rows: int, cols: int, rcond: float) -> float:
    """The relative threshold below which a singular value counts as zero: ``rcond``, or for
    a negative one max(rows, cols) * eps (numpy's and scipy's default)."""
    return rcond if rcond >= 0.0 else max(rows, cols) * EPS


@register_jitable
def null_columns(s, v, rcond: float):
    """The columns of ``v`` whose singular values in ``s`` count as zero: at most ``rcond``
    (>= 0) times the largest."""
    top = s[0] if s.shape[0] > 0 else 0.0
    count = 0
    for j in range(s.shape[0]):
        if not s[j] > rcond * top:
            count += 1
    out = np.zeros((v.shape[0], count))
    k = 0
    for j in range(s.shape[0]):
        if not s[j] > rcond * top:
            for i in range(v.shape[0]):
                out[i, k] = v[i, j]
            k += 1
    return out


@register_jitable
def null_space(a, rcond: float):
    """Orthonormal basis (columns) of the null space of the 2-D ``a``: the right singular
    vectors of the singular values that count as zero (``cutoff``; rcond < 0: the default)."""
    _, s, v = svd(a)
    return null_columns(s, v, cutoff(a.shape[0], a.shape[1], rcond))


@register_jitable
def lstsq_from_svd(u, s, v, b, rcond: float):
    """Minimum-norm least-squares solution of A x = b from A's ``svd`` (u, s, v): the singular
    values that count as zero (at most ``rcond`` >= 0 times the largest) are left out."""
    n = v.shape[0]
    top = s[0] if s.shape[0] > 0 else 0.0
    acc = accumulator()
    coef = np.zeros(n)
    for j in range(n):
        if s[j] > rcond * top:
            count = start(acc)
            for i in range(min(u.shape[0], b.shape[0])):
                count = add(acc, count, u[i, j] * b[i])
            coef[j] = total(acc, count) / s[j]
    x = np.zeros(n)
    for i in range(n):
        x[i] = _dot(acc, v[i], coef)
    return x


@register_jitable
def lstsq(a, b, rcond: float):
    """Minimum-norm least-squares solution of A x = b (2-D A, 1-D b; rcond as ``null_space``)."""
    u, s, v = svd(a)
    return lstsq_from_svd(u, s, v, b, cutoff(a.shape[0], a.shape[1], rcond))


# --- symmetric eigenproblems -----------------------------------------------------------------


@register_jitable
def sym_eig(a):
    """Eigenvalues (ascending) and orthonormal eigenvectors (columns) of a symmetric matrix, by
    cyclic Jacobi rotations in a fixed order."""
    n = a.shape[0]
    m = a[:, :n].copy()
    v = np.eye(n)
    acc = accumulator()
    for _ in range(MAX_SWEEPS):
        count = start(acc)
        for i in range(n):
            for j in range(n):
                if i != j:
                    count = add(acc, count, m[i, j] * m[i, j])
        off = total(acc, count)
        count = start(acc)
        for i in range(n):
            count = add(acc, count, m[i, i] * m[i, i])
        scale = total(acc, count)
        if off <= (EPS * EPS) * scale or off == 0.0:
            break
        for p in range(n - 1):
            for q in range(p + 1, n):
                if m[p, q] == 0.0:
                    continue
                theta = (m[q, q] - m[p, p]) / (2.0 * m[p, q])
                t = math.copysign(1.0, theta) / (abs(theta) + math.sqrt(1.0 + theta * theta))
                c = 1.0 / math.sqrt(1.0 + t * t)
                s = c * t
                for k in range(n):  # columns p, q
                    mkp = m[k, p]
                    mkq = m[k, q]
                    m[k, p] = c * mkp - s * mkq
                    m[k, q] = s * mkp + c * mkq
                for k in range(n):  # rows p, q
                    mpk = m[p, k]
                    mqk = m[q, k]
                    m[p, k] = c * mpk - s * mqk
                    m[q, k] = s * mpk + c * mqk
                for k in range(n):
                    vkp = v[k, p]
                    vkq = v[k, q]
                    v[k, p] = c * vkp - s * vkq
                    v[k, q] = s * vkp + c * vkq
    diagonal = np.zeros(n)
    for j in range(n):
        diagonal[j] = m[j, j]
    order = stable_order(diagonal)
    values = np.zeros(n)
    vectors = np.zeros((n, n))
    for k in range(n):
        values[k] = diagonal[order[k]]
        for i in range(n):
            vectors[i, k] = v[i, order[k]]
    return values, vectors


@register_jitable
def cholesky(a):
    """Lower-triangular L with A = L L^T (symmetric positive definite A; its lower triangle is
    read). Raises ValueError when A is not positive definite."""
    n = a.shape[0]
    lo = np.zeros((n, n))
    acc = accumulator()
    for j in range(n):
        count = start(acc)
        for k in range(j):
            count = add(acc, count, lo[j, k] * lo[j, k])
        d = a[j, j] - total(acc, count)
        if not d > 0.0:
            raise ValueError("matrix is not positive definite")
        lo[j, j] = math.sqrt(d)
        for i in range(j + 1, n):
            count = start(acc)
            for k in range(j):
                count = add(acc, count, lo[i, k] * lo[j, k])
            lo[i, j] = (a[i, j] - total(acc, count)) / lo[j, j]
    return lo


@register_jitable
def generalized_sym_eig(k, m):
    """w2 and vectors X (columns, X^T M X = I) with K X = M X diag(w2): symmetric K, symmetric
    positive definite M (through M = L L^T and L^-1 K L^-T)."""
    lo = cholesky(m)
    n = lo.shape[0]
    li = solve(lo, np.eye(n))  # L^-1
    li_t = li.T.copy()
    c = matmul(matmul(li, k), li_t)
    c = 0.5 * (c + c.T)  # exactly symmetric
    w2, y = sym_eig(c)
    return w2, matmul(li_t, y)
