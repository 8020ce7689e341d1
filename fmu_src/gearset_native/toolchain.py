"""Build side of the native library: numba cfuncs -> one LLVM module -> object file -> .so / .dll.

The IR is numba's own, optimised as numba optimises it for the in-process path, so the native
library runs the same instructions' arithmetic (IEEE, no fast-math). It is lowered for a
generic x86-64 (no host features) so the binary runs on any x86-64 machine; without fast-math,
vector width changes nothing in the results. The only symbols outside libc/libm it names are
the Python / numba runtime's error-path calls, defined by ``numba_runtime.c``.
"""

from __future__ import annotations

import shutil
import subprocess
import time
from collections.abc import Sequence
from pathlib import Path

import llvmlite.binding as ll

from .exports import EXPORTS, Export, build_cfuncs, header

LINUX = "x86_64-unknown-linux-gnu"
WINDOWS = "x86_64-pc-windows-gnu"
#: the generic x86-64 (SSE2 only): the library runs on any x86-64, whatever built it
CPU = "x86-64"
#: numba's own optimisation level (numba.core.config.OPT defaults to 3)
OPT_LEVEL = 3
RUNTIME_C = Path(__file__).with_name("numba_runtime.c")
#: the compiler of each target and the Debian package that installs it
COMPILERS = {LINUX: ("cc", "gcc"), WINDOWS: ("x86_64-w64-mingw32-gcc", "gcc-mingw-w64-x86-64")}


class ToolchainError(RuntimeError):
    """A tool the build needs is missing or failed."""


def _init_llvm() -> None:
    ll.initialize_native_target()  # the X86 target serves both triples
    ll.initialize_native_asmprinter()


def llvm_ir(exports: Sequence[Export] = EXPORTS) -> str:
    """The LLVM IR of every cfunc of ``exports`` in one module: each cfunc's C wrapper renamed to
    its C symbol (external, C linkage), everything else (the kernel's functions, numba's
    environment globals, NRT_incref/decref) internal, so the modules link without clashes and the
    library exports the table's symbols only."""
    _init_llvm()
    cfuncs = build_cfuncs(exports)
    merged: ll.ModuleRef | None = None
    for e in exports:
        cf = cfuncs[e.symbol]
        module = ll.parse_assembly(cf._library.get_llvm_str())
        module.get_function(cf.native_name).name = e.symbol
        for value in (*module.functions, *module.global_variables):
            if not value.is_declaration and value.name != e.symbol and value.linkage.name != "private":
                value.linkage = "internal"
        if merged is None:
            merged = module
        else:
            merged.link_in(module)
    assert merged is not None, "no exports"
    text = str(merged)
    if '"target-cpu"' in text or '"target-features"' in text:
        raise ToolchainError("numba's IR pins a CPU in function attributes: the object would not be generic")
    return text


def target_machine(triple: str) -> ll.TargetMachine:
    """A generic x86-64 target machine for ``triple``, position-independent code."""
    _init_llvm()
    target = ll.Target.from_triple(triple)
    return target.create_target_machine(cpu=CPU, features="", opt=OPT_LEVEL, reloc="pic", codemodel="default")


def emit_object(ir: str, triple: str, path: Path | str, exports: Sequence[Export] = EXPORTS) -> Path:
    """Write the object file of ``ir`` for ``triple`` (LINUX or WINDOWS) to ``path``. Unused
    internal functions are dropped first; on Windows the exported symbols are marked dllexport
    (then the linker exports those alone, not every global of the runtime)."""
    tm = target_machine(triple)
    module = ll.parse_assembly(ir)
    module.triple = triple
    module.data_layout = str(tm.target_data)
    if triple == WINDOWS:
        for e in exports:
            module.get_function(e.symbol).storage_class = "dllexport"
    module.verify()
    pb = ll.create_pass_builder(tm, ll.create_pipeline_tuning_options(speed_level=OPT_LEVEL))
    mpm = ll.ModulePassManager()
    mpm.add_global_dead_code_eliminate_pass()
    mpm.add_strip_dead_prototype_pass()
    mpm.run(module, pb)
    path = Path(path)
    path.write_bytes(tm.emit_object(module))
    return path


def missing_compilers(triples: Sequence[str]) -> list[str]:
    """What a build for ``triples`` lacks, one line per compiler, naming its Debian package."""
    out = []
    for triple in triples:
        try:
            _compiler(triple)
        except ToolchainError as exc:
            out.append(str(exc))
    return out


def _compiler(triple: str) -> str:
    name, package = COMPILERS[triple]
    found = shutil.which(name)
    if found is None:
        raise ToolchainError(
            f"the {triple} build needs {name}, which is not installed (Debian package {package})"
        )
    return found


def link_shared(
    objects: Sequence[Path | str],
    c_sources: Sequence[Path | str],
    triple: str,
    out: Path | str,
    include_dirs: Sequence[Path | str] = (),
) -> Path:
    """Link ``objects`` and ``c_sources`` into the shared library ``out`` for ``triple``: gcc on
    linux (every symbol must resolve: -z defs), mingw-w64 gcc for Windows with libgcc linked
    statically (so the DLL imports only Windows system DLLs)."""
    cc = _compiler(triple)
    flags = ["-shared", "-O2", *(f"-I{d}" for d in include_dirs)]
    if triple == LINUX:
        flags += ["-fPIC", "-Wl,-z,defs", "-Wl,--as-needed"]
        libs = ["-lm"]
    elif triple == WINDOWS:
        flags += ["-static-libgcc", "-Wl,--no-undefined"]
        libs = []
    else:
        raise ValueError(f"unsupported target {triple!r}; choose {LINUX} or {WINDOWS}")
    out = Path(out)
    cmd = [cc, *flags, "-o", str(out), *map(str, c_sources), *map(str, objects), *libs]
    run = subprocess.run(cmd, capture_output=True, text=True)
    if run.returncode != 0:
        raise ToolchainError(f"{' '.join(cmd)} failed:\n{run.stderr}")
    return out


def library_name(triple: str, stem: str = "gearset") -> str:
    """The file name of the library for ``triple``: gearset.so or gearset.dll."""
    return f"{stem}.dll" if triple == WINDOWS else f"{stem}.so"


def build(
    out_dir: Path | str,
    triples: Sequence[str] = (LINUX,),
    exports: Sequence[Export] = EXPORTS,
    stem: str = "gearset",
) -> dict[str, Path]:
    """Build the library of ``exports`` for each of ``triples`` in ``out_dir`` (with its object
    file and ``gearset_native.h``); the IR is compiled once for all targets. Returns the library
    path by triple. Checks every compiler first, so a missing one fails before numba compiles."""
    for triple in triples:
        _compiler(triple)
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "gearset_native.h").write_text(header(exports))
    ir = llvm_ir(exports)
    built = {}
    for triple in triples:
        obj = emit_object(ir, triple, out_dir / f"{stem}-{triple}.o", exports)
        lib = out_dir / library_name(triple, stem)
        built[triple] = link_shared([obj], [RUNTIME_C], triple, lib, [out_dir])
    return built


def timed_build(out_dir: Path | str, triples: Sequence[str] = (LINUX, WINDOWS)) -> dict[str, float]:
    """Seconds spent in each phase of ``build`` (numba compile, per-target object and link)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    ir = llvm_ir()
    times = {"numba": time.perf_counter() - t0}
    for triple in triples:
        t1 = time.perf_counter()
        obj = emit_object(ir, triple, out_dir / f"gearset-{triple}.o")
        t2 = time.perf_counter()
        link_shared([obj], [RUNTIME_C], triple, out_dir / library_name(triple))
        times[f"object {triple}"] = t2 - t1
        times[f"link {triple}"] = time.perf_counter() - t2
    return times
