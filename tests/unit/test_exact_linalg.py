"""gearset.exact_linalg: sums that are math.fsum's to the bit, factorisations that LAPACK agrees
with and that have their defining properties, and compiled code that gives the bits the
interpreted source gives."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import scipy.linalg

from gearset import exact_linalg as L
from gearset import exact_order
from gearset.assembly import assemble
from gearset.jit import HAVE_NUMBA, compiled
from gearset.presets.reference import RavigneauxDesign

#: the interpreted routines run on numpy scalars, which warn of an overflow Python floats take silently
pytestmark = pytest.mark.filterwarnings("ignore:.*encountered in scalar:RuntimeWarning")

#: every routine of exact_linalg a caller may use
ROUTINES = (
    "fsum",
    "dot",
    "norm",
    "matvec",
    "matmul",
    "solve",
    "solve_vector",
    "inv",
    "svd",
    "null_space",
    "lstsq",
    "sym_eig",
    "cholesky",
    "generalized_sym_eig",
)


@pytest.fixture(scope="module")
def jitted():
    """The routines compiled by numba (cached like the kernel's entry points)."""
    if not HAVE_NUMBA:
        pytest.skip("numba is not available: the compiled routines are the interpreted ones")
    return {name: compiled(getattr(L, name)) for name in ROUTINES}


def _bits(x) -> np.ndarray:
    return np.asarray(x, dtype=np.float64).view(np.int64)


def _same_bits(a, b) -> bool:
    if isinstance(a, tuple):
        return isinstance(b, tuple) and len(a) == len(b) and all(map(_same_bits, a, b))
    return np.shape(a) == np.shape(b) and np.array_equal(_bits(a), _bits(b))


# --- fsum: CPython's math.fsum to the bit -------------------------------------------------------


def _sums(seed: int) -> list[np.ndarray]:
    """Sums that defeat naive summation: cancellation, huge and tiny mixed, half-way cases."""
    rng = np.random.default_rng(seed)
    cases = [
        np.array([]),
        np.array([0.0]),
        np.array([-0.0, -0.0]),
        np.array([1e100, 1.0, -1e100]),
        np.array([1e-16, 1.0, 1e16]),  # the half-even correction: 10000000000000002.0
        np.array([1.0, 1e100, 1.0, -1e100]),
        np.array([2.0**53, -0.5, -(2.0**-54)]),  # half-way, pushed by a partial below
        np.array([2.0**53, 1.0, 2.0**-80]),
        np.array([1.7976931348623157e308, -1.7976931348623157e308, 5e-324]),
        np.array([5e-324] * 7 + [-1e-310]),
        np.array([0.1] * 10),
        1.0 / np.arange(1.0, 1001.0),
    ]
    for _ in range(40):
        x = rng.standard_normal(int(rng.integers(1, 60)))
        x = np.ldexp(x, rng.integers(-1000, 1000, x.size))  # every exponent
        cases.append(x)
        cases.append(rng.permutation(np.concatenate([x, -x, rng.standard_normal(3)])))  # cancels
        y = rng.standard_normal(int(rng.integers(1, 200))) * 10.0 ** rng.integers(-20, 20)
        cases.append(np.concatenate([y, [-math.fsum(y)]]))  # sums to (nearly) zero
    return cases


def test_fsum_is_math_fsum_bit_for_bit(jitted):
    for values in _sums(1):
        want = math.fsum(values.tolist())
        assert _bits(L.fsum(values)) == _bits(want), values
        assert _bits(jitted["fsum"](values)) == _bits(want), values


def test_fsum_of_infinities_and_nans_as_math_fsum(jitted):
    inf, nan = math.inf, math.nan
    for values in ([inf, 1.0], [-inf, 1e308, 1.0], [inf, inf], [nan, 1.0], [1.0, nan, inf]):
        want = math.fsum(values)
        for fsum in (L.fsum, jitted["fsum"]):
            got = fsum(np.array(values))
            assert got == want or (math.isnan(got) and math.isnan(want)), (values, got)
    for values, error in (
        ([inf, -inf], ValueError),
        ([1e308, 1e308], OverflowError),
        ([-inf, 1e308, 1e308], OverflowError),
    ):
        with pytest.raises(error) as expected:
            math.fsum(values)
        for fsum in (L.fsum, jitted["fsum"]):
            with pytest.raises(error, match=f"^{re.escape(str(expected.value))}$"):
                fsum(np.array(values))


def test_dot_is_the_correctly_rounded_sum_of_the_rounded_products():
    rng = np.random.default_rng(2)
    for n in (0, 1, 2, 7, 40):
        x = np.ldexp(rng.standard_normal(n), rng.integers(-60, 60, n))
        y = rng.standard_normal(n)
        assert _bits(L.dot(x, y)) == _bits(math.fsum((x * y).tolist()))
        assert _bits(exact_order.dot(x, y)) == _bits(math.fsum((x * y).tolist()))
    for values in _sums(4):  # sums a plain sum gets wrong
        want = _bits(math.fsum(values.tolist()))
        assert _bits(L.dot(values, np.ones(values.size))) == want
        assert _bits(exact_order.dot(values, np.ones(values.size))) == want
    assert L.dot(np.array([1.0, 2.0, 3.0]), np.array([4.0, 5.0])) == 14.0  # the shorter


# --- the factorisations against LAPACK and by their defining properties ------------------------


def _matrix(seed: int, shape: tuple[int, int], rank: int | None = None) -> np.ndarray:
    rng = np.random.default_rng(seed)
    if rank is None:
        return rng.standard_normal(shape)
    return rng.standard_normal((shape[0], rank)) @ rng.standard_normal((rank, shape[1]))


SHAPES = [(1, 1), (5, 1), (1, 5), (6, 6), (12, 5), (5, 12), (9, 9)]


def _orthonormal_columns(q: np.ndarray, tol: float = 1e-13) -> bool:
    return np.allclose(q.T @ q, np.eye(q.shape[1]), rtol=0.0, atol=tol)


def test_svd_agrees_with_lapack_and_recomposes():
    for seed, shape in enumerate(SHAPES):
        for rank in (None, max(1, min(shape) - 2)):
            a = _matrix(seed, shape, rank)
            u, s, v = L.svd(a)
            scale = np.linalg.norm(a, 2)
            lapack = np.linalg.svd(a, compute_uv=False)
            assert np.allclose(s[: lapack.size], lapack, rtol=0.0, atol=1e-14 * scale)
            assert np.all(np.diff(s) <= 0.0) and np.all(s >= 0.0)
            assert np.allclose(u @ np.diag(s) @ v.T, a, rtol=0.0, atol=1e-14 * scale)
            assert _orthonormal_columns(v)
            assert _orthonormal_columns(u[:, s > 1e-12 * scale])


def test_svd_of_a_matrix_with_no_rows_or_no_columns_is_empty():
    for shape in ((3, 0), (0, 3)):
        u, s, v = L.svd(np.zeros(shape))
        assert u.shape == (0, 0) and s.shape == (0,) and v.shape == (0, 0)


def test_null_space_and_lstsq_agree_with_scipy_and_numpy():
    for seed, (shape, rank) in enumerate([((4, 9), 4), ((12, 9), 6), ((1, 9), 1), ((8, 8), 5), ((6, 3), 3)]):
        a = _matrix(seed, shape, rank)
        basis = L.null_space(a, -1.0)
        theirs = scipy.linalg.null_space(a)
        assert basis.shape == theirs.shape
        assert _orthonormal_columns(basis)
        assert np.allclose(a @ basis, 0.0, atol=1e-13 * np.linalg.norm(a, 2))
        assert np.allclose(basis @ basis.T, theirs @ theirs.T, atol=1e-12)  # the same subspace
        b = np.random.default_rng(seed).standard_normal(shape[0])
        x = L.lstsq(a, b, -1.0)
        assert np.allclose(x, np.linalg.lstsq(a, b, rcond=None)[0], rtol=0.0, atol=1e-11 * np.abs(x).max())
        assert np.allclose(basis.T @ x, 0.0, atol=1e-12 * np.abs(x).max())  # the minimum norm
    one = np.array([[1.0, 1.0], [1.0, 1.0]])
    assert L.null_space(one, 0.5).shape == (2, 1) and L.null_space(one, -1.0).shape == (2, 1)
    assert L.null_space(np.diag([1.0, 1e-3]), 1e-2).shape == (2, 1)  # rcond sets the cut
    assert L.null_space(np.diag([1.0, 1e-3]), -1.0).shape == (2, 0)


def test_solve_and_inv_agree_with_lapack():
    for seed in range(5):
        n = 1 + 2 * seed
        a = _matrix(seed, (n, n)) + n * np.eye(n)
        b = _matrix(seed + 10, (n, 3))
        x = L.solve(a, b)
        assert np.allclose(x, np.linalg.solve(a, b), rtol=1e-12, atol=1e-14)
        assert np.allclose(a @ x, b, atol=1e-13 * np.abs(b).max())
        assert np.allclose(L.solve_vector(a, b[:, 0]), x[:, 0], rtol=0.0, atol=0.0)
        assert np.allclose(a @ L.inv(a), np.eye(n), atol=1e-13)
    permutation = np.array([[0.0, 1.0], [1.0, 0.0]])  # a zero on the diagonal: pivoting
    assert np.array_equal(L.solve_vector(permutation, np.array([2.0, 3.0])), [3.0, 2.0])


def test_symmetric_eigenproblems_agree_with_lapack():
    for seed in range(5):
        n = 1 + 2 * seed
        a = _matrix(seed, (n, n))
        k = a + a.T
        m = a @ a.T + n * np.eye(n)
        w, vectors = L.sym_eig(k)
        assert np.allclose(w, np.linalg.eigvalsh(k), rtol=0.0, atol=1e-13 * np.abs(w).max())
        assert np.all(np.diff(w) >= 0.0)
        assert np.allclose(k @ vectors, vectors * w, atol=1e-13 * np.abs(w).max())
        assert _orthonormal_columns(vectors)
        lo = L.cholesky(m)
        assert np.array_equal(lo, np.tril(lo))
        assert np.allclose(lo, np.linalg.cholesky(m), rtol=1e-13, atol=1e-15)
        assert np.allclose(lo @ lo.T, m, rtol=0.0, atol=1e-13 * np.abs(m).max())
        w2, x = L.generalized_sym_eig(k, m)
        lapack = scipy.linalg.eigh(k, m, eigvals_only=True)
        assert np.allclose(w2, lapack, rtol=0.0, atol=1e-12 * np.abs(lapack).max())
        assert np.allclose(k @ x, m @ x * w2, atol=1e-12 * np.abs(k).max())
        assert np.allclose(x.T @ m @ x, np.eye(n), atol=1e-12)


def test_equal_eigenvalues_keep_their_order():
    """A stable sort: equal keys in index order (the permutation Python's sorted gives)."""
    w, vectors = L.sym_eig(np.diag([2.0, 1.0, 2.0, 1.0]))
    assert np.array_equal(w, [1.0, 1.0, 2.0, 2.0])
    assert np.array_equal(vectors, np.eye(4)[:, [1, 3, 0, 2]])
    keys = np.array([3.0, 1.0, 3.0, -0.0, 0.0, 1.0])
    assert L.stable_order(keys).tolist() == sorted(range(keys.size), key=keys.__getitem__)


def test_matrix_products_agree_with_numpy():
    a, b = _matrix(1, (7, 4)), _matrix(2, (4, 5))
    assert np.allclose(L.matmul(a, b), a @ b, rtol=1e-14, atol=1e-15)
    assert np.allclose(L.matvec(a, b[:, 0]), a @ b[:, 0], rtol=1e-14, atol=1e-15)
    assert math.isclose(L.norm(b[0]), np.linalg.norm(b[0]), rel_tol=1e-15)
    assert L.matmul(a, np.zeros((0, 5))).shape == (7, 0)  # B's columns are read from its rows


# --- errors ------------------------------------------------------------------------------------


def test_errors_name_their_cause_compiled_and_interpreted(jitted):
    singular = np.array([[1.0, 2.0], [2.0, 4.0]])
    indefinite = np.array([[1.0, 2.0], [2.0, 1.0]])
    for routines in (L.__dict__, jitted):
        with pytest.raises(ValueError, match="^singular matrix$"):
            routines["solve"](singular, np.eye(2))
        with pytest.raises(ValueError, match="^singular matrix$"):
            routines["inv"](np.zeros((3, 3)))
        with pytest.raises(ValueError, match="^matrix is not positive definite$"):
            routines["cholesky"](indefinite)
        with pytest.raises(ValueError, match="^matrix is not positive definite$"):
            routines["generalized_sym_eig"](indefinite, indefinite)
    with pytest.raises(ValueError, match="^singular matrix$"):
        exact_order.solve(singular, [1.0, 2.0])
    with pytest.raises(ValueError, match="rcond must be None .* not -1.0"):
        exact_order.null_space(singular, rcond=-1.0)


# --- compiled and interpreted: the same bits ---------------------------------------------------


def _model_matrices() -> dict[str, np.ndarray]:
    s = assemble(RavigneauxDesign().network())
    return {
        "mass": s.mass,
        "mesh": s.mesh_matrix,
        "stiffness": exact_order.matmul(s.mesh_matrix.T, s.mean_stiffness[:, None] * s.mesh_matrix),
    }


def _calls() -> list[tuple[str, tuple]]:
    """(routine, arguments) covering every routine on random, rank-deficient, degenerate and the
    reference design's matrices."""
    model = _model_matrices()
    mass, mesh, stiffness = model["mass"], model["mesh"], model["stiffness"]
    calls: list[tuple[str, tuple]] = [("fsum", (values,)) for values in _sums(3)[:30]]
    tall, wide, deficient = _matrix(4, (12, 5)), _matrix(5, (5, 12)), _matrix(6, (9, 9), 5)
    square = _matrix(7, (6, 6))
    for a in (tall, wide, deficient, square, mesh, mass, np.zeros((3, 3)), np.ones((1, 1)), np.zeros((4, 0))):
        calls += [("svd", (a,)), ("null_space", (a, -1.0)), ("null_space", (a, 1e-8))]
        calls += [("matmul", (a, np.ascontiguousarray(a.T))), ("norm", (np.ascontiguousarray(a[0]),))]
        if a.shape[0]:
            b = np.linspace(-1.0, 2.0, a.shape[0])
            calls += [
                ("lstsq", (a, b, -1.0)),
                ("matvec", (np.ascontiguousarray(a.T), b)),
                ("dot", (b, b[::-1].copy())),
            ]
    spd = square @ square.T + np.eye(6)
    for a, m in ((square + square.T, spd), (stiffness, mass)):
        calls += [("sym_eig", (a,)), ("cholesky", (m,)), ("generalized_sym_eig", (a, m))]
        calls += [("solve", (m, np.eye(m.shape[0]))), ("solve_vector", (m, m[0].copy())), ("inv", (m,))]
    calls += [("solve", (np.array([[0.0, 1.0, 2.0], [1.0, 1.0, 0.0], [2.0, 0.0, 1.0]]), np.eye(3)))]
    return calls


def test_compiled_routines_give_the_interpreted_bits(jitted):
    calls = _calls()
    assert {name for name, _ in calls} == set(ROUTINES)
    for name, args in calls:
        interpreted = getattr(L, name)(*args)
        assert _same_bits(jitted[name](*args), interpreted), (name, [np.shape(a) for a in args])


def test_exact_order_gives_exact_linalg_bits():
    """The Python layer (any array-like input, remembered results) adds no arithmetic."""
    model = _model_matrices()
    mass, mesh = model["mass"], model["mesh"]
    b = np.linspace(0.0, 1.0, mesh.shape[0])
    assert _same_bits(exact_order.svd(mesh), L.svd(mesh))
    assert _same_bits(exact_order.null_space(mesh), L.null_space(mesh, -1.0))
    assert _same_bits(exact_order.lstsq(mesh, b, rcond=1e-9), L.lstsq(mesh, b, 1e-9))
    assert _same_bits(exact_order.inv(mass), L.inv(mass))
    assert _same_bits(
        exact_order.generalized_sym_eig(model["stiffness"], mass),
        L.generalized_sym_eig(model["stiffness"], mass),
    )
    assert _same_bits(exact_order.solve(mass, b[: mass.shape[0]]), L.solve_vector(mass, b[: mass.shape[0]]))
    assert _same_bits(exact_order.matvec(mesh.tolist(), mass[0].tolist()), L.matvec(mesh, mass[0]))
    assert _same_bits(exact_order.dot(b.tolist(), b), L.dot(b, b))
    assert isinstance(exact_order.dot(b, b), float) and isinstance(exact_order.norm(b), float)
    near_the_cut = np.diag([1.0, 3.0 * L.EPS])  # just above the default 2 eps: not null
    assert exact_order.null_space(near_the_cut).shape == (2, 0)
    assert exact_order.null_space(near_the_cut, rcond=4.0 * L.EPS).shape == (2, 1)
    assert _same_bits(exact_order.lstsq(near_the_cut, [1.0, 1.0]), L.lstsq(near_the_cut, np.ones(2), -1.0))
