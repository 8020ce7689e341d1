"""TEMPORARY shim (interpreted only) until the compiled exact_linalg lands."""

import math

from . import exact_order as X


def fsum(v):
    return math.fsum(v.tolist())


def dot(x, y):
    return X.dot(x, y)


def norm(x):
    return X.norm(x)


def matvec(a, x):
    return X.matvec(a, x)


def matmul(a, b):
    return X.matmul(a, b)


def solve_vector(a, b):
    return X.solve(a, b)


def lstsq(a, b, rcond):
    return X.lstsq(a, b, None if rcond < 0 else rcond)


def null_space(a, rcond):
    return X.null_space(a, None if rcond < 0 else rcond)


def generalized_sym_eig(k, m):
    return X.generalized_sym_eig(k, m)


def inv(a):
    return X.inv(a)
