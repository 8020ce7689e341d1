"""The co-simulation arenas' layout (gearset.arena) against what the step and the C layer see.

The layout is declared once as a table; the views the compiled step uses, the model's output
slots and the C header are generated from it. Each check here compares one of those with the
table walked afresh (or with the offsets the code had before the table), and the perturbation
tests show that a wrong offset is reported, not silently read.
"""

from __future__ import annotations

import dataclasses
import math
import shutil
import subprocess

import numpy as np
import pytest

from gearset import arena, stepper
from gearset.cycles import ACC_ROWS, CG_END_TIME, OUT_COLUMNS, storage_sizes
from gearset.jit import HAVE_NUMBA, window
from gearset.layout import STATUS_NONFINITE, STATUS_OK

#: other dimensions than the reference model's, for the generated code's polynomials
OTHER_DIMS = (5, 12, 4, 13, 9, 2)


@pytest.fixture(scope="module")
def model():
    from gearset_fmu.cosim import CoSimModel
    from gearset_fmu.interface import build_model_inputs

    m = CoSimModel(*build_model_inputs({}))
    m.initialize(0.0)
    m.mesh_frequency = 2000.0
    return m


def _offset(view: np.ndarray, base: np.ndarray) -> int:
    """Where ``view`` starts in ``base``, in entries (from the data addresses)."""
    delta = view.__array_interface__["data"][0] - base.__array_interface__["data"][0]
    assert delta % base.itemsize == 0
    return delta // base.itemsize


# --- (a) the generated offsets are what the views see ------------------------------------------


def test_segments_tile_the_arenas(model):
    dims = arena.dims_of(model._ints)._asdict()
    for table, array in ((arena.FLOAT_ARENA, model._reals), (arena.INT_ARENA, model._ints)):
        spans = arena.walk_spans(table, dims)
        # the leaves (segments without children) tile the arena: no gap, no overlap, no rest
        leaves = sorted(
            (span for path, span in spans.items() if not any(p.startswith(path + ".") for p in spans)),
            key=lambda s: s.start,
        )
        at = 0
        for span in leaves:
            assert span.start == at and span.size >= 0
            at += span.size
        assert at == len(array) == arena.total(table).value(dims)
        assert arena.tiling_problems(spans, len(array)) == []


def test_generated_starts_and_sizes_are_the_table(model):
    for dims in (tuple(arena.dims_of(model._ints)), OTHER_DIMS):
        d = dict(zip(arena.DIMS, dims))
        for table, starts, sizes in (
            (arena.FLOAT_ARENA, arena.float_starts(*dims), arena.float_sizes(*dims)),
            (arena.INT_ARENA, arena.int_starts(*dims), arena.int_sizes(*dims)),
        ):
            spans = arena.walk_spans(table, d)
            assert [getattr(starts, p.ident) for p in arena.placed(table)] == [
                s.start for s in spans.values()
            ]
            assert [getattr(sizes, p.ident) for p in arena.placed(table)] == [s.size for s in spans.values()]
            assert starts.end == sum(spans[s.name].size for s in table)
        top = [arena.walk_spans(arena.FLOAT_ARENA, d)[name] for name in stepper.SEGMENTS]
        assert stepper.segment_starts(*dims) == (*(s.start for s in top), sum(s.size for s in top))
        assert stepper.segment_sizes(*dims) == tuple(s.size for s in top)


def test_every_view_is_its_segment(model):
    reals, ints = model._reals, model._ints
    dims = arena.dims_of(ints)._asdict()
    spans = {
        "": arena.walk_spans(arena.FLOAT_ARENA, dims),
        "ints.": {f"ints.{k}": v for k, v in arena.walk_spans(arena.INT_ARENA, dims).items()},
    }
    named = stepper.named_views(stepper.views(reals, ints))
    assert set(named) == set(stepper.BOUND_SEGMENTS)  # every array of a Bound is named
    for field, (path, view) in named.items():
        base = ints if path.startswith("ints.") else reals
        span = spans["ints." if path.startswith("ints.") else ""][path]
        assert np.shares_memory(view, base) or span.size == 0, field
        assert view.flags.c_contiguous and view.dtype == base.dtype, field
        assert (_offset(view, base), view.size) == tuple(span), field
    # the generated views too (every segment, nested ones included)
    for kind, views, base in (
        ("", arena.float_views(reals, ints), reals),
        ("ints.", arena.int_views(ints), ints),
    ):
        for p in arena.placed(arena.FLOAT_ARENA if not kind else arena.INT_ARENA):
            view = getattr(views, p.ident)
            assert (_offset(view, base), view.size) == tuple(spans[kind][kind + p.path]), p.path
    assert arena.check_layout(reals, ints, named) == []


@pytest.mark.skipif(
    not HAVE_NUMBA, reason="numba is not available: the compiled views are the interpreted ones"
)
def test_compiled_views_are_the_segments(model):
    """The views as compiled code sees them (the doStep's), by their data addresses."""
    import numba

    fields = list(stepper.BOUND_SEGMENTS)

    def access(key: str) -> str:
        head, _, tail = key.partition(".")
        return f"b.{head}" if not tail else (f"b.{head}[{tail}]" if tail.isdigit() else f"b.{head}.{tail}")

    lines = ["def where(reals, ints, out):", "    b = views(reals, ints)"]
    for k, key in enumerate(fields):
        base = "ints" if stepper.BOUND_SEGMENTS[key].startswith("ints.") else "reals"
        lines.append(f"    out[{k}, 0] = ({access(key)}.ctypes.data - {base}.ctypes.data) // {base}.itemsize")
        lines.append(f"    out[{k}, 1] = {access(key)}.size")
    namespace = {"views": stepper.views}
    exec("\n".join(lines), namespace)
    where = numba.njit(namespace["where"])
    out = np.zeros((len(fields), 2), dtype=np.int64)
    where(model._reals, model._ints, out)
    dims = arena.dims_of(model._ints)._asdict()
    spans = arena.walk_spans(arena.FLOAT_ARENA, dims)
    spans.update({f"ints.{k}": v for k, v in arena.walk_spans(arena.INT_ARENA, dims).items()})
    for k, key in enumerate(fields):
        assert tuple(out[k]) == tuple(spans[stepper.BOUND_SEGMENTS[key]]), key


def test_control_constants_are_the_table():
    at = 0
    for scalar in arena.CONTROL:
        assert getattr(stepper, f"C_{scalar.name}") == at
        at += scalar.count
    assert (
        stepper.N_CONTROL
        == at
        == arena.walk_spans(arena.FLOAT_ARENA, dict.fromkeys(arena.DIMS, 0))["control"].size
    )
    assert stepper.C_INPUTS == tuple(getattr(stepper, f"C_{s.name}") for s in arena.CONTROL if s.input)
    assert stepper.C_INPUTS == (
        stepper.C_MESH_FREQ, stepper.C_TAU_IN, stepper.C_TAU_OUT, stepper.C_PHI_IN, stepper.C_W_IN,
        stepper.C_PHI_OUT, stepper.C_W_OUT,
    )  # fmt: skip
    assert [getattr(stepper, f"F_{name}") for name, _ in arena.FLANGE_FIELDS] == [0, 1, 2, 3]
    assert stepper.C_FLANGES + arena.N_FLANGES * stepper.FLANGE_BLOCK == stepper.N_CONTROL
    header = [getattr(stepper, const) for _, const, _ in arena.INT_HEADER]
    assert header == list(range(len(arena.INT_HEADER))) and stepper.I_HEADER >= len(header)
    assert stepper.BUF_MESH == tuple(name for name, _ in arena.BUF_MESH_BLOCKS)


# --- (b) a wrong offset is reported ------------------------------------------------------------


def test_a_shifted_segment_fails_the_tiling(model):
    dims = arena.dims_of(model._ints)._asdict()
    spans = arena.walk_spans(arena.FLOAT_ARENA, dims)
    assert arena.tiling_problems(spans, len(model._reals)) == []
    shifted = dict(
        spans, **{"scratch.k2": arena.Span(spans["scratch.k2"].start + 1, spans["scratch.k2"].size)}
    )
    problems = arena.tiling_problems(shifted, len(model._reals))
    assert any("gap" in p and "scratch.k2" in p for p in problems), problems
    assert any("overlaps" in p and "scratch.k3" in p for p in problems), problems
    grown = dict(spans, y=arena.Span(spans["y"].start, spans["y"].size + 1))
    assert any("overlaps" in p and "base" in p for p in arena.tiling_problems(grown, len(model._reals)))
    short = arena.tiling_problems(spans, len(model._reals) + 1)
    assert any("not at" in p for p in short), short


def test_a_view_one_entry_off_is_reported(model, monkeypatch):
    """A views() that put one segment one entry late (the step's views, interpreted)."""
    reals, ints = model._reals, model._ints
    generated = arena.float_views

    def off_by_one(reals, ints):
        v = generated(reals, ints)
        start = _offset(v.scratch_k2, reals)
        return v._replace(scratch_k2=window(reals, start + 1, v.scratch_k2.size))

    monkeypatch.setattr(stepper, "float_views", off_by_one)
    problems = arena.check_layout(reals, ints, stepper.named_views(stepper.views(reals, ints)))
    assert len(problems) == 1 and "k2" in problems[0] and "scratch.k2" in problems[0], problems
    monkeypatch.undo()
    assert arena.check_layout(reals, ints, stepper.named_views(stepper.views(reals, ints))) == []


def _replaced(table, path: str, **changes):
    """``table`` with the segment at ``path`` changed (its parents' sizes follow)."""
    head, _, rest = path.partition(".")
    out = []
    for s in table:
        if s.name == head:
            s = _replaced_in(s, rest, changes)
        out.append(s)
    return tuple(out)


def _replaced_in(segment, rest: str, changes):
    if not rest:
        return dataclasses.replace(segment, **changes)
    return dataclasses.replace(segment, children=_replaced(segment.children, rest, **changes))


def test_a_table_the_code_does_not_follow_is_reported(model):
    """A table whose entry differs from the one the code was generated from: the arena's length,
    the generated starts and the views disagree with it."""
    reals, ints = model._reals, model._ints
    ny = arena.ny
    grown = _replaced(arena.FLOAT_ARENA, "y", size=ny + 1)
    problems = arena.check_layout(reals, ints, float_table=grown)
    assert any("add up to" in p for p in problems), problems
    assert any("float arena base: generated" in p for p in problems), problems
    assert any("base (generated view)" in p for p in problems), problems
    # a nested size: the segments after it and the parent's size move
    moved = _replaced(arena.FLOAT_ARENA, "scratch.k1", size=ny + 1)
    problems = arena.check_layout(reals, ints, float_table=moved)
    assert any("float arena scratch: generated" in p for p in problems), problems
    assert any("float arena scratch.k2: generated" in p for p in problems), problems
    assert any("scratch.k1 (generated view): a view at" in p for p in problems), problems  # its size
    assert not any("float arena y" in p or "float arena buf" in p for p in problems), problems
    swapped = list(arena.FLOAT_ARENA)
    swapped[5], swapped[6] = swapped[6], swapped[5]  # minv and g_val trade places
    problems = arena.check_layout(reals, ints, float_table=tuple(swapped))
    assert any("minv: generated" in p for p in problems), problems


# --- (c) the C header ---------------------------------------------------------------------------

CC = shutil.which("cc")


def _c_program(float_table, int_table) -> str:
    """A C program printing every constant and, for the dimensions on its command line, every
    segment's start and size and the totals (one "name value" per line)."""
    lines = [
        "#include <stdio.h>",
        "#include <stdlib.h>",
        '#include "gearset_arena.h"',
        "int main(int argc, char **argv) {",
        "    int64_t ints[GEARSET_I_HEADER] = {0};",
        "    if (argc != 7) return 2;",
    ]
    lines += [
        f"    ints[GEARSET_{const}] = atoll(argv[{k + 1}]);"
        for k, (_, const, _) in enumerate(arena.INT_HEADER)
    ]
    for name in _constants():
        lines.append(f'    printf("{name} %lld\\n", (long long)GEARSET_{name});')
    for table in (float_table, int_table):
        for p in arena.placed(table):
            for what in ("start", "size"):
                fn = f"gearset_{what}_{p.ident}"
                lines.append(f'    printf("{fn} %lld\\n", (long long){fn}(ints));')
    lines += [
        f'    printf("gearset_{t} %lld\\n", (long long)gearset_{t}(ints));' for t in ("n_reals", "n_ints")
    ]
    lines += ["    return 0;", "}", ""]
    return "\n".join(lines)


def _constants() -> dict[str, int]:
    """The header's constants and the values Python has for them."""
    out = {f"C_{s.name}": getattr(stepper, f"C_{s.name}") for s in arena.CONTROL}
    out["N_CONTROL"] = stepper.N_CONTROL
    out.update({f"C_INPUT_{k}": index for k, index in enumerate(stepper.C_INPUTS)})
    out["N_INPUTS"] = len(stepper.C_INPUTS)
    out.update({f"F_{name}": getattr(stepper, f"F_{name}") for name, _ in arena.FLANGE_FIELDS})
    out.update({const: getattr(stepper, const) for _, const, _ in arena.INT_HEADER})
    out["I_HEADER"] = stepper.I_HEADER
    out.update(
        STATUS_OK=STATUS_OK,
        STATUS_NONFINITE=STATUS_NONFINITE,
        STATUS_TIME=stepper.STATUS_TIME,
        STATUS_BAD_INPUT=stepper.STATUS_BAD_INPUT,
    )
    return out


def _expected(dims) -> dict[str, int]:
    d = dict(zip(arena.DIMS, dims))
    out = dict(_constants())
    for table, total in ((arena.FLOAT_ARENA, "n_reals"), (arena.INT_ARENA, "n_ints")):
        spans = arena.walk_spans(table, d)
        for p in arena.placed(table):
            out[f"gearset_start_{p.ident}"], out[f"gearset_size_{p.ident}"] = spans[p.path]
        out[f"gearset_{total}"] = sum(spans[s.name].size for s in table)
    return out


def _run_c(tmp_path, header: str, dims_list) -> list[dict[str, int]]:
    (tmp_path / "gearset_arena.h").write_text(header)
    flags = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic"]
    subprocess.run([CC, *flags, "-fsyntax-only", "gearset_arena.h"], cwd=tmp_path, check=True)
    (tmp_path / "print_layout.c").write_text(_c_program(arena.FLOAT_ARENA, arena.INT_ARENA))
    subprocess.run([CC, *flags, "-o", "print_layout", "print_layout.c"], cwd=tmp_path, check=True)
    runs = []
    for dims in dims_list:
        text = subprocess.run(
            [str(tmp_path / "print_layout"), *map(str, dims)], check=True, capture_output=True, text=True
        ).stdout
        runs.append({name: int(value) for name, value in (line.split() for line in text.splitlines())})
    return runs


@pytest.mark.skipif(CC is None, reason="no C compiler (cc) on this machine")
def test_c_header_compiles_and_gives_the_same_offsets(model, tmp_path):
    dims_list = (tuple(arena.dims_of(model._ints)), OTHER_DIMS)
    header = arena.c_header()
    assert "#include <stdint.h>" in header and header.count("#ifndef GEARSET_ARENA_H") == 1
    for dims, printed in zip(dims_list, _run_c(tmp_path, header, dims_list)):
        assert printed == _expected(dims)
    assert _run_c(tmp_path, header, dims_list[:1])[0]["gearset_n_reals"] == len(model._reals)
    assert _run_c(tmp_path, header, dims_list[:1])[0]["gearset_n_ints"] == len(model._ints)


@pytest.mark.skipif(CC is None, reason="no C compiler (cc) on this machine")
def test_a_header_from_another_table_gives_other_offsets(model, tmp_path, monkeypatch):
    """The comparison above fails for a header whose table is off by one entry."""
    dims = tuple(arena.dims_of(model._ints))
    monkeypatch.setattr(arena, "FLOAT_ARENA", _replaced(arena.FLOAT_ARENA, "scratch.x", size=arena.m + 1))
    header = arena.c_header()
    monkeypatch.undo()
    printed = _run_c(tmp_path, header, [dims])[0]
    wrong = {k for k, v in _expected(dims).items() if printed[k] != v}
    assert "gearset_start_scratch_cycle_scratch" in wrong and "gearset_n_reals" in wrong
    assert "gearset_start_scratch_x" not in wrong


def test_header_command_writes_the_header(tmp_path):
    out = tmp_path / "arena.h"
    assert arena.main(["--header", str(out)]) == 0
    assert out.read_text() == arena.c_header()


# --- (d) the output slots ----------------------------------------------------------------------


def _slots_before_the_table(model) -> dict[str, int]:
    """real_slots() as the code computed it before the layout was a table: hand-summed sizes."""
    from gearset.presets.ravigneaux import CENTRAL
    from gearset_fmu.cosim import CYCLE_COLUMNS

    system = model.system
    n, m = system.n_dof, system.n_mesh
    gw, mc, dc = (int(model._ints[k]) for k in range(2, 5))
    ny = 2 * n + 1
    acc, out_, glob = storage_sizes(m)
    sizes = (31, ny, 2 * n, 2 * ny + 7 * m + 2, acc + out_ + glob, n * n, m * gw, m * mc, n * dc)
    at = sum(sizes[:3])
    cyc_start = sum(sizes[:4])
    m0, s0 = 2 * ny, 2 * ny + 7 * m
    out = {"mesh_phase": at + 2 * n, "mesh_rate": at + (2 * n + 1) + 2 * n}
    for member in CENTRAL:
        i = system.coordinates.index(member) if member in system.coordinates else None
        slots = (20,) * 3 if i is None else (at + i, at + n + i, at + 2 * n + 1 + n + i)
        for q, slot in zip(("phi", "w", "a"), slots):
            out[f"{member}.{q}"] = slot
    block = {"delta": 0, "delta_bar": 4, "force": 3, "te": 5}
    for k, name in enumerate(system.mesh_names):
        for q in ("delta", "delta_bar", "force", "te"):
            out[f"{name}.{q}"] = at + m0 + block[q] * m + k
    cyc_out, cyc_glob = cyc_start + ACC_ROWS * m, cyc_start + ACC_ROWS * m + OUT_COLUMNS * m
    for k, name in enumerate(system.mesh_names):
        for stat, col in CYCLE_COLUMNS.items():
            out[f"{name}.cycle.{stat}"] = cyc_out + k * OUT_COLUMNS + col
    out["cycle.end_time"] = cyc_glob + CG_END_TIME
    out["input_flange.shaft_torque"] = at + s0
    out["output_flange.shaft_torque"] = at + s0 + 1
    return out


def test_real_slots_are_the_old_ones(model):
    assert model.real_slots() == _slots_before_the_table(model)


def test_real_slots_read_the_outputs(model):
    """Each slot holds the output it names, read another way, after steps on the grid."""
    from gearset.presets.ravigneaux import CENTRAL

    m = model
    h = m._grid_step()
    m.step(m.time, math.ceil(3 * 2 * math.pi / m.mesh_frequency / h) * h)  # three mesh cycles
    assert m.h > 0 and m.time == m.t_grid  # on the grid: the outputs are the committed state's
    slots, arena_ = m.real_slots(), m.arena
    n = m.system.n_dof
    assert arena_[slots["mesh_phase"]] == m.y[2 * n]
    for member in CENTRAL:
        if member in m.system.coordinates:
            i = m.system.coordinates.index(member)
            assert arena_[slots[f"{member}.phi"]] == m.y[i]
            assert arena_[slots[f"{member}.w"]] == m.y[n + i]
            assert arena_[slots[f"{member}.a"]] == m.deriv[n + i]
    delta, _, _, force = m.sim.mesh_history(m.y[None, :], m._omega())
    for k, name in enumerate(m.system.mesh_names):
        assert arena_[slots[f"{name}.delta"]] == m.delta[k]
        assert math.isclose(arena_[slots[f"{name}.delta"]], delta[0, k], rel_tol=1e-12, abs_tol=1e-18)
        assert math.isclose(arena_[slots[f"{name}.force"]], force[0, k], rel_tol=1e-12, abs_tol=1e-9)
        assert arena_[slots[f"{name}.delta_bar"]] == m.delta[k] / m.scales.length
        assert arena_[slots[f"{name}.cycle.min"]] == m.cycle_out[k, 0] == min(m.cycle_out[k, :2])
    assert m.outputs()["cycle.count"] > 0  # the statistics are a finished cycle's
    assert 0 < arena_[slots["cycle.end_time"]] == m.cycle_glob[CG_END_TIME] <= m.time
    tau_in = arena_[slots["input_flange.shaft_torque"]]
    assert tau_in == m.input_torque  # torque-driven: the shaft passes the input torque
    assert arena_[slots["output_flange.shaft_torque"]] == m.output_torque
