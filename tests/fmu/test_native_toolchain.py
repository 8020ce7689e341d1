"""The native library (gearset_native): numba's cfuncs compiled ahead of time for a generic
x86-64 and linked with no Python. It must step the arenas exactly as the in-process numba
path does, depend on libc/libm alone, and (cross-compiled for win64, run under wine) agree
with the linux build."""

from __future__ import annotations

import ctypes
import json
import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import gearset
from gearset.stepper import C_INPUTS, views
from gearset_fmu.cosim import INPUTS, CoSimModel
from gearset_fmu.interface import build_model_inputs
from gearset_native import toolchain
from gearset_native.exports import I64, Export

from ..support import RATTLING

STEPS = 500
PER_PERIOD = 27.7  # communication steps per mesh period: off the internal grid on purpose
DRIVER_C = Path(toolchain.__file__).with_name("step_driver.c")

F64P = ctypes.POINTER(ctypes.c_double)
I64P = ctypes.POINTER(ctypes.c_int64)
ARENAS = [F64P, ctypes.c_int64, I64P, ctypes.c_int64]


def _model() -> CoSimModel:
    """The reference set rattling, with TE and a stiffness fluctuation: every step evaluates
    the harmonic basis of the mesh phase, so the kernel's sin and cos matter."""
    m = CoSimModel(*build_model_inputs(RATTLING))
    m.mesh_frequency = 0.6 * gearset.scales(m.network).frequency
    m.initialize(0.0)
    return m


def _comm_step(m: CoSimModel) -> float:
    return 2 * math.pi / m.mesh_frequency / PER_PERIOD


def _offset(m: CoSimModel, view: np.ndarray) -> int:
    """Where ``view`` (a window of the model's float arena) starts in it."""
    return (view.ctypes.data - m._reals.ctypes.data) // 8


def _load(path: Path) -> ctypes.CDLL:
    lib = ctypes.CDLL(str(path))
    lib.gearset_dostep.restype = ctypes.c_int64
    lib.gearset_dostep.argtypes = [*ARENAS, ctypes.c_double, ctypes.c_double]
    lib.gearset_outputs.restype = ctypes.c_int64
    lib.gearset_outputs.argtypes = [*ARENAS, F64P, ctypes.c_int64, ctypes.c_double]
    lib.gearset_feedthrough.restype = None
    lib.gearset_feedthrough.argtypes = ARENAS
    lib.gearset_runtime_failed.restype = ctypes.c_int
    lib.gearset_runtime_error_message.restype = ctypes.c_char_p
    return lib


def _arenas(reals: np.ndarray, ints: np.ndarray) -> tuple:
    return (reals.ctypes.data_as(F64P), reals.size, ints.ctypes.data_as(I64P), ints.size)


def _bits(a: np.ndarray) -> np.ndarray:
    return a.view(np.int64)


@pytest.fixture(scope="module")
def ir() -> str:
    return toolchain.llvm_ir()


@pytest.fixture(scope="module")
def native_dir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("native")


@pytest.fixture(scope="module")
def linux_so(ir, native_dir) -> Path:
    if shutil.which("cc") is None:
        pytest.skip("no C compiler (Debian package gcc)")
    obj = toolchain.emit_object(ir, toolchain.LINUX, native_dir / "gearset-linux.o")
    return toolchain.link_shared([obj], [toolchain.RUNTIME_C], toolchain.LINUX, native_dir / "gearset.so")


def test_so_steps_bit_for_bit_like_numba(linux_so):
    lib = _load(linux_so)
    m = _model()
    reals, ints = m._reals.copy(), m._ints.copy()
    h, t = _comm_step(m), 0.0
    torque = _offset(m, m._ctrl) + C_INPUTS[list(INPUTS).index("input_torque")]
    for k in range(STEPS):
        if k == STEPS // 2:  # an input changed between steps: the feedthrough
            m.input_torque = 1.25 * m.input_torque
            reals[torque] = m.input_torque
            lib.gearset_feedthrough(*_arenas(reals, ints))
            assert np.array_equal(_bits(reals), _bits(m._reals))
        assert lib.gearset_dostep(*_arenas(reals, ints), t, h) == 0, f"step {k}"
        m.step(t, h)
        assert np.array_equal(_bits(reals), _bits(m._reals)), f"the arenas differ after step {k}"
        t += h
    assert np.array_equal(ints, m._ints)

    y = np.array(m.y) * (1 + 1e-3)
    assert lib.gearset_outputs(*_arenas(reals, ints), y.ctypes.data_as(F64P), y.size, m._omega()) == 0
    m._evaluate_outputs(y)
    assert np.array_equal(_bits(reals), _bits(m._reals))

    native = lib.gearset_dostep(*_arenas(reals, ints), t, -1.0)
    numba_status = m.stepper()(t, -1.0)
    assert native == numba_status != 0
    assert np.array_equal(_bits(reals), _bits(m._reals))
    assert lib.gearset_runtime_failed() == 0


def _divide(a, b):
    return a // b  # raises ZeroDivisionError for b == 0


def test_exception_in_compiled_code_sets_the_runtime_flag(native_dir):
    """The error path reaches the runtime stubs: no crash, the flag says it, clear resets it."""
    exports = (Export("test_divide", _divide, I64(I64, I64), "int64_t test_divide(int64_t, int64_t)"),)
    out = native_dir / "raise"
    lib = ctypes.CDLL(str(toolchain.build(out, exports=exports, stem="raise")[toolchain.LINUX]))
    lib.test_divide.restype = ctypes.c_int64
    lib.test_divide.argtypes = [ctypes.c_int64, ctypes.c_int64]
    lib.gearset_runtime_error_message.restype = ctypes.c_char_p
    assert lib.test_divide(7, 2) == 3 and lib.gearset_runtime_failed() == 0
    lib.test_divide(7, 0)
    assert lib.gearset_runtime_failed() == 1
    assert lib.gearset_runtime_error_message()
    lib.gearset_runtime_clear()
    assert lib.gearset_runtime_failed() == 0
    assert "int64_t test_divide(int64_t, int64_t);" in (out / "gearset_native.h").read_text()


def _nm(*args: str) -> list[str]:
    run = subprocess.run(["nm", *args], capture_output=True, text=True, check=True)
    return [line.split()[-1].split("@")[0] for line in run.stdout.splitlines() if line.strip()]


GLIBC = [Path("/lib/x86_64-linux-gnu") / name for name in ("libc.so.6", "libm.so.6")]
#: weak references of gcc's crtbegin/crtend (transactional memory, gprof): left unresolved
CRT_WEAK = {"_ITM_deregisterTMCloneTable", "_ITM_registerTMCloneTable", "__gmon_start__"}


def test_so_depends_on_libc_and_libm_only(linux_so):
    if shutil.which("nm") is None or shutil.which("readelf") is None or not all(p.exists() for p in GLIBC):
        pytest.skip("needs binutils (nm, readelf) and glibc at /lib/x86_64-linux-gnu")
    glibc = {name for lib in GLIBC for name in _nm("-D", "--defined-only", str(lib))}
    undefined = set(_nm("-D", "--undefined-only", str(linux_so)))
    assert undefined - glibc - CRT_WEAK == set()
    assert {"floor", "memset"} <= undefined  # the list is the kernel's, not empty
    assert not {"sin", "cos", "sincos"} & undefined  # gearset.trig: no C library trigonometry
    dynamic = subprocess.run(["readelf", "-d", str(linux_so)], capture_output=True, text=True, check=True)
    needed = {line.split("[")[1].rstrip("]") for line in dynamic.stdout.splitlines() if "(NEEDED)" in line}
    assert needed <= {"libc.so.6", "libm.so.6"}
    assert b"libpython" not in linux_so.read_bytes()
    exported = set(_nm("-D", "--defined-only", str(linux_so)))
    assert exported == {e.symbol for e in toolchain.EXPORTS} | {
        "gearset_runtime_failed",
        "gearset_runtime_clear",
        "gearset_runtime_error_message",
    }


# --- windows: the same IR for win64, run under wine ------------------------------------------------

PROBE_C = r"""
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
/* probe ARGS OUT: sin, cos and sincos (sin, cos) of each double of ARGS, 4 doubles each */
void sincos(double, double *, double *);
int main(int argc, char **argv) {
    FILE *in = fopen(argv[1], "rb"), *out = fopen(argv[2], "wb");
    double x, r[4];
    while (fread(&x, 8, 1, in) == 1) {
        r[0] = sin(x); r[1] = cos(x); sincos(x, &r[2], &r[3]);
        fwrite(r, 8, 4, out);
    }
    fclose(out);
    return 0;
}
"""
#: a sincos the probe can call on Windows too (mingw-w64 has one; declared here for both)
MINGW = "x86_64-w64-mingw32-gcc"


def _wine_env(prefix: Path) -> dict[str, str]:
    quiet = {"WINEDEBUG": "-all", "WINEPREFIX": str(prefix), "WINEDLLOVERRIDES": "mscoree,mshtml="}
    return {**os.environ, **quiet}


def _run(cmd: list[str], cwd: Path, env: dict[str, str] | None = None) -> str:
    run = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, f"{cmd}: {run.returncode}\n{run.stdout}\n{run.stderr}"
    return run.stdout


def _ulps(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a - b| in units in the last place of the larger."""
    return np.abs(a - b) / np.spacing(np.maximum(np.abs(a), np.abs(b)))


def test_dll_under_wine_against_the_so(ir, linux_so, native_dir):
    """The win64 DLL, driven by the same C driver under wine, against the .so: bit-identical,
    although the two C libraries' sin and cos differ (the probe shows it: mingw-w64 evaluates
    them with the x87 instructions), because the kernel computes its own (gearset.trig). The
    comparison and the probe are printed (pytest -s) and written to wine_comparison.json.
    About 10 s beyond the shared IR build (wine's first start in a fresh prefix included)."""
    missing = [tool for tool in (MINGW, "wine", "cc") if shutil.which(tool) is None]
    if missing:
        pytest.skip(f"needs {missing} (Debian packages gcc-mingw-w64-x86-64, wine64, gcc)")
    d = native_dir / "wine"
    d.mkdir()
    obj = toolchain.emit_object(ir, toolchain.WINDOWS, d / "gearset-win64.o")
    dll = toolchain.link_shared([obj], [toolchain.RUNTIME_C], toolchain.WINDOWS, d / "gearset.dll")
    objdump = MINGW.replace("gcc", "objdump")
    imports = subprocess.run([objdump, "-p", str(dll)], capture_output=True, text=True, check=True)
    dlls = {line.split(":")[1].strip() for line in imports.stdout.splitlines() if "DLL Name:" in line}
    assert dlls <= {"KERNEL32.dll", "msvcrt.dll"}, dlls
    _run([MINGW, "-O2", "-static-libgcc", "-o", "driver.exe", str(DRIVER_C)], d)
    _run(["cc", "-O2", "-o", "driver", str(DRIVER_C), "-ldl"], d)
    (d / "probe.c").write_text(PROBE_C)
    _run([MINGW, "-O2", "-fno-builtin", "-o", "probe.exe", "probe.c"], d)
    _run(["cc", "-O2", "-fno-builtin", "-o", "probe", "probe.c", "-lm"], d)

    m = _model()
    m._reals.tofile(d / "reals.bin")
    m._ints.tofile(d / "ints.bin")
    h = repr(_comm_step(m))
    args = ["reals.bin", "ints.bin"]
    linux_out = _run(["./driver", str(linux_so), *args, "linux.traj", "0.0", h, str(STEPS)], d)
    env = _wine_env(d / "prefix")
    wine_out = _run(["wine", "driver.exe", "gearset.dll", *args, "wine.traj", "0.0", h, str(STEPS)], d, env)
    assert linux_out.strip() == wine_out.strip() == f"steps {STEPS} failed 0"

    lin = np.fromfile(d / "linux.traj").reshape(STEPS, -1)
    win = np.fromfile(d / "wine.traj").reshape(STEPS, -1)
    differs = np.flatnonzero(np.any(_bits(lin) != _bits(win), axis=1))
    slots = np.flatnonzero(np.any(_bits(lin) != _bits(win), axis=0))
    n = m.system.n_dof
    y0 = _offset(m, m._y)
    state = slice(y0, y0 + 2 * n + 1)
    gap = np.where(_bits(lin) == _bits(win), 0.0, np.abs(lin - win))  # NaN where one is NaN
    gap = np.nan_to_num(gap.max(axis=0), nan=np.inf)
    # each piece of the arena (state, outputs, cycle statistics...) against its own magnitude:
    # a Fourier coefficient that is zero but for rounding (1e-21) is no scale of its own
    pieces = {}
    for name, view in views(m._reals, m._ints)._asdict().items():
        if isinstance(view, np.ndarray) and view.ndim == 1 and view.size:
            at = _offset(m, view)
            magnitude = np.nanmax(np.abs(lin[:, at : at + view.size]), initial=0.0)
            pieces[name] = float(gap[at : at + view.size].max() / max(magnitude, np.finfo(float).tiny))

    # the math functions at arguments the kernel evaluates them at: harmonics of the mesh phase
    phases = lin[:, y0 + 2 * n]
    probe_args = np.concatenate([(phases[:, None] * np.arange(1, 9)).ravel(), np.linspace(0, 1e4, 20001)])
    probe_args.tofile(d / "args.bin")
    _run(["./probe", "args.bin", "probe-linux.bin"], d)
    _run(["wine", "probe.exe", "args.bin", "probe-wine.bin"], d, env)
    p_lin = np.fromfile(d / "probe-linux.bin").reshape(-1, 4)
    p_win = np.fromfile(d / "probe-wine.bin").reshape(-1, 4)
    math_diff = {
        name: {
            "differ": int(np.count_nonzero(a != b)),
            "max_abs": float(np.abs(a - b).max()),
            "max_ulp": float(_ulps(a, b).max()),
            "worst_argument": float(probe_args[np.argmax(_ulps(a, b))]),
        }
        for name, a, b in zip(("sin", "cos", "sincos.sin", "sincos.cos"), p_lin.T, p_win.T)
    }
    report = {
        "steps": STEPS,
        "bit_identical": differs.size == 0,
        "steps_that_differ": int(differs.size),
        "first_step_that_differs": int(differs[0]) if differs.size else None,
        "arena_slots_that_differ": int(slots.size),
        "state_slots_that_differ": int(np.count_nonzero(gap[state])),
        "max_difference_relative_to_piece_magnitude": {k: v for k, v in pieces.items() if v},
        "math_arguments": int(probe_args.size),
        "math_linux_vs_wine": math_diff,
        "dll_imports": sorted(dlls),
    }
    (native_dir / "wine_comparison.json").write_text(json.dumps(report, indent=2))
    print(json.dumps(report, indent=2))
    assert differs.size == 0, report
    # the identity is the kernel's doing: the C libraries' own functions do differ
    assert any(v["differ"] for v in math_diff.values()), math_diff
    assert np.ptp(lin[:, y0]) > 0  # the state moved
