"""The set-up image of the native FMU (``resources/gearset.bin``): the co-simulation arenas as
the set-up leaves them (assembly, statics, the step bounds: everything before
``gearset.stepper.cosim_start``), and the variable table that says what each value reference
reads or writes. The C layer (fmi2_gearset.c) copies the arenas into each instance and runs the
compiled initialisation and steps on them; it computes nothing itself.

Format (little-endian): magic ``GEARNAT1``, uint32 version and a reserved uint32, the state hash,
the code hash and the GUID (64 bytes each, NUL-padded), int64 counts of floats, ints, variables
and text bytes, then the float arena, the int arena, the variables (``VARIABLE`` each) and the
text (NUL-terminated names and string values).
"""

from __future__ import annotations

import hashlib
import struct
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Any

import numpy as np

MAGIC = b"GEARNAT1"
#: a serialized FMU state (fmi2_gearset.c's fmi2SerializeFMUstate): magic, state hash, int32
#: mode and fresh flag, the start time, the inputs, int64 arena sizes, then the two arenas
STATE_MAGIC = b"GEARSTA1"
#: the instance's modes (fmi2_gearset.c's Mode): instantiated, initialisation, step, terminated
M_STEP = 2
VERSION = 1
#: vr, type, kind, index, value, text offset, name offset
VARIABLE = struct.Struct("<qiiqdqq")
TYPES = {"Real": 0, "Integer": 1, "Boolean": 2, "String": 3}
K_CONSTANT, K_INPUT, K_ARENA, K_MODEL_HASH, K_STATUS = range(5)


@dataclass(frozen=True)
class Entry:
    """One row of the variable table (see fmi2_gearset.c's Variable)."""

    name: str
    vr: int
    type: str
    kind: int
    index: int = 0
    value: float = 0.0
    text: str = ""


def _number(kind: str, text: str) -> float:
    if kind == "Real":
        return float(text)
    if kind == "Boolean":
        return 1.0 if text in ("true", "1") else 0.0
    return float(int(text))


def variable_table(xml_text: str, model: Any, input_index: dict[str, int]) -> list[Entry]:
    """The table of every ScalarVariable of the modelDescription ``xml_text``: a parameter
    reads its start (the value the set-up ran with), a calculated parameter the model's value,
    an input its slot of the inputs, a Real or Integer output its arena index (``model``'s
    ``real_slots`` and ``integer_slots``). Raises ValueError for a variable it cannot place."""
    real_slots, integer_slots = model.real_slots(), model.integer_slots()
    out, problems = [], []
    for sv in ET.fromstring(xml_text).find("ModelVariables").findall("ScalarVariable"):
        name, vr, causality = sv.get("name"), int(sv.get("valueReference")), sv.get("causality")
        element = next(iter(sv))
        kind, start = element.tag, element.get("start")
        if causality == "parameter":
            if kind == "String":
                out.append(Entry(name, vr, kind, K_CONSTANT, text=start))
            else:
                out.append(Entry(name, vr, kind, K_CONSTANT, value=_number(kind, start)))
        elif causality == "calculatedParameter" and name == "load.output_torque":
            out.append(Entry(name, vr, kind, K_CONSTANT, value=float(model.output_torque_static)))
        elif causality == "input":
            out.append(Entry(name, vr, kind, K_INPUT, index=input_index[name], value=_number(kind, start)))
        elif name == "model_hash":
            out.append(Entry(name, vr, kind, K_MODEL_HASH))
        elif name == "status_message":
            out.append(Entry(name, vr, kind, K_STATUS))
        elif kind == "Real" and name in real_slots:
            out.append(Entry(name, vr, kind, K_ARENA, index=real_slots[name]))
        elif kind == "Integer" and name in integer_slots:
            out.append(Entry(name, vr, kind, K_ARENA, index=integer_slots[name]))
        else:
            problems.append(f"{name} ({causality} {kind}): no place in the native FMU's tables")
    if problems:
        raise ValueError("; ".join(problems))
    return out


def state_hash(code_hash: str, native_sources: bytes, reals: np.ndarray, ints: np.ndarray) -> str:
    """SHA-256 of what a saved state belongs to: the model's code, the C layer and the set-up."""
    digest = hashlib.sha256()
    for part in (code_hash.encode(), native_sources, reals.tobytes(), ints.tobytes()):
        digest.update(hashlib.sha256(part).digest())
    return digest.hexdigest()


def _fixed(text: str, size: int = 64) -> bytes:
    data = text.encode("ascii")
    if len(data) > size:
        raise ValueError(f"{text!r} is longer than {size} bytes")
    return data.ljust(size, b"\0")


def image_bytes(
    reals: np.ndarray, ints: np.ndarray, table: list[Entry], hashes: tuple[str, str], guid: str
) -> bytes:
    """The image file's bytes (``hashes``: the state hash and the code hash)."""
    text = bytearray(b"\0")  # offset 0: the empty string
    offsets: dict[str, int] = {"": 0}

    def intern(s: str) -> int:
        if s not in offsets:
            offsets[s] = len(text)
            text.extend(s.encode("utf-8") + b"\0")
        return offsets[s]

    rows = b"".join(
        VARIABLE.pack(e.vr, TYPES[e.type], e.kind, e.index, e.value, intern(e.text), intern(e.name))
        for e in table
    )
    reals = np.ascontiguousarray(reals, dtype="<f8")
    ints = np.ascontiguousarray(ints, dtype="<i8")
    head = MAGIC + struct.pack("<II", VERSION, 0) + _fixed(hashes[0]) + _fixed(hashes[1]) + _fixed(guid)
    counts = struct.pack("<qqqq", reals.size, ints.size, len(table), len(text))
    return head + counts + reals.tobytes() + ints.tobytes() + rows + bytes(text)


def read_state(data: bytes) -> dict[str, Any]:
    """The parts of a serialized FMU state of the native FMU."""
    from gearset.stepper import C_INPUTS

    if data[:8] != STATE_MAGIC:
        raise ValueError("not a serialized state of the native gear-set FMU")
    at = 8 + 64
    mode, fresh = struct.unpack_from("<ii", data, at)
    at += 8
    n_inputs = len(C_INPUTS)
    start_time, *inputs = struct.unpack_from(f"<{1 + n_inputs}d", data, at)
    at += 8 * (1 + n_inputs)
    n_reals, n_ints = struct.unpack_from("<qq", data, at)
    at += 16
    reals = np.frombuffer(data, "<f8", n_reals, at)
    ints = np.frombuffer(data, "<i8", n_ints, at + 8 * n_reals)
    if at + 8 * (n_reals + n_ints) != len(data):
        raise ValueError("truncated or corrupt state")
    return {"state_hash": data[8:72].decode(), "mode": mode, "fresh": bool(fresh), "start_time": start_time,
            "inputs": inputs, "reals": reals, "ints": ints}  # fmt: skip


def state_kernel_state(data: bytes) -> list[float]:
    """The kernel state [q, q', phi] at the communication time in a serialized native FMU state
    (the outputs' state, as gearset_fmu.cosim.saved_kernel_state reads the pythonfmu FMU's); []
    before the instance was initialised."""
    from gearset.stepper import I_GW, I_M, I_N, I_NH, SEGMENTS, segment_starts

    state = read_state(data)
    if state["mode"] < M_STEP and not state["fresh"]:
        return []
    ints = state["ints"]
    n = int(ints[I_N])
    at = segment_starts(n, int(ints[I_M]), *(int(x) for x in ints[I_GW : I_NH + 1]))[SEGMENTS.index("buf")]
    return state["reals"][at : at + 2 * n + 1].tolist()
