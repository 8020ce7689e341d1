"""The time-domain kernel's entry points, compiled by numba or interpreted (see ``jit``).

The kernel is written once, in ``element`` (the mesh force), ``integrator`` (right-hand side
and RK4), ``variational`` (the monodromy's variational equation), ``cycles`` (per-mesh-cycle
statistics) and ``stepper`` (the co-simulation step over its bound arenas). The other entry
points take the kernel data (``layout``) as ``tuple(data)``.
"""

from __future__ import annotations

from pathlib import Path

from .integrator import mesh_history, rhs, run_rk4
from .jit import HAVE_NUMBA, INTERPRETED_WARNING, compiled, drop_stale_caches
from .stepper import (
    cosim_dostep,
    cosim_feedthrough,
    cosim_input_problems,
    cosim_outputs,
    cosim_set_input,
    cosim_start,
)
from .variational import propagate_variations

__all__ = ["BACKENDS", "HAVE_NUMBA", "INTERPRETED_WARNING", "default_backend", "entry_point"]

BACKENDS = ("numba", "python") if HAVE_NUMBA else ("python",)
#: every module the compiled entry points (the kernel's, and the set-up's in setup_numbers,
#: cosim_setup and exact_order) are built from
KERNEL_SOURCES = (
    "jit",
    "trig",
    "layout",
    "element",
    "integrator",
    "variational",
    "cycles",
    "arena",
    "stepper",
    "harmonics",
    "assembly",
    "exact_linalg",
    "exact_order",
    "setup_numbers",
    "setup_vector",
    "cosim_setup",
    "presets/common",
    "presets/ravigneaux",
)

_ENTRY_POINTS = {
    "python": {
        "run_rk4": run_rk4,
        "mesh_history": mesh_history,
        "rhs": rhs,
        "cosim_dostep": cosim_dostep,
        "cosim_outputs": cosim_outputs,
        "cosim_feedthrough": cosim_feedthrough,
        "cosim_start": cosim_start,
        "cosim_set_input": cosim_set_input,
        "cosim_input_problems": cosim_input_problems,
        "propagate_variations": propagate_variations,
    }
}
if HAVE_NUMBA:
    drop_stale_caches(Path(__file__).parent, KERNEL_SOURCES)
    _ENTRY_POINTS["numba"] = {name: compiled(fn) for name, fn in _ENTRY_POINTS["python"].items()}


def default_backend() -> str:
    return BACKENDS[0]


def entry_point(name: str, backend: str | None = None):
    """The kernel function ``name`` for ``backend`` ("numba" or "python"; default: fastest).
    Pass the kernel data to it as ``tuple(data)``."""
    backend = backend or default_backend()
    if backend not in _ENTRY_POINTS:
        raise ValueError(f"backend {backend!r} is not available; choose from {BACKENDS}")
    return _ENTRY_POINTS[backend][name]
