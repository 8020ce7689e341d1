"""Compilation of the kernel: numba when present, the same source interpreted otherwise.

``register_jitable`` marks a function callable from compiled code and from plain Python alike;
without numba (or with GEARSET_DISABLE_NUMBA=1) it leaves the function as it is, so both paths
run the identical arithmetic and give the same answer to rounding.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

try:  # numba is optional: the interpreted path gives the same answer, only slower.
    import numba
    from numba.extending import register_jitable

    HAVE_NUMBA = os.environ.get("GEARSET_DISABLE_NUMBA", "") != "1"
    _WHY_INTERPRETED = "numba is disabled (GEARSET_DISABLE_NUMBA=1)"
except ImportError:  # pragma: no cover - exercised on machines without numba
    numba = None
    HAVE_NUMBA = False
    _WHY_INTERPRETED = "numba is not installed (pip install numba)"

    def register_jitable(*args, **kwargs):  # type: ignore[no-redef]
        return args[0] if args and callable(args[0]) else (lambda fn: fn)


#: what users are told once when the kernel runs interpreted
INTERPRETED_WARNING = (
    f"{_WHY_INTERPRETED}: the time-domain kernel runs interpreted, about 80x slower than compiled"
)


def compiled(fn):
    """An entry point compiled by numba (cached next to its source file)."""
    return numba.njit(cache=True, nogil=True)(fn)


def drop_stale_caches(package: Path, sources: tuple[str, ...]) -> None:
    """numba keys a cached function on its own file only, so a cached entry point would keep an
    old copy of a function it calls from another file (the mesh element, say). The kernel's
    ``sources`` (module names in ``package``) are therefore stamped together: when any of them
    changes, the cached entry points beside them are dropped and compiled afresh. A folder that
    cannot be written is left alone (numba does not cache there either)."""
    digest = hashlib.sha256(b"".join((package / f"{name}.py").read_bytes() for name in sources)).hexdigest()
    cache = package / "__pycache__"
    stamp = cache / "kernel-sources.sha256"
    try:
        if stamp.read_text() == digest:
            return
    except OSError:
        pass
    try:
        for name in sources:
            for path in cache.glob(f"{name}.*.nb[ic]"):
                path.unlink(missing_ok=True)
        cache.mkdir(exist_ok=True)
        stamp.write_text(digest)
    except OSError:
        pass
