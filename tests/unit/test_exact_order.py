"""The machine-independent factorisations: what they remember is what they would compute."""

import numpy as np

from gearset import exact_order


def _matrix(seed: int, shape: tuple[int, int]) -> np.ndarray:
    return np.random.default_rng(seed).standard_normal(shape)


def test_a_remembered_svd_equals_a_fresh_one_and_is_not_changed_by_its_caller():
    a = _matrix(1, (7, 5))
    u, s, v = exact_order.svd(a)
    u[:] = 0.0  # a caller that writes into the result must not reach the remembered copy
    s[:] = 0.0
    again = exact_order.svd(a)
    fresh = exact_order.svd.__wrapped__(a)
    for remembered, computed in zip(again, fresh):
        assert np.array_equal(remembered, computed)
    assert np.allclose(again[0] @ np.diag(again[1]) @ again[2].T, a, atol=1e-13)


def test_a_different_input_is_not_answered_from_memory():
    a = _matrix(2, (4, 4))
    b = a.copy()
    b[0, 0] *= 1.0 + 1e-9
    exact_order.inv(a)
    assert np.array_equal(exact_order.inv(b), exact_order.inv.__wrapped__(b))
    assert not np.array_equal(exact_order.inv(a), exact_order.inv(b))


def test_the_generalised_eigenproblem_is_remembered_per_pair():
    k = _matrix(3, (5, 5))
    k = k @ k.T
    m = np.diag([1.0, 2.0, 3.0, 4.0, 5.0])
    w2, x = exact_order.generalized_sym_eig(k, m)
    assert np.allclose(k @ x, m @ x @ np.diag(w2), atol=1e-10)
    w2_other, _ = exact_order.generalized_sym_eig(k, 2.0 * m)
    assert np.allclose(w2_other, w2 / 2.0, rtol=1e-12)
