"""The co-simulation arenas' layout, declared once.

A co-simulated instance keeps everything in two arrays (gearset.stepper): a float64 arena and
an int64 arena. This module is the one place their layout is written down: ``CONTROL`` (the
control scalars at the float arena's start), ``INT_HEADER`` (the int arena's header of sizes)
and the segment tables ``FLOAT_ARENA`` / ``INT_ARENA``, whose sizes are small polynomials in the
arena's dimensions ``DIMS`` (read from the int header). Everything else is generated from them:

* the index constants (``CONTROL_INDEX``: C_TIME ...; ``C_INPUTS``; ``FLANGE_INDEX``: F_*;
  ``HEADER_INDEX``: I_*), which gearset.stepper re-exports under their usual names;
* numba-compilable functions, generated as source and compiled at import: ``float_starts`` /
  ``float_sizes`` / ``int_starts`` / ``int_sizes`` (namedtuples of every segment's start and
  size, nested ones included, fields named by ``ident``), ``float_views`` / ``int_views``
  (a view of every segment, the kernel data as matrices), ``segment_starts`` /
  ``segment_sizes`` (the float arena's top-level segments as plain tuples);
* ``c_header()``: the same layout for C (``python -m gearset.arena --header OUT.h``).

A layout that is wrong is reported by ``check_layout``, which re-derives every segment from the
tables by walking them (independently of the closed-form offsets the generated code uses) and
compares: the tiling (no gap, no overlap, children tile their parent, the total is the arena's
length), the generated starts and sizes, and the address and length of every view.
"""

from __future__ import annotations

import argparse
import collections
import sys
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .cycles import BASIS_SIZE, storage_sizes
from .jit import matrix, register_jitable, window
from .layout import STATUS_NONFINITE, STATUS_OK

# --- dimensions -------------------------------------------------------------------------------

#: the arena's dimensions, in the order of the int header: (name, header constant, meaning)
INT_HEADER = (
    ("n", "I_N", "degrees of freedom"),
    ("m", "I_M", "meshes"),
    ("gw", "I_GW", "width of the row-sparse mesh matrix G"),
    ("mc", "I_MC", "columns of the mesh data"),
    ("dc", "I_DC", "columns of the dof data"),
    ("nh", "I_NH", "harmonics of the excitation"),
)
DIMS = tuple(name for name, _, _ in INT_HEADER)
#: int header entries -> index (I_N ...); the header has room for two more
HEADER_INDEX = {const: k for k, (_, const, _) in enumerate(INT_HEADER)}
I_HEADER = 8


class Dims(NamedTuple):
    n: int
    m: int
    gw: int
    mc: int
    dc: int
    nh: int


def dims_of(ints: np.ndarray) -> Dims:
    """The dimensions in an int arena's header."""
    return Dims(*(int(ints[HEADER_INDEX[const]]) for _, const, _ in INT_HEADER))


class Size:
    """An integer polynomial in the dimensions: terms {sorted tuple of dimension names: coefficient}
    (the empty tuple is the constant). Built with + and * from the dimension symbols and ints."""

    __slots__ = ("terms",)

    def __init__(self, terms: Mapping[tuple[str, ...], int]) -> None:
        self.terms = {k: int(v) for k, v in terms.items() if v}

    @staticmethod
    def of(value: Size | int) -> Size:
        return value if isinstance(value, Size) else Size({(): int(value)})

    def __add__(self, other: Size | int) -> Size:
        terms = dict(self.terms)
        for k, v in Size.of(other).terms.items():
            terms[k] = terms.get(k, 0) + v
        return Size(terms)

    __radd__ = __add__

    def __mul__(self, other: Size | int) -> Size:
        terms: dict[tuple[str, ...], int] = {}
        for ka, va in self.terms.items():
            for kb, vb in Size.of(other).terms.items():
                k = tuple(sorted(ka + kb, key=DIMS.index))
                terms[k] = terms.get(k, 0) + va * vb
        return Size(terms)

    __rmul__ = __mul__

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Size | int) and self.terms == Size.of(other).terms

    def __hash__(self) -> int:
        return hash(tuple(sorted(self.terms.items())))

    def value(self, dims: Mapping[str, int]) -> int:
        total = 0
        for factors, coefficient in self.terms.items():
            term = coefficient
            for name in factors:
                term *= dims[name]
            total += term
        return total

    def uses(self) -> tuple[str, ...]:
        """The dimensions the polynomial depends on, in DIMS order."""
        return tuple(d for d in DIMS if any(d in k for k in self.terms))

    def source(self) -> str:
        """As an expression that reads the same in Python and C (dimensions as variables)."""
        parts = []
        for factors in sorted(self.terms, key=lambda k: (-len(k), [DIMS.index(d) for d in k])):
            coefficient = self.terms[factors]
            if not factors:
                parts.append(str(coefficient))
            else:
                parts.append("*".join(([str(coefficient)] if coefficient != 1 else []) + list(factors)))
        return " + ".join(parts).replace("+ -", "- ") if parts else "0"

    def __repr__(self) -> str:
        return f"Size({self.source()})"


n, m, gw, mc, dc, nh = (Size({(d,): 1}) for d in DIMS)
#: the state [q, q', phi]
ny = 2 * n + 1

# --- control scalars --------------------------------------------------------------------------

#: flange fields (per flange: input, output), F_<NAME> is the offset in the flange's block
FLANGE_FIELDS = (
    ("COORD", "coordinate of the flange's member (-1: none)"),
    ("MOTION", "motion mode (1.0) or torque (0.0)"),
    ("STIFFNESS", "shaft stiffness, N m/rad"),
    ("DAMPING", "shaft damping, N m s/rad"),
)
N_FLANGES = 2
FLANGE_INDEX = {f"F_{name}": k for k, (name, _) in enumerate(FLANGE_FIELDS)}


class Scalar(NamedTuple):
    name: str  # C_<name> is its index
    doc: str
    count: int = 1  # entries (more than one: a block, C_<name> its first)
    input: bool = False  # a co-simulation input (C_INPUTS, in table order)


#: the control scalars at the float arena's start: clock and grid, inputs (SI), constants
CONTROL = (
    Scalar("TIME", "communication time, s"),
    Scalar("T_GRID", "last committed grid point, s"),
    Scalar("T_ANCHOR", "the grid's anchor, s"),
    Scalar("H", "internal grid step, s (0: not laid yet)"),
    Scalar("GRID_FREQ", "mesh frequency the grid was laid for, rad/s"),
    Scalar("INPUT_TIME", "when the inputs were last set, s"),
    Scalar("OMEGA", "mesh frequency the phase follows (0: rolling mode, it follows the motion), rad/s"),
    Scalar("BAD_STEP", "the grid step a refused step became non-finite in"),
    Scalar("MESH_FREQ", "input: prescribed mesh frequency, rad/s", input=True),
    Scalar("TAU_IN", "input: torque on the input flange, N m", input=True),
    Scalar("TAU_OUT", "input: torque on the output flange, N m", input=True),
    Scalar("PHI_IN", "input: input flange base angle, rad", input=True),
    Scalar("W_IN", "input: input flange base speed, rad/s", input=True),
    Scalar("PHI_OUT", "input: output flange base angle, rad", input=True),
    Scalar("W_OUT", "input: output flange base speed, rad/s", input=True),
    Scalar("H_NATURAL", "the internal step's bound from the highest natural period, s"),
    Scalar("STEPS_PER_MESH_PERIOD", "internal steps per mesh period (at least)"),
    Scalar("ROLLING", "1.0: rolling excitation (the mesh phase follows the motion)"),
    Scalar("MAX_MESH_FREQ", "rolling mode: the mesh frequency the internal step is sized for, rad/s"),
    Scalar("LENGTH_SCALE", "the length the deflection is divided by for delta_bar, m"),
    Scalar("ZERO", "always 0.0: where outputs of members without a coordinate are read"),
    Scalar("CYCLE_STATISTICS", "1.0: the mesh-cycle statistics are kept; 0.0: not computed"),
    Scalar("MESH_READY", "the workspace holds the next step's first stage (gearset.stepper)"),
    Scalar(
        "FLANGES",
        "per flange (input, output): " + ", ".join(doc for _, doc in FLANGE_FIELDS),
        N_FLANGES * len(FLANGE_FIELDS),
    ),
)


def _control_index() -> dict[str, int]:
    out, at = {}, 0
    for scalar in CONTROL:
        out[f"C_{scalar.name}"] = at
        at += scalar.count
    return out


#: control scalar -> index (C_TIME ...)
CONTROL_INDEX = _control_index()
N_CONTROL = sum(scalar.count for scalar in CONTROL)
#: the inputs' indices, in the order of the co-simulation model's INPUTS
C_INPUTS = tuple(CONTROL_INDEX[f"C_{s.name}"] for s in CONTROL if s.input)

# --- segments ---------------------------------------------------------------------------------

#: the output buffer's per-mesh blocks (after y_out and its derivative), one entry per mesh each
BUF_MESH_BLOCKS = (
    ("delta", "deflection, m"),
    ("delta_rate", "deflection rate, m/s"),
    ("stiffness", "mesh stiffness, N/m"),
    ("force", "mesh force, N"),
    ("delta_bar", "deflection / length scale"),
    ("te", "static transmission error, m"),
    ("contact", "contact state (gearset.element.contact_flank)"),
)
BUF_MESH = tuple(name for name, _ in BUF_MESH_BLOCKS)


@dataclass(frozen=True)
class Segment:
    """A run of entries of one arena. A segment with children is their concatenation; ``shape``
    (rows, cols) makes its view a C-ordered matrix."""

    name: str
    size: Size  # a segment with children: their sum, whatever is passed
    doc: str = ""
    children: tuple[Segment, ...] = ()
    shape: tuple[Size, Size] | None = None

    def __post_init__(self) -> None:
        if self.children:
            object.__setattr__(self, "size", sum((c.size for c in self.children), Size.of(0)))


def seg(name: str, size: Size | int, doc: str = "", shape: tuple[Size, Size] | None = None) -> Segment:
    return Segment(name, Size.of(size), doc, shape=shape)


def group(name: str, doc: str, *children: Segment) -> Segment:
    return Segment(name, Size.of(0), doc, tuple(children))


N_ACC, N_OUT, N_GLOB = (Size.of(s) for s in storage_sizes(m))

#: the float arena, in order
FLOAT_ARENA = (
    seg("control", N_CONTROL, "control scalars (CONTROL)"),
    seg("y", ny, "committed grid state [q, q', phi]"),
    group(
        "base",
        "the driven bases of motion flanges, per coordinate",
        seg("qb0", n, "base angle at the step's start, rad"),
        seg("vb", n, "base speed, rad/s"),
    ),
    group(
        "buf",
        "outputs at the communication point",
        seg("y_out", ny, "state [q, q', phi]"),
        seg("deriv", ny, "its time derivative"),
        *(seg(name, m, doc) for name, doc in BUF_MESH_BLOCKS),
        seg("shaft_torque", N_FLANGES, "torque each flange's shaft passes into the gear set, N m"),
    ),
    group(
        "cyc",
        "mesh-cycle statistics (gearset.cycles)",
        seg("acc", N_ACC, "accumulators"),
        seg("out", N_OUT, "the last cycle's statistics"),
        seg("glob", N_GLOB, "entries shared by all meshes"),
    ),
    seg("minv", n * n, "kernel data: M^-1", shape=(n, n)),
    seg("g_val", m * gw, "kernel data: values of the row-sparse G", shape=(m, gw)),
    seg("mesh", m * mc, "kernel data: per mesh", shape=(m, mc)),
    seg("dof", n * dc, "kernel data: per coordinate", shape=(n, dc)),
    group(
        "scratch",
        "scratch of the step",
        *(seg(f"k{i}", ny, f"RK4 stage {i}") for i in range(1, 5)),
        seg("tmp", ny, "RK4 stage state"),
        seg("x", m, "deflections at the step's start"),
        seg("cycle_scratch", BASIS_SIZE + m, "cycle_advance's scratch"),
        seg("yc", ny, "the committed state before the step (restored on a non-finite state)"),
        seg("cc", N_ACC + N_OUT + N_GLOB, "the statistics before the step (likewise)"),
        seg("qb", n, "base angle at the last grid point"),
        seg("yo", ny, "state at the communication point off the grid"),
        seg("cos_b", nh, "harmonic basis: cos"),
        seg("sin_b", nh, "harmonic basis: sin"),
        seg("w_delta", m, "workspace: deflection"),
        seg("w_ddelta", m, "workspace: deflection rate"),
        seg("w_k", m, "workspace: stiffness"),
        seg("w_force", m, "workspace: force"),
        seg("gen", n, "workspace: generalised forces"),
        seg("deriv", ny, "derivative of the outputs' state"),
    ),
)
#: the int arena, in order
INT_ARENA = (
    seg("header", I_HEADER, "sizes (INT_HEADER)"),
    seg("g_idx", m * gw, "kernel data: column indices of the row-sparse G", shape=(m, gw)),
)
#: the float arena's top-level segments
SEGMENTS = tuple(s.name for s in FLOAT_ARENA)


class Placed(NamedTuple):
    """A segment at its place: ``ident`` names it in generated code (path joined by "_")."""

    path: str
    ident: str
    segment: Segment
    start: Size
    depth: int


def placed(table: tuple[Segment, ...]) -> list[Placed]:
    """Every segment of ``table``, nested ones after their parent (preorder), with its start as a
    closed-form polynomial."""
    out: list[Placed] = []

    def walk(segments: tuple[Segment, ...], start: Size, prefix: str, depth: int) -> None:
        for s in segments:
            path = prefix + s.name
            out.append(Placed(path, path.replace(".", "_"), s, start, depth))
            walk(s.children, start, path + ".", depth + 1)
            start = start + s.size

    walk(table, Size.of(0), "", 0)
    return out


def total(table: tuple[Segment, ...]) -> Size:
    return sum((s.size for s in table), Size.of(0))


# --- generated code ---------------------------------------------------------------------------


def _running(table: tuple[Segment, ...]) -> tuple[list[str], str]:
    """Statements that set ``s_<ident>`` (start) and ``z_<ident>`` (size) of every segment, each
    start from the one before it (a few operations each: the compiled code is typed and lowered
    per operation), and the expression of the total."""
    lines: list[str] = []

    def walk(segments: tuple[Segment, ...], start: str, prefix: str) -> str:
        for seg_ in segments:
            ident = (prefix + seg_.name).replace(".", "_")
            lines.append(f"    s_{ident} = {start}")
            lines.append(f"    z_{ident} = {seg_.size.source()}")
            walk(seg_.children, f"s_{ident}", prefix + seg_.name + ".")
            start = f"s_{ident} + z_{ident}"
        return start

    end = walk(table, "0", "")
    return lines, end


def _generated_source(float_table: tuple[Segment, ...], int_table: tuple[Segment, ...]) -> str:
    """The source of the jitable layout functions (see the module's docstring)."""
    dims = ", ".join(DIMS)
    header = ", ".join(f"ints[{HEADER_INDEX[const]}]" for _, const, _ in INT_HEADER)
    lines = []
    for kind, table, arena in (("float", float_table, "reals"), ("int", int_table, "ints")):
        spots = placed(table)
        names = f"{kind.capitalize()}"
        running, end = _running(table)
        lines += [
            "@register_jitable",
            f"def {kind}_starts({dims}):",
            *running,
            f"    return {names}Starts({', '.join(f's_{p.ident}' for p in spots)}, {end})",
            "",
            "@register_jitable",
            f"def {kind}_sizes({dims}):",
            *running,
            f"    return {names}Sizes({', '.join(f'z_{p.ident}' for p in spots)})",
            "",
            "@register_jitable",
            f"def {kind}_views({'reals, ints' if kind == 'float' else 'ints'}):",
            f"    {dims} = {header}",
            *running,
            f"    return {names}Views(",
        ]
        for p in spots:
            view = f"window({arena}, s_{p.ident}, z_{p.ident})"
            if p.segment.shape is not None:
                rows, cols = p.segment.shape
                view = f"matrix({view}, {rows.source()}, {cols.source()})"
            lines.append(f"        {view},  # {p.path}")
        lines += ["    )", ""]
    top = [p for p in placed(float_table) if p.depth == 0]
    running, end = _running(float_table)
    lines += [
        "@register_jitable",
        f"def segment_sizes({dims}):",
        *running,
        f"    return ({', '.join(f'z_{p.ident}' for p in top)},)",
        "",
        "@register_jitable",
        f"def segment_starts({dims}):",
        *running,
        f"    return ({', '.join(f's_{p.ident}' for p in top)}, {end})",
        "",
    ]
    return "\n".join(lines)


def _namedtuples(float_table, int_table) -> dict[str, type]:
    out = {}
    for kind, table in (("Float", float_table), ("Int", int_table)):
        idents = [p.ident for p in placed(table)]
        if len(set(idents)) != len(idents):
            raise ValueError(f"{kind.lower()} arena: segment identifiers repeat: {idents}")
        out[f"{kind}Starts"] = collections.namedtuple(f"{kind}Starts", [*idents, "end"])
        out[f"{kind}Sizes"] = collections.namedtuple(f"{kind}Sizes", idents)
        out[f"{kind}Views"] = collections.namedtuple(f"{kind}Views", idents)
    return out


def _compile(float_table, int_table) -> dict[str, object]:
    source = _generated_source(float_table, int_table)
    namespace: dict[str, object] = {"register_jitable": register_jitable, "window": window, "matrix": matrix}
    namespace.update(_namedtuples(float_table, int_table))
    exec(compile(source, "<gearset.arena: generated layout>", "exec"), namespace)
    return namespace


GENERATED_SOURCE = _generated_source(FLOAT_ARENA, INT_ARENA)
_generated = _compile(FLOAT_ARENA, INT_ARENA)
FloatStarts, FloatSizes, FloatViews = (_generated[k] for k in ("FloatStarts", "FloatSizes", "FloatViews"))
IntStarts, IntSizes, IntViews = (_generated[k] for k in ("IntStarts", "IntSizes", "IntViews"))
float_starts = _generated["float_starts"]
float_sizes = _generated["float_sizes"]
float_views = _generated["float_views"]
int_starts = _generated["int_starts"]
int_sizes = _generated["int_sizes"]
int_views = _generated["int_views"]
segment_starts = _generated["segment_starts"]
segment_sizes = _generated["segment_sizes"]

# --- checks -----------------------------------------------------------------------------------


class Span(NamedTuple):
    start: int
    size: int


def walk_spans(table: tuple[Segment, ...], dims: Mapping[str, int]) -> dict[str, Span]:
    """Every segment's span, by path, from its size alone and its place in the table (not from
    the closed-form starts the generated code uses); a parent's size is its children's sum."""
    out: dict[str, Span] = {}

    def walk(segments: tuple[Segment, ...], start: int, prefix: str) -> int:
        for s in segments:
            path = prefix + s.name
            out[path] = Span(start, 0)  # in table order: the parent before its children
            size = walk(s.children, start, path + ".") - start if s.children else s.size.value(dims)
            out[path] = Span(start, size)
            start += size
        return start

    walk(table, 0, "")
    return out


def tiling_problems(spans: Mapping[str, Span], length: int, what: str = "arena") -> list[str]:
    """Gaps, overlaps and overhangs: the top-level spans must tile [0, length) and each parent's
    children must tile the parent (a path's parent is the path up to its last dot)."""
    problems = []
    families: dict[str, list[tuple[str, Span]]] = {}
    for path, span in spans.items():
        families.setdefault(path.rpartition(".")[0], []).append((path, span))
    for parent, members in families.items():
        lo, hi = (0, length) if not parent else (spans[parent].start, sum(spans[parent]))
        label = what if not parent else f"{what} segment {parent}"
        at = lo
        for path, span in sorted(members, key=lambda e: (e[1].start, e[1].size)):
            if span.size < 0:
                problems.append(f"{path}: negative size {span.size}")
            if span.start > at:
                problems.append(f"{label}: gap [{at}, {span.start}) before {path}")
            elif span.start < at:
                problems.append(
                    f"{label}: {path} at {span.start} overlaps the segment before it (ends at {at})"
                )
            at = max(at, span.start + span.size)
        if at != hi:
            problems.append(f"{label}: its segments end at {at}, not at {hi}")
    return problems


def _view_problems(name: str, view: np.ndarray, arena: np.ndarray, span: Span) -> list[str]:
    if not isinstance(view, np.ndarray) or view.dtype != arena.dtype or not view.flags.c_contiguous:
        return [f"{name}: not a contiguous {arena.dtype} array"]
    if view.size and not np.shares_memory(view, arena):
        return [f"{name}: not a view into its arena"]
    offset, rest = divmod(
        view.__array_interface__["data"][0] - arena.__array_interface__["data"][0], arena.itemsize
    )
    if view.size and (rest or offset != span.start) or view.size != span.size:
        return [
            f"{name}: a view at {offset} of {view.size} entries; the table says {span.start}, {span.size}"
        ]
    return []


def check_layout(
    reals: np.ndarray,
    ints: np.ndarray,
    views: Mapping[str, tuple[str, np.ndarray]] | None = None,
    float_table: tuple[Segment, ...] | None = None,
    int_table: tuple[Segment, ...] | None = None,
) -> list[str]:
    """Every way the arenas ``reals`` / ``ints`` can disagree with the tables (default: this
    module's), as messages (none: they agree). The tables are walked afresh and compared with:
    the arenas' lengths, the tiling, the closed-form starts, what the generated functions
    return (starts, sizes, views) and a caller's ``views`` ({label: (segment path, array)},
    an int segment's path prefixed "ints.": e.g. gearset.stepper.named_views)."""
    float_table = FLOAT_ARENA if float_table is None else float_table
    int_table = INT_ARENA if int_table is None else int_table
    dims = dims_of(ints)
    d = dims._asdict()
    problems = []
    for what, table, arena, starts, sizes, view_of in (
        (
            "float arena",
            float_table,
            reals,
            float_starts(*dims),
            float_sizes(*dims),
            float_views(reals, ints),
        ),
        ("int arena", int_table, ints, int_starts(*dims), int_sizes(*dims), int_views(ints)),
    ):
        spans = walk_spans(table, d)
        length = sum(spans[s.name].size for s in table)
        if length != len(arena):
            problems.append(
                f"{what}: the table's segments add up to {length} entries, the arena has {len(arena)}"
            )
        problems += tiling_problems(spans, length, what)
        spots = {p.path: p for p in placed(table)}
        if list(spots) != list(spans):
            problems.append(
                f"{what}: the table's segments {list(spans)} are not the placed ones {list(spots)}"
            )
        generated = set(starts._fields) - {"end"}
        if generated != {p.ident for p in spots.values()}:
            problems.append(f"{what}: the generated code has other segments than the table")
        if starts.end != length:
            problems.append(f"{what}: the generated total is {starts.end}, the table's {length}")
        for path, span in spans.items():
            p = spots.get(path)
            if p is None:
                continue
            closed = Span(p.start.value(d), p.segment.size.value(d))
            if closed != span:
                problems.append(f"{what} {path}: closed form {closed}, table {span}")
            if p.ident not in generated:
                continue
            made = Span(getattr(starts, p.ident), getattr(sizes, p.ident))
            if made != span:
                problems.append(f"{what} {path}: generated {made}, table {span}")
            problems += _view_problems(
                f"{what} {path} (generated view)", _flat(getattr(view_of, p.ident)), arena, span
            )
    if views:
        float_spans, int_spans = walk_spans(float_table, d), walk_spans(int_table, d)
        for label, (path, view) in views.items():
            name, arena, spans = path, reals, float_spans
            if path.startswith("ints."):
                name, arena, spans = path[len("ints.") :], ints, int_spans
            if name not in spans:
                problems.append(f"view {label}: no segment {path}")
                continue
            problems += _view_problems(f"view {label} ({path})", _flat(view), arena, spans[name])
    return problems


def _flat(view):
    """A contiguous matrix view as its flat run (the same memory)."""
    return view.reshape(-1) if isinstance(view, np.ndarray) and view.flags.c_contiguous else view


# --- C header ---------------------------------------------------------------------------------


def _c_comment(text: str) -> str:
    return text.replace("*/", "* /")


def c_header(guard: str = "GEARSET_ARENA_H") -> str:
    """The arenas' layout for C: #defines of the control scalar indices (GEARSET_C_*, with
    GEARSET_N_CONTROL and the inputs GEARSET_C_INPUT_<k>), the flange fields (GEARSET_F_*), the
    int header (GEARSET_I_*), the status codes (GEARSET_STATUS_*), and per segment
    ``gearset_start_<ident>`` / ``gearset_size_<ident>`` from the int arena's header, with the
    totals ``gearset_n_reals`` / ``gearset_n_ints``."""
    from . import stepper  # the status codes of the step (stepper imports this module)

    out = [
        "/* The co-simulation arenas' layout (gearset.arena): generated, do not edit.",
        " * python -m gearset.arena --header OUT.h writes it. */",
        f"#ifndef {guard}",
        f"#define {guard}",
        "",
        "#include <stdint.h>",
        "",
        "/* control scalars: indices in the float arena */",
    ]
    for scalar in CONTROL:
        name = f"C_{scalar.name}"
        span = f" ({scalar.count} entries)" if scalar.count > 1 else ""
        out.append(f"#define GEARSET_{name} {CONTROL_INDEX[name]} /* {_c_comment(scalar.doc)}{span} */")
    out.append(f"#define GEARSET_N_CONTROL {N_CONTROL}")
    out.append("/* the co-simulation inputs, in the model's input order */")
    for k, index in enumerate(C_INPUTS):
        name = next(n for n, i in CONTROL_INDEX.items() if i == index)
        out.append(f"#define GEARSET_C_INPUT_{k} {index} /* {name} */")
    out.append(f"#define GEARSET_N_INPUTS {len(C_INPUTS)}")
    out += ["", "/* per flange block at GEARSET_C_FLANGES + GEARSET_N_FLANGE_FIELDS * flange */"]
    for name, doc in FLANGE_FIELDS:
        out.append(f"#define GEARSET_F_{name} {FLANGE_INDEX['F_' + name]} /* {_c_comment(doc)} */")
    out += [f"#define GEARSET_N_FLANGE_FIELDS {len(FLANGE_FIELDS)}", f"#define GEARSET_N_FLANGES {N_FLANGES}"]
    out += ["", "/* int arena header: the dimensions */"]
    for dim, const, doc in INT_HEADER:
        out.append(f"#define GEARSET_{const} {HEADER_INDEX[const]} /* {dim}: {_c_comment(doc)} */")
    out.append(f"#define GEARSET_I_HEADER {I_HEADER}")
    out += ["", "/* status of a step */"]
    statuses = {
        "STATUS_OK": STATUS_OK,
        "STATUS_NONFINITE": STATUS_NONFINITE,
        "STATUS_TIME": stepper.STATUS_TIME,
        "STATUS_BAD_INPUT": stepper.STATUS_BAD_INPUT,
    }
    out += [f"#define GEARSET_{name} {value}" for name, value in statuses.items()]
    out += ["", "/* gearset_input_problems' bits besides bit k, input k not finite */"]
    out += [f"#define GEARSET_{name} {getattr(stepper, name)}" for name in ("BAD_MESH_FREQ", "BAD_STEP")]
    out += [
        "",
        "/* GEARSET_C_MESH_READY when the outputs' derivative is also the next step's first stage */",
        f"#define GEARSET_MESH_AND_K1 {stepper.MESH_AND_K1!r}",
    ]
    out += ["", f"/* the output buffer's per-mesh blocks: {', '.join(BUF_MESH)} */"]
    out.append(f"#define GEARSET_N_BUF_MESH {len(BUF_MESH)}")

    def function(name: str, value: Size, doc: str) -> list[str]:
        used = value.uses()
        body = [f"    const int64_t {d} = ints[GEARSET_{HEADER_INDEX_NAME[d]}];" for d in used]
        if not used:
            body = ["    (void)ints;"]
        return [
            f"/* {_c_comment(doc)} */",
            f"static inline int64_t gearset_{name}(const int64_t *ints) {{",
            *body,
            f"    return {value.source()};",
            "}",
        ]

    for what, table, total_name in (("float", FLOAT_ARENA, "n_reals"), ("int", INT_ARENA, "n_ints")):
        out += ["", f"/* {what} arena segments: start and size, from the int arena's header */"]
        for p in placed(table):
            doc = f"{what} arena {p.path}: {p.segment.doc}" if p.segment.doc else f"{what} arena {p.path}"
            out += function(f"start_{p.ident}", p.start, doc)
            out += function(f"size_{p.ident}", p.segment.size, f"entries of {p.path}")
        out += function(total_name, total(table), f"entries of the {what} arena")
    out += ["", f"#endif /* {guard} */", ""]
    return "\n".join(out)


HEADER_INDEX_NAME = {dim: const for dim, const, _ in INT_HEADER}


def describe() -> Iterator[str]:
    """The tables as text (for people)."""
    for what, table in (("float arena", FLOAT_ARENA), ("int arena", INT_ARENA)):
        yield what
        for p in placed(table):
            start, size = p.start.source(), p.segment.size.source()
            yield f"  {'  ' * p.depth}{p.path:<24} start {start:<40} size {size}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m gearset.arena", description=__doc__.splitlines()[0])
    parser.add_argument("--header", metavar="OUT.h", help="write the C header there ('-': standard output)")
    args = parser.parse_args(argv)
    if args.header is None:
        print("\n".join(describe()))
    elif args.header == "-":
        sys.stdout.write(c_header())
    else:
        with open(args.header, "w", encoding="utf-8") as f:
            f.write(c_header())
    return 0


if __name__ == "__main__":
    from gearset.arena import main as _main  # the module the step uses, not a second copy

    raise SystemExit(_main())
