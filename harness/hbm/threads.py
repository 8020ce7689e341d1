"""Single-threaded BLAS/LAPACK for the harmonic-balance driver.

The dense problems here are small (Jacobians up to a few hundred rows, eigenvalue problems
twice that). For such sizes OpenBLAS's threading costs more than it gains, and on a loaded
2-core machine it is far worse: measured here, a 336 x 336 eigenvalue solve took 0.41 s with
2 threads and 0.10 s with 1, a 169 x 169 linear solve 11 ms and 1 ms. ``single_threaded_blas``
sets the thread count of every OpenBLAS that numpy and scipy loaded (the mechanism of
threadpoolctl, which is not a dependency) and restores it on exit. Where no OpenBLAS is found
it does nothing, so results never depend on it, only the speed.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

from harness.numerics import openblas_libraries


@contextlib.contextmanager
def single_threaded_blas() -> Iterator[None]:
    """Run the body with one BLAS thread in each OpenBLAS found; restore the counts after."""
    controls = [(get, put) for _, get, put, _ in openblas_libraries()]
    saved = [int(get()) for get, _ in controls]
    try:
        for _, put in controls:
            put(1)
        yield
    finally:
        for (_, put), n in zip(controls, saved):
            put(n)
