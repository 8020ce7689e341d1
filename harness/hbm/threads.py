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
import ctypes
import glob
import os
from collections.abc import Iterator
from functools import cache

#: (get, set) symbol pairs of the OpenBLAS builds shipped in numpy / scipy wheels, and plain.
_SYMBOLS = (
    ("scipy_openblas_get_num_threads64_", "scipy_openblas_set_num_threads64_"),
    ("scipy_openblas_get_num_threads", "scipy_openblas_set_num_threads"),
    ("openblas_get_num_threads64_", "openblas_set_num_threads64_"),
    ("openblas_get_num_threads", "openblas_set_num_threads"),
)


@cache
def _controls() -> tuple[tuple[object, object], ...]:
    import numpy
    import scipy

    found = []
    for package in (numpy, scipy):
        libs = os.path.join(os.path.dirname(package.__file__), os.pardir, f"{package.__name__}.libs")
        for path in sorted(glob.glob(os.path.join(libs, "*openblas*"))):
            try:
                lib = ctypes.CDLL(path)
            except OSError:
                continue
            for get, put in _SYMBOLS:
                if hasattr(lib, get) and hasattr(lib, put):
                    found.append((getattr(lib, get), getattr(lib, put)))
                    break
    return tuple(found)


@contextlib.contextmanager
def single_threaded_blas() -> Iterator[None]:
    """Run the body with one BLAS thread in each OpenBLAS found; restore the counts after."""
    controls = _controls()
    saved = [int(get()) for get, _ in controls]
    try:
        for _, put in controls:
            put(1)
        yield
    finally:
        for (_, put), n in zip(controls, saved):
            put(n)
