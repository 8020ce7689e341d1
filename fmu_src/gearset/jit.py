"""Compilation of the kernel: numba when present, the same source interpreted otherwise.

``register_jitable`` marks a function callable from compiled code and from plain Python alike;
without numba (or with GEARSET_DISABLE_NUMBA=1) it leaves the function as it is, so both paths
run the identical arithmetic and give the same answer to rounding.
"""

from __future__ import annotations

import functools
import hashlib
import os
from pathlib import Path

import numpy as np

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


def borrowed(array):
    """``array`` itself, for code that only reads and writes it during one call. Compiled, it is
    a view that owns no reference: numba counts references to every array a function keeps,
    with an atomic operation each time, and a view of a borrowed array is free. Only for
    arrays the caller holds for the whole call (a compiled entry point's arguments)."""
    return array


def matrix(flat, rows: int, cols: int):
    """The first ``rows * cols`` entries of the contiguous 1-D ``flat`` as a C-ordered
    rows x cols view; compiled, without the generic reshape's out-of-line call and, like
    ``borrowed``, owning no reference (the same rule applies)."""
    return flat[: rows * cols].reshape((rows, cols))


def window(flat, start: int, size: int):
    """``flat[start : start + size]`` of the contiguous 1-D ``flat`` (0 <= start, start + size <=
    its length: not checked); compiled, a view built in place of the generic slice's bounds
    arithmetic and, like ``borrowed``, owning no reference (the same rule applies)."""
    return flat[start : start + size]


if numba is not None:
    from numba.core import cgutils, types
    from numba.extending import intrinsic, overload

    @intrinsic
    def _borrowed(typingctx, array):
        def codegen(context, builder, signature, args):
            source = context.make_array(array)(context, builder, value=args[0])
            view = context.make_array(array)(context, builder)
            for field in ("parent", "nitems", "itemsize", "data", "shape", "strides"):
                setattr(view, field, getattr(source, field))
            view.meminfo = cgutils.get_null_value(view.meminfo.type)
            return view._getvalue()

        return array(array), codegen

    def _view(context, builder, flat, value, first, shape):
        """A C-ordered view of ``shape`` (intp values) on the data of the 1-D array ``value`` (of
        type ``flat``) from element ``first``, owning no reference."""
        source = context.make_array(flat)(context, builder, value=value)
        view = context.make_array(types.Array(flat.dtype, len(shape), "C"))(context, builder)
        size = context.get_abi_sizeof(context.get_data_type(flat.dtype))
        strides = [context.get_constant(types.intp, size)]
        for extent in reversed(shape[1:]):
            strides.insert(0, builder.mul(extent, strides[0]))
        context.populate_array(
            view,
            data=builder.gep(source.data, [first]),
            shape=cgutils.pack_array(builder, shape),
            strides=cgutils.pack_array(builder, strides),
            itemsize=strides[-1],
            meminfo=cgutils.get_null_value(source.meminfo.type),
            parent=source.parent,
        )
        return view._getvalue()

    def _intp(context, builder, values):
        intp = context.get_value_type(types.intp)
        return [builder.sext(a, intp) if a.type.width < intp.width else a for a in values]

    @intrinsic
    def _matrix(typingctx, flat, rows, cols):
        def codegen(context, builder, signature, args):
            zero = context.get_constant(types.intp, 0)
            return _view(context, builder, flat, args[0], zero, _intp(context, builder, args[1:]))

        return types.Array(flat.dtype, 2, "C")(flat, rows, cols), codegen

    @intrinsic
    def _window(typingctx, flat, start, size):
        def codegen(context, builder, signature, args):
            first, count = _intp(context, builder, args[1:])
            return _view(context, builder, flat, args[0], first, [count])

        return types.Array(flat.dtype, 1, "C")(flat, start, size), codegen

    @overload(window)
    def _window_impl(flat, start, size):
        return lambda flat, start, size: _window(flat, start, size)

    @overload(borrowed)
    def _borrowed_impl(array):
        return lambda array: _borrowed(array)

    @overload(matrix)
    def _matrix_impl(flat, rows, cols):
        return lambda flat, rows, cols: _matrix(flat, rows, cols)


#: what users are told once when the kernel runs interpreted
INTERPRETED_WARNING = (
    f"{_WHY_INTERPRETED}: the time-domain kernel runs interpreted, about 80x slower than compiled"
)


def compiled(fn):
    """An entry point compiled by numba (cached next to its source file)."""
    return numba.njit(cache=True, nogil=True)(fn)


#: calls of a set-up function that run interpreted before it is compiled (see ``setup_entry``):
#: about what compiling it from nothing costs (tens of seconds) in interpreted calls (0.1 s each)
COMPILE_AFTER = 200


#: results a pure set-up function remembers (a few models' worth)
REMEMBERED = 64


class _SetupEntry:
    """A set-up function called from Python: interpreted for its first COMPILE_AFTER calls in a
    process, compiled by numba from then on (and cached like the kernel's entry points). A
    ``pure`` one (its result a function of its arguments' values alone, which it does not
    change) remembers its last results by the exact bytes of its arguments and hands out
    copies, so a study that rebuilds the same model pays once."""

    def __init__(self, fn, pure: bool) -> None:
        self.py_func = fn
        self.calls = 0
        self.compiled = None
        self.remembered = functools.lru_cache(maxsize=REMEMBERED)(self._by_key) if pure else None
        self._arguments: dict = {}
        functools.update_wrapper(self, fn)

    def __call__(self, *args):
        if self.remembered is None:
            return self._run(args)
        key = tuple(
            (a.tobytes(), a.shape, a.dtype.str) if isinstance(a, np.ndarray) else (type(a), a) for a in args
        )
        self._arguments[key] = args
        try:
            result = self.remembered(key)
        finally:
            self._arguments.pop(key, None)
        return tuple(r.copy() if isinstance(r, np.ndarray) else r for r in result)

    def _by_key(self, key):
        return self._run(self._arguments[key])

    def _run(self, args):
        if self.compiled is not None:
            return self.compiled(*args)
        self.calls += 1
        if HAVE_NUMBA and self.calls > COMPILE_AFTER:
            self.compiled = numba.njit(cache=True, nogil=True)(self.py_func)
            return self.compiled(*args)
        with np.errstate(over="ignore"):  # numpy's scalars warn where compiled floats are silent
            return self.py_func(*args)


def setup_entry(fn, pure: bool = False):
    """A set-up function as Python calls it. The set-up runs once per model and costs tens of
    milliseconds interpreted, while compiling it costs tens of seconds: so a process that builds
    a few models (an FMU instance, a sweep, a small grid) never compiles it, and one that builds
    many (a map's grid) compiles it after COMPILE_AFTER. The two give the same bits (IEEE
    arithmetic, no fast-math, gearset.exact_linalg's sums), which the tests check. ``pure``: see
    _SetupEntry."""
    return _SetupEntry(fn, pure)


def bound_call(fn, leading: tuple, trailing: tuple):
    """``fn`` with its ``leading`` arguments bound, called with the rest (of the types of the
    examples ``trailing``). Compiled, it calls the overload for exactly those types: numba's
    dispatcher would look the types of every argument up again at each call."""
    if numba is not None and isinstance(fn, numba.core.registry.CPUDispatcher):
        fn = fn.compile(tuple(numba.typeof(a) for a in (*leading, *trailing)))
    return functools.partial(fn, *leading)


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
