"""What, besides the versions, decides a result's last bits on this machine: the CPU, the SIMD
targets numpy dispatches to, and the kernel family each OpenBLAS picked for this CPU (its
small dense products and factorisations sum in a kernel-specific order)."""

from __future__ import annotations

import ctypes
import glob
import os
import platform
from functools import cache
from typing import Any

#: (get threads, set threads, core name) symbols of the OpenBLAS builds in numpy / scipy wheels
_SYMBOLS = (
    (
        "scipy_openblas_get_num_threads64_",
        "scipy_openblas_set_num_threads64_",
        "scipy_openblas_get_corename64_",
    ),
    ("scipy_openblas_get_num_threads", "scipy_openblas_set_num_threads", "scipy_openblas_get_corename"),
    ("openblas_get_num_threads64_", "openblas_set_num_threads64_", "openblas_get_corename64_"),
    ("openblas_get_num_threads", "openblas_set_num_threads", "openblas_get_corename"),
)


@cache
def openblas_libraries() -> tuple[tuple[str, Any, Any, Any], ...]:
    """(package, get_num_threads, set_num_threads, get_corename or None) of every OpenBLAS that
    numpy's and scipy's wheels bundle."""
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
            for get, put, core in _SYMBOLS:
                if hasattr(lib, get) and hasattr(lib, put):
                    name = getattr(lib, core, None)
                    if name is not None:
                        name.restype = ctypes.c_char_p
                    found.append((package.__name__, getattr(lib, get), getattr(lib, put), name))
                    break
    return tuple(found)


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def numerics() -> dict[str, Any]:
    """The machine's numerical identity, for a result's metadata."""
    import numpy

    try:
        from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    except ImportError:  # numpy 1.x
        from numpy.core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    return {
        "machine": platform.machine(),
        "cpu": cpu_model(),
        "numpy_simd_targets": [t for t in __cpu_dispatch__ if __cpu_features__.get(t)],
        "openblas": {
            package: (core().decode() if core is not None else "unknown")
            for package, _, _, core in openblas_libraries()
        },
        "numpy_config_blas": numpy.show_config(mode="dicts")
        .get("Build Dependencies", {})
        .get("blas", {})
        .get("version", ""),
    }
