"""The environment a host without Python (a C master, Simulink, Dymola, OpenModelica) needs to
run the FMU: pythonfmu's library links no libpython and starts an interpreter of its own, which
must be this environment's, with numpy, scipy and numba importable."""

from __future__ import annotations

import importlib.util
import site
import sys
import sysconfig
from dataclasses import dataclass
from pathlib import Path

#: what the FMU imports from the host's Python (pythonfmu itself is bundled in the FMU)
REQUIRED_MODULES = ("numpy", "scipy")
#: without numba the kernel runs interpreted, about 80x slower (the FMU logs a warning)
RECOMMENDED_MODULES = ("numba",)


@dataclass(frozen=True)
class HostEnvironment:
    """libpython: the shared interpreter library to preload (LD_PRELOAD). python_home: the
    interpreter's installation prefix (PYTHONHOME), where its standard library lives.
    python_path: the folders holding numpy, scipy and numba (PYTHONPATH). problems: what keeps
    this environment from serving a host, empty when it can."""

    libpython: Path
    python_home: Path
    python_path: tuple[Path, ...]
    problems: tuple[str, ...]

    def variables(self) -> dict[str, str]:
        return {
            "LD_PRELOAD": str(self.libpython),
            "PYTHONHOME": str(self.python_home),
            "PYTHONPATH": ":".join(str(p) for p in self.python_path),
        }

    def lines(self) -> list[str]:
        """Shell lines a user pastes before starting the host."""
        return [f"export {key}={value}" for key, value in self.variables().items()]


def _libpython() -> tuple[Path, list[str]]:
    libdir = Path(sysconfig.get_config_var("LIBDIR") or sys.base_prefix + "/lib")
    name = sysconfig.get_config_var("INSTSONAME") or sysconfig.get_config_var("LDLIBRARY") or ""
    library = libdir / name
    if not sysconfig.get_config_var("Py_ENABLE_SHARED"):
        problem = f"{sys.executable} has no shared libpython: use a Python built with --enable-shared"
        return library, [problem]
    if not library.is_file():
        return library, [f"the shared libpython {library} does not exist"]
    return library, []


def host_environment() -> HostEnvironment:
    """The lines for this interpreter and its environment (a virtual environment's
    site-packages, else the interpreter's own)."""
    library, problems = _libpython()
    path = tuple(Path(p) for p in site.getsitepackages() if Path(p).is_dir())
    for module in REQUIRED_MODULES:
        if importlib.util.find_spec(module) is None:
            problems.append(f"{module} is not installed in this environment (pip install {module})")
    for module in RECOMMENDED_MODULES:
        if importlib.util.find_spec(module) is None:
            problems.append(f"{module} is not installed: the FMU's kernel would run about 80x slower")
    return HostEnvironment(library, Path(sys.base_prefix), path, tuple(problems))
