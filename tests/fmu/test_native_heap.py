"""The native library's heap (numba's NRT on malloc/free, numba_runtime.c): compiled code that
makes arrays (temporaries, results returned between functions, tuples of them, the set-up's
linear algebra) runs from C as it runs in-process, bit for bit, call after call; releases all
it allocated (LeakSanitizer); reports an exhausted heap through the runtime's flag; and does the
same as a win64 DLL under wine."""

from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
from pathlib import Path

import numba
import numpy as np
import pytest
from numba import carray
from numba.extending import register_jitable

from gearset import exact_linalg
from gearset.assembly import assemble
from gearset.jit import matrix, window
from gearset.presets.reference import RavigneauxDesign
from gearset_native import toolchain
from gearset_native.exports import F64P, I64, Export

CALLS = 10_000
MINGW = "x86_64-w64-mingw32-gcc"
NRT = {"NRT_Allocate", "NRT_Free", "NRT_MemInfo_alloc", "NRT_MemInfo_alloc_aligned", "NRT_MemInfo_call_dtor"}


@register_jitable
def _scaled(x, k):
    out = np.empty(x.shape[0])  # a runtime size
    for i in range(x.shape[0]):
        out[i] = x[i] * k
    return out


@register_jitable
def _pair(x):
    """A tuple of arrays, one of them from a nested call, one built by an array expression."""
    a = _scaled(x, 2.0)
    b = np.zeros(x.shape[0] + 1)
    b[:-1] = a + x  # the sum is a temporary
    b[1:] = b[:-1]  # overlapping: numba copies the source first (NRT_Allocate, NRT_Free)
    return a, b


@register_jitable
def _grown(x, times):
    """An array regrown ``times`` times: each step allocates and drops the previous one."""
    acc = np.zeros(1)
    for k in range(times):
        longer = np.empty(acc.shape[0] + 1)
        longer[:-1] = acc
        longer[-1] = x[k % x.shape[0]] * k
        acc = longer
    return acc


@register_jitable
def heap_toy(x):
    """Every result of the toy in one array: _pair's two, _grown's, and a sum over them."""
    a, b = _pair(x)
    g = _grown(x, 3 * x.shape[0])
    out = np.empty(a.shape[0] + b.shape[0] + g.shape[0] + 1)
    out[: a.shape[0]] = a
    out[a.shape[0] : a.shape[0] + b.shape[0]] = b
    out[a.shape[0] + b.shape[0] : -1] = g
    out[-1] = exact_linalg.fsum(g) + exact_linalg.dot(a, b)
    return out


@register_jitable
def setup_linalg(packed):
    """The set-up's linear algebra on [n, K (n x n), M (n x n)]: w2 and X of K X = M X w2, the
    singular values of K and M^-1, in one array. (The matrices are views made by gearset.jit:
    numba's generic reshape calls numba_attempt_nocopy_reshape, which the runtime lacks.)"""
    n = int(packed[0])
    k = matrix(window(packed, 1, n * n), n, n)
    m = matrix(window(packed, 1 + n * n, n * n), n, n)
    w2, x = exact_linalg.generalized_sym_eig(k, m)
    _, s, _ = exact_linalg.svd(k)
    mi = exact_linalg.inv(m)
    out = np.empty(2 * n + 2 * n * n)
    for i in range(n):
        out[i] = w2[i]
        out[n + n * n + i] = s[i]
        for j in range(n):
            out[n + n * i + j] = x[i, j]
            out[2 * n + n * n + n * i + j] = mi[i, j]
    return out


def _export(fn):
    def wrapper(inp, n_in, out, n_out):
        result = fn(carray(inp, n_in))
        if result.shape[0] > n_out:
            return -1
        o = carray(out, n_out)
        for i in range(result.shape[0]):
            o[i] = result[i]
        return result.shape[0]

    return wrapper


EXPORTS = tuple(
    Export(
        name, _export(fn), I64(F64P, I64, F64P, I64), f"int64_t {name}(double *, int64_t, double *, int64_t)"
    )
    for name, fn in (("heap_toy", heap_toy), ("setup_linalg", setup_linalg))
)

#: a host for the tests: calls one export CALLS times and checks every result against the first
DRIVER_C = r"""
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if defined(_WIN32)
#include <windows.h>
#define OPEN_LIBRARY(path) ((void *)LoadLibraryA(path))
#define SYMBOL(lib, name) ((void *)GetProcAddress((HMODULE)(lib), name))
#else
#include <dlfcn.h>
#define OPEN_LIBRARY(path) dlopen(path, RTLD_NOW | RTLD_LOCAL)
#define SYMBOL(lib, name) dlsym(lib, name)
#endif
typedef int64_t (*export_fn)(double *, int64_t, double *, int64_t);
typedef int (*failed_fn)(void);
/* heap_driver LIBRARY SYMBOL INPUT N_OUT CALLS OUTPUT: prints "status S differ D failed F" */
int main(int argc, char **argv) {
    if (argc != 7) return 2;
    void *lib = OPEN_LIBRARY(argv[1]);
    if (lib == NULL) return 3;
    export_fn f = (export_fn)SYMBOL(lib, argv[2]);
    failed_fn failed = (failed_fn)SYMBOL(lib, "gearset_runtime_failed");
    if (f == NULL || failed == NULL) return 3;
    FILE *in = fopen(argv[3], "rb");
    if (in == NULL) return 4;
    double buffer[4096];
    int64_t n_in = (int64_t)fread(buffer, 8, 4096, in);
    fclose(in);
    int64_t n_out = strtoll(argv[4], NULL, 10);
    long calls = strtol(argv[5], NULL, 10), differ = 0;
    double *first = calloc((size_t)n_out, 8), *out = calloc((size_t)n_out, 8);
    if (first == NULL || out == NULL) return 4;
    int64_t status = f(buffer, n_in, first, n_out);
    for (long k = 1; k < calls; k++) {
        memset(out, 0, (size_t)n_out * 8);
        if (f(buffer, n_in, out, n_out) != status || memcmp(out, first, (size_t)n_out * 8) != 0) differ++;
    }
    FILE *o = fopen(argv[6], "wb");
    if (o == NULL || fwrite(first, 8, (size_t)n_out, o) != (size_t)n_out) return 4;
    fclose(o);
    printf("status %lld differ %ld failed %d\n", (long long)status, differ, failed());
    free(first);
    free(out);
    return 0;
}
"""


def _model_input() -> np.ndarray:
    """The reference design's mesh stiffness matrix and mass matrix, packed for setup_linalg."""
    s = assemble(RavigneauxDesign().network())
    k = exact_linalg.matmul(s.mesh_matrix.T, s.mean_stiffness[:, None] * s.mesh_matrix) + np.diag(
        s.support_stiffness
    )
    return np.concatenate(([float(s.n_dof)], k.ravel(), s.mass.ravel()))


def _inputs() -> dict[str, np.ndarray]:
    return {"heap_toy": np.linspace(-1.3, 2.9, 11), "setup_linalg": _model_input()}


def _in_process(name: str, x: np.ndarray) -> np.ndarray:
    """The export's result in this process, compiled by numba (its own heap)."""
    return numba.njit({"heap_toy": heap_toy, "setup_linalg": setup_linalg}[name])(x)


def _run(
    cmd: list[str], cwd: Path, env: dict | None = None, check: bool = True
) -> subprocess.CompletedProcess:
    run = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    if check:
        assert run.returncode == 0, f"{cmd}: {run.returncode}\n{run.stdout}\n{run.stderr}"
    return run


def _bits(a: np.ndarray) -> np.ndarray:
    return a.view(np.int64)


@pytest.fixture(scope="module")
def built(tmp_path_factory) -> dict:
    """The exports' IR, object and linux library, the driver, and each input with its in-process
    result (written next to them)."""
    if shutil.which("cc") is None:
        pytest.skip("no C compiler (Debian package gcc)")
    d = tmp_path_factory.mktemp("heap")
    ir = toolchain.llvm_ir(EXPORTS)
    obj = toolchain.emit_object(ir, toolchain.LINUX, d / "heap-linux.o", EXPORTS)
    so = toolchain.link_shared([obj], [toolchain.RUNTIME_C], toolchain.LINUX, d / "heap.so")
    (d / "driver.c").write_text(DRIVER_C)
    _run(["cc", "-O2", "-o", "driver", "driver.c", "-ldl"], d)
    cases = {}
    for name, x in _inputs().items():
        x.tofile(d / f"{name}.in")
        cases[name] = (x, _in_process(name, x))
    return {"dir": d, "ir": ir, "object": obj, "so": so, "cases": cases}


def _drive(
    built: dict,
    library: Path,
    name: str,
    calls: int,
    driver: str = "./driver",
    env=None,
    check=True,
    given=None,
):
    """Run ``name`` of ``library`` ``calls`` times through ``driver`` on its input (or the file
    ``given``): the driver's run and the first call's output."""
    d = built["dir"]
    n_out = built["cases"][name][1].size
    out = f"{library.stem}-{name}.out"
    where = library.name if driver.startswith("wine") else str(library)  # wine: the DLL's folder is cwd
    run = _run(
        [*driver.split(), where, name, given or f"{name}.in", str(n_out), str(calls), out], d, env, check
    )
    return run, (np.fromfile(d / out) if (d / out).exists() else None)


def test_the_heap_symbols_are_numbas_and_the_library_needs_libc_alone(built):
    if shutil.which("nm") is None:
        pytest.skip("needs binutils (nm)")
    undefined = subprocess.run(["nm", "-u", str(built["object"])], capture_output=True, text=True, check=True)
    names = {line.split()[-1] for line in undefined.stdout.splitlines()}
    assert {n for n in names if n.startswith("NRT_")} == NRT
    dynamic = subprocess.run(
        ["nm", "-D", "--undefined-only", str(built["so"])], capture_output=True, text=True, check=True
    )
    needed = {line.split()[-1].split("@")[0] for line in dynamic.stdout.splitlines()}
    assert {"malloc", "free"} <= needed
    assert not {n for n in needed if n.startswith(("NRT_", "Py", "numba_"))}


@pytest.mark.parametrize("name", ["heap_toy", "setup_linalg"])
def test_arrays_made_in_compiled_code_come_back_bit_for_bit_call_after_call(built, name):
    x, want = built["cases"][name]
    run, got = _drive(built, built["so"], name, CALLS)
    assert run.stdout.split() == ["status", str(want.size), "differ", "0", "failed", "0"]
    assert np.array_equal(_bits(got), _bits(want))
    assert np.ptp(want) > 0  # a result, not zeros


def test_an_exhausted_heap_sets_the_flag_and_returns(built):
    lib = ctypes.CDLL(str(built["so"]))
    lib.heap_toy.restype = ctypes.c_int64
    lib.heap_toy.argtypes = [ctypes.c_void_p, ctypes.c_int64, ctypes.c_void_p, ctypes.c_int64]
    lib.gearset_runtime_failed.restype = ctypes.c_int
    lib.gearset_runtime_error_message.restype = ctypes.c_char_p
    x, out = np.ones(4), np.zeros(64)
    assert lib.heap_toy(x.ctypes.data, x.size, out.ctypes.data, out.size) > 0
    assert lib.gearset_runtime_failed() == 0
    # 2^44 doubles (128 TiB) is more than any heap grants: _scaled's np.empty fails first, before
    # anything reads the (short) input
    assert lib.heap_toy(x.ctypes.data, 1 << 44, out.ctypes.data, out.size) == 0
    assert lib.gearset_runtime_failed() == 1
    assert lib.gearset_runtime_error_message() == b"out of memory in compiled code"
    lib.gearset_runtime_clear()
    assert lib.heap_toy(x.ctypes.data, x.size, out.ctypes.data, out.size) > 0  # and runs on


#: the control of the leak check: the same runtime with every free left out
LEAKY_RUNTIME_C = """
#include <stdlib.h>
#define free(pointer) ((void)(pointer))
#include "numba_runtime.c"
"""


def test_no_leak_and_no_memory_error_under_address_sanitizer(built):
    """The driver and the runtime built with -fsanitize=address (LeakSanitizer on at exit):
    nothing reported after CALLS calls of each export, nor after calls that raise half way
    (numba releases what the raising functions held). The control, a runtime that never
    frees, must be reported, or the check could not see a leak."""
    d = built["dir"]
    asan = ["cc", "-g", "-O1", "-fsanitize=address", "-fno-omit-frame-pointer"]
    probe = _run([*asan, "-o", "driver-asan", "driver.c", "-ldl"], d, check=False)
    if probe.returncode != 0:
        pytest.skip(f"no AddressSanitizer runtime (Debian package libasan8): {probe.stderr[-300:]}")
    runtime = str(toolchain.RUNTIME_C)
    _run([*asan, "-shared", "-fPIC", "-o", "heap-asan.so", runtime, str(built["object"]), "-lm"], d)
    (d / "leaky.c").write_text(LEAKY_RUNTIME_C)
    include = f"-I{toolchain.RUNTIME_C.parent}"
    _run(
        [*asan, "-shared", "-fPIC", include, "-o", "heap-leaky.so", "leaky.c", str(built["object"]), "-lm"], d
    )
    env = {**os.environ, "ASAN_OPTIONS": "detect_leaks=1:halt_on_error=1"}
    for name in ("heap_toy", "setup_linalg"):
        run, got = _drive(built, d / "heap-asan.so", name, CALLS, "./driver-asan", env, check=False)
        assert run.returncode == 0 and "Sanitizer" not in run.stderr, run.stderr[-3000:]
        assert np.array_equal(_bits(got), _bits(built["cases"][name][1]))
        leaky, _ = _drive(built, d / "heap-leaky.so", name, 100, "./driver-asan", env, check=False)
        assert leaky.returncode != 0 and "ERROR: LeakSanitizer: detected memory leaks" in leaky.stderr
    x = built["cases"]["setup_linalg"][0].copy()
    n = int(x[0])
    x[1 + n * n :] *= -1.0  # M negative definite: cholesky raises after the set-up allocated
    x.tofile(d / "indefinite.in")
    run, _ = _drive(
        built, d / "heap-asan.so", "setup_linalg", 1000, "./driver-asan", env, False, "indefinite.in"
    )
    assert run.returncode == 0 and "Sanitizer" not in run.stderr, run.stderr[-3000:]
    assert run.stdout.split() == ["status", "0", "differ", "0", "failed", "1"]


def test_the_win64_dll_under_wine_gives_the_same_bits(built):
    missing = [tool for tool in (MINGW, "wine") if shutil.which(tool) is None]
    if missing:
        pytest.skip(f"needs {missing} (Debian packages gcc-mingw-w64-x86-64, wine64)")
    d = built["dir"]
    obj = toolchain.emit_object(built["ir"], toolchain.WINDOWS, d / "heap-win64.o", EXPORTS)
    dll = toolchain.link_shared([obj], [toolchain.RUNTIME_C], toolchain.WINDOWS, d / "heap.dll")
    _run([MINGW, "-O2", "-static-libgcc", "-o", "driver.exe", "driver.c"], d)
    env = {
        **os.environ,
        "WINEDEBUG": "-all",
        "WINEPREFIX": str(d / "prefix"),
        "WINEDLLOVERRIDES": "mscoree,mshtml=",
    }
    for name in ("heap_toy", "setup_linalg"):
        want = built["cases"][name][1]
        run, got = _drive(built, dll, name, CALLS, "wine ./driver.exe", env)
        assert run.stdout.split() == ["status", str(want.size), "differ", "0", "failed", "0"]
        assert np.array_equal(_bits(got), _bits(want))
