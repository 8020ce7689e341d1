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


def cache_folders(package: Path) -> list[Path]:
    """Every folder numba may cache the kernel of ``package`` in: ``NUMBA_CACHE_DIR``'s (when
    set), the package's __pycache__, and the user-wide one (where numba goes when the package
    cannot be written), each under numba's own subfolder name for the package."""
    folders = [package / "__pycache__"]
    if numba is None:
        return folders
    from numba.core import caching, config

    sub = caching._CacheLocator.get_suitable_cache_subpath(str(package / "jit.py"))
    if config.CACHE_DIR:
        folders.insert(0, Path(config.CACHE_DIR) / sub)
    folders.append(Path(caching.AppDirs(appname="numba", appauthor=False).user_cache_dir) / sub)
    return folders


def drop_stale_caches(package: Path, sources: tuple[str, ...]) -> None:
    """numba keys a cached function on its own file only, so a cached entry point would keep an
    old copy of a function it calls from another file (the mesh element, say). The kernel's
    ``sources`` (module names in ``package``) are therefore stamped together, in every folder
    numba may cache them in (``cache_folders``): when any of them changes, the cached entry
    points there are dropped and compiled afresh. A folder that cannot be written is left
    alone (numba does not cache there either)."""
    digest = hashlib.sha256(b"".join((package / f"{name}.py").read_bytes() for name in sources)).hexdigest()
    for cache in cache_folders(package):
        if cache.is_dir() or cache.parent == package:
            _drop_if_stale(cache, sources, digest)


def _drop_if_stale(cache: Path, sources: tuple[str, ...], digest: str) -> None:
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
