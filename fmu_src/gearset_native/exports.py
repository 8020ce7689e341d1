"""The C ABI of the native library: one table of (symbol, kernel function, C signature).

Every entry is a thin cfunc that wraps raw pointers and lengths into arrays (``numba.carray``,
no copy) and calls the kernel's ``stepper`` function, which is ``register_jitable`` and so is
compiled into the cfunc itself: the native library runs exactly the source the in-process numba
path runs. The cfuncs are built on demand (``build_cfuncs``), never at import, so importing this
module is cheap and needs numba only when something is compiled.

To add an entry point, write its wrapper below with the same pattern (pointers and int64 lengths
first, scalars after) and add a row to ``EXPORTS``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numba
from numba import carray, types

from gearset import arena, cosim_setup, problems, setup_vector, stepper

F64P = types.CPointer(types.float64)
I64P = types.CPointer(types.int64)
I64 = types.int64
F64 = types.float64


class Export(NamedTuple):
    """One C entry point: its symbol, the Python function the cfunc compiles, its C signature
    (a numba signature; C types: double * = F64P, int64_t * = I64P, int64_t, double) and the
    C prototype the header states."""

    symbol: str
    function: Callable[..., Any]
    signature: Any
    prototype: str


def _dostep(reals, n_reals, ints, n_ints, current_time, step_size):
    return stepper.cosim_dostep(carray(reals, n_reals), carray(ints, n_ints), current_time, step_size)


def _outputs(reals, n_reals, ints, n_ints, y, n_y, omega):
    stepper.cosim_outputs(carray(reals, n_reals), carray(ints, n_ints), carray(y, n_y), omega)
    return 0


def _feedthrough(reals, n_reals, ints, n_ints):
    stepper.cosim_feedthrough(carray(reals, n_reals), carray(ints, n_ints))


def _start(reals, n_reals, ints, n_ints, start_time):
    stepper.cosim_start(carray(reals, n_reals), carray(ints, n_ints), start_time)


def _set_input(reals, n_reals, ints, n_ints, k, value):
    stepper.cosim_set_input(carray(reals, n_reals), carray(ints, n_ints), k, value)


def _input_problems(reals, n_reals, ints, n_ints, step_size):
    return stepper.cosim_input_problems(carray(reals, n_reals), carray(ints, n_ints), step_size)


def _setup_lengths(v, n_v, lengths):
    n_reals, n_ints = cosim_setup.arena_lengths(carray(v, n_v))
    out = carray(lengths, 2)
    out[0], out[1] = n_reals, n_ints


def _setup(v, n_v, reals, n_reals, ints, n_ints, output_torque):
    status, torque = cosim_setup.cosim_setup(carray(v, n_v), carray(reals, n_reals), carray(ints, n_ints))
    carray(output_torque, 1)[0] = torque
    return status


def _static_state(v, n_v, reals, n_reals, ints, n_ints, residual):
    status, value = cosim_setup.cosim_static_state(
        carray(v, n_v), carray(reals, n_reals), carray(ints, n_ints)
    )
    carray(residual, 1)[0] = value
    return status


def _setup_problems(v, n_v, out, n_out):
    return problems.setup_problems(carray(v, n_v), carray(out, (n_out, problems.RECORD)))


def _carry_state(reals, n_reals, ints, n_ints, old_reals, n_old_reals, old_ints, n_old_ints):
    cosim_setup.cosim_carry_state(
        carray(reals, n_reals),
        carray(ints, n_ints),
        carray(old_reals, n_old_reals),
        carray(old_ints, n_old_ints),
    )


ARENAS = "double *reals, int64_t n_reals, int64_t *ints, int64_t n_ints"

#: the native library's entry points. gearset_outputs returns int64_t (always 0) rather than
#: void: a void cfunc whose callee returns None is fine too, but the int keeps the wrappers
#: uniform; a C caller may declare it void and ignore the value (rax is caller-saved).
EXPORTS: tuple[Export, ...] = (
    Export(
        "gearset_dostep",
        _dostep,
        I64(F64P, I64, I64P, I64, F64, F64),
        f"int64_t gearset_dostep({ARENAS}, double current_time, double step_size)",
    ),
    Export(
        "gearset_outputs",
        _outputs,
        I64(F64P, I64, I64P, I64, F64P, I64, F64),
        f"int64_t gearset_outputs({ARENAS}, double *y, int64_t n_y, double omega)",
    ),
    Export(
        "gearset_feedthrough",
        _feedthrough,
        types.void(F64P, I64, I64P, I64),
        f"void gearset_feedthrough({ARENAS})",
    ),
    Export(
        "gearset_start",
        _start,
        types.void(F64P, I64, I64P, I64, F64),
        f"void gearset_start({ARENAS}, double start_time)",
    ),
    Export(
        "gearset_set_input",
        _set_input,
        types.void(F64P, I64, I64P, I64, I64, F64),
        f"void gearset_set_input({ARENAS}, int64_t k, double value)",
    ),
    Export(
        "gearset_setup_lengths",
        _setup_lengths,
        types.void(F64P, I64, I64P),
        "void gearset_setup_lengths(const double *v, int64_t n_v, int64_t *lengths)",
    ),
    Export(
        "gearset_setup",
        _setup,
        I64(F64P, I64, F64P, I64, I64P, I64, F64P),
        f"int64_t gearset_setup(const double *v, int64_t n_v, {ARENAS}, double *output_torque)",
    ),
    Export(
        "gearset_static_state",
        _static_state,
        I64(F64P, I64, F64P, I64, I64P, I64, F64P),
        f"int64_t gearset_static_state(const double *v, int64_t n_v, {ARENAS}, double *residual)",
    ),
    Export(
        "gearset_setup_problems",
        _setup_problems,
        I64(F64P, I64, F64P, I64),
        "int64_t gearset_setup_problems(const double *v, int64_t n_v, double *records, int64_t n_records)",
    ),
    Export(
        "gearset_carry_state",
        _carry_state,
        types.void(F64P, I64, I64P, I64, F64P, I64, I64P, I64),
        f"void gearset_carry_state({ARENAS}, const double *old_reals, int64_t n_old_reals, "
        "const int64_t *old_ints, int64_t n_old_ints)",
    ),
    Export(
        "gearset_input_problems",
        _input_problems,
        I64(F64P, I64, I64P, I64, F64),
        f"int64_t gearset_input_problems({ARENAS}, double step_size)",
    ),
)


def build_cfuncs(exports: Sequence[Export] = EXPORTS) -> dict[str, Any]:
    """The compiled cfunc of every entry of ``exports``, by C symbol (compiles on each call:
    cfuncs are not cached, and a build wants the source as it is now)."""
    return {e.symbol: numba.cfunc(e.signature, nopython=True)(e.function) for e in exports}


def header(exports: Sequence[Export] = EXPORTS) -> str:
    """A C header declaring ``exports`` and the runtime's error flag."""
    lines = [
        "/* generated by gearset_native.exports.header() */",
        "#ifndef GEARSET_NATIVE_H",
        "#define GEARSET_NATIVE_H",
        "#include <stdint.h>",
        "#ifdef __cplusplus",
        'extern "C" {',
        "#endif",
        *(f"{e.prototype};" for e in exports),
        "/* nonzero once a call on this thread raised inside the compiled code; see numba_runtime.c */",
        "int gearset_runtime_failed(void);",
        "void gearset_runtime_clear(void);",
        "#ifdef __cplusplus",
        "}",
        "#endif",
        "#endif",
    ]
    return "\n".join(lines) + "\n"


def _c_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def setup_header() -> str:
    """A C header of the set-up vector's table (gearset.setup_vector), the problems' texts
    (gearset.problems), the set-up's statuses (gearset.cosim_setup) and the torque inputs'
    indices: what the C layer renders and checks against, generated from the one source."""
    fields = setup_vector.FIELDS
    inputs = [s.name for s in arena.CONTROL if s.input]
    rows = []
    for f in fields:
        options = ", ".join(_c_string(o) for o in f.options) or "NULL"
        rows.append(f"    {{{_c_string(f.name)}, '{f.kind[0]}', {len(f.options)}, {{{options}}}}},")
    display = [problems.DISPLAY_NAMES.get(f.name, f.name) for f in fields]
    lines = [
        "/* generated by gearset_native.exports.setup_header() */",
        "#ifndef GEARSET_SETUP_H",
        "#define GEARSET_SETUP_H",
        f"#define GEARSET_N_SETUP {len(fields)}",
        *(f"#define GEARSET_{f.ident} {k}" for k, f in enumerate(fields)),
        f"#define GEARSET_MAX_PROBLEMS {problems.MAX_PROBLEMS}",
        f"#define GEARSET_PROBLEM_RECORD {problems.RECORD}",
        f"#define GEARSET_SETUP_OK {cosim_setup.SETUP_OK}",
        f"#define GEARSET_INPUT_TAU_IN {inputs.index('TAU_IN')}",
        f"#define GEARSET_INPUT_TAU_OUT {inputs.index('TAU_OUT')}",
        "typedef struct {",
        "    const char *name;",
        "    char kind; /* r: real, i: integer, c: choice */",
        "    int n_options;",
        "    const char *options[4];",
        "} gearset_setup_field;",
        "static const gearset_setup_field GEARSET_SETUP_FIELDS[GEARSET_N_SETUP] = {",
        *rows,
        "};",
        "static const char *const GEARSET_SETUP_DISPLAY[GEARSET_N_SETUP] = {",
        *(f"    {_c_string(d)}," for d in display),
        "};",
        "static const char *const GEARSET_PROBLEM_TEXTS[] = {",
        *(f"    {_c_string(t)}," for t in problems.TEXTS),
        "};",
        "static const char *const GEARSET_SETUP_TEXTS[] = {",
        *(f"    {_c_string(t)}," for t in cosim_setup.SETUP_TEXTS),
        "};",
        "#endif",
    ]
    return "\n".join(lines) + "\n"
