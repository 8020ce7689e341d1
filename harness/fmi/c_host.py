"""The C master of examples/c_host: built with the system compiler against the FMI 2.0 headers
that fmpy ships, and run in a fresh process whose environment holds only the host lines of
harness.fmi.host_env (no Python parent's variables)."""

from __future__ import annotations

import shutil
import subprocess
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from harness.examples_path import example_path
from harness.fmi.host_env import host_environment

SOURCE = example_path("c_host", "c_host.c")


def fmi_headers() -> Path:
    """The folder of fmi2FunctionTypes.h inside the installed fmpy."""
    import fmpy

    return Path(fmpy.__file__).parent / "c-code"


def build_c_host(target: str | Path, compiler: str | None = None, flags: Sequence[str] = ()) -> Path:
    """Compile the C master to ``target`` (an executable path) with ``cc`` (or ``compiler``, e.g.
    x86_64-w64-mingw32-gcc for a Windows build) and extra ``flags`` (e.g. sanitizers)."""
    compiler = compiler or shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        raise RuntimeError("no C compiler found (apt-get install gcc)")
    target = Path(target)
    windows = "mingw" in Path(compiler).name
    cmd = [
        compiler,
        "-std=c11",
        "-O2",
        "-Wall",
        "-Wextra",
        "-Werror",
        *flags,
        f"-I{fmi_headers()}",
        "-o",
        str(target),
        str(SOURCE),
        *(() if windows else ("-ldl", "-lpthread")),
    ]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return target


def extract(fmu: str | Path, folder: str | Path) -> Path:
    """Unpack the FMU (the C master takes an extracted folder)."""
    folder = Path(folder).resolve()
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(folder)
    return folder


def _text(value) -> str:
    """A start value as the C master parses it (floats round-trip exactly through repr)."""
    if isinstance(value, str):
        return value
    if isinstance(value, (bool, int, np.integer)):
        return str(int(value))
    return repr(float(value))


@dataclass(frozen=True)
class HostRun:
    """returncode: the C master's exit code (negative: killed by that signal). rows: time and
    outputs after every step. log: its stderr (the FMU's log, one line a message).
    per_step_seconds: wall time per doStep, measured inside the C master. report: its stdout
    (the timing line; with -c and -t, the cycles and threads lines)."""

    returncode: int
    rows: np.ndarray
    log: str
    per_step_seconds: float
    report: str = ""


def run_c_host(
    executable: str | Path,
    fmu_dir: str | Path,
    step_ns: int,
    steps: int,
    outputs: Sequence[str],
    start_values: dict | None,
    workdir: str | Path,
    env: dict[str, str] | None = None,
    timeout: float = 600.0,
    extra: Sequence[str] = (),
    launcher: Sequence[str] = (),
) -> HostRun:
    """``steps`` communication steps of ``step_ns`` ns through the C master, as
    harness.fmi.masters.run_isolated takes them. ``env`` defaults to the host lines of this
    environment, and nothing else. ``extra``: more arguments (-c CYCLES, -t THREADS);
    ``launcher``: what runs the executable (e.g. ``("wine",)`` for a Windows build)."""
    csv = Path(workdir) / "c_host.csv"
    csv.unlink(missing_ok=True)
    args = [
        *launcher,
        str(executable),
        str(Path(fmu_dir).resolve()),
        str(csv),
        _text(step_ns * 1e-9),
        str(steps),
    ]
    for name, value in (start_values or {}).items():
        args += ["-s", f"{name}={_text(value)}"]
    for name in outputs:
        args += ["-o", name]
    args += list(extra)
    env = host_environment().variables() if env is None else env
    run = subprocess.run(args, env=env, capture_output=True, text=True, timeout=timeout, cwd=workdir)
    rows = np.empty((0, len(outputs) + 1))
    if csv.exists() and len(csv.read_text().splitlines()) > 1:  # a header, then one row a step
        rows = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
    per_step = 0.0
    for line in run.stdout.splitlines():
        if line.startswith("steps "):
            fields = line.split()
            per_step = float(fields[fields.index("per_step_us") + 1]) * 1e-6
    return HostRun(run.returncode, rows, run.stderr, per_step, run.stdout)
