"""The variable image of the native FMU (``resources/gearset.bin``): the table that says what
each value reference reads or writes. A parameter is an entry of the set-up vector
(gearset.setup_vector) that the compiled set-up (gearset.cosim_setup) builds the model from; an
output is an index into the float arena, one per fixed member (the coordinates follow it); an
input is its slot among the inputs. The C layer (fmi2_gearset.c) keeps the values, runs the
compiled checks, set-up, initialisation and steps, and computes nothing itself.

Format (little-endian): magic ``GEARNAT2``, uint32 version and a reserved uint32, the state hash,
the code hash and the GUID (64 bytes each, NUL-padded), int64 counts of variables and text bytes,
then the variables (``VARIABLE`` each) and the text (NUL-terminated names and string values).
"""

from __future__ import annotations

import ctypes
import hashlib
import struct
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import Any

import numpy as np

from gearset.setup_vector import INDEX, N_FIELDS
from gearset.stepper import C_INPUTS

MAGIC = b"GEARNAT2"
#: a serialized FMU state (fmi2_gearset.c's fmi2SerializeFMUstate): magic, state hash, int32
#: mode and fresh flag, the start time, the values (``Values``), int64 arena sizes, then the
#: two arenas
STATE_MAGIC = b"GEARSTA2"
#: the instance's modes (fmi2_gearset.c's Mode): instantiated, initialisation, step, terminated
M_STEP = 2
VERSION = 2
#: vr, type, kind, index, value, text offset, name offset, arena index per fixed member
VARIABLE = struct.Struct("<qiiqdqq4q")
TYPES = {"Real": 0, "Integer": 1, "Boolean": 2, "String": 3}
(K_CONSTANT, K_INPUT, K_ARENA, K_MODEL_HASH, K_STATUS, K_FIXED_PARAMETER, K_TUNABLE_PARAMETER,
 K_OUTPUT_TORQUE) = range(8)  # fmt: skip
TEXT_SIZE = 64


class Values(ctypes.Structure):
    """fmi2_gearset.c's Values: what the master set, as a serialized state holds it."""

    _fields_ = [
        ("setup", ctypes.c_double * N_FIELDS),
        ("texts", (ctypes.c_char * TEXT_SIZE) * N_FIELDS),
        ("inputs", ctypes.c_double * len(C_INPUTS)),
        ("explicit_input", ctypes.c_int32 * len(C_INPUTS)),
        ("invalid", ctypes.c_int32),
        ("dirty", ctypes.c_int32),
        ("output_torque", ctypes.c_double),
    ]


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
    slots: tuple[int, int, int, int] = (0, 0, 0, 0)


def _number(kind: str, text: str) -> float:
    if kind == "Real":
        return float(text)
    if kind == "Boolean":
        return 1.0 if text in ("true", "1") else 0.0
    return float(int(text))


def variable_table(
    xml_text: str, slots: dict[str, tuple[int, int, int, int]], entries: dict[str, str], tunable: set[str],
    input_index: dict[str, int], output_torque: float,
) -> list[Entry]:  # fmt: skip
    """The table of every ScalarVariable of the modelDescription ``xml_text``: a parameter is
    its set-up vector entry (``entries``: FMU name -> entry name; ``tunable``: the names that may
    change after initialisation), a calculated parameter the set-up's output torque
    (``output_torque``: its start), an input its slot of the inputs, a Real or Integer output its
    arena index per fixed member (``slots``). Raises ValueError for a variable it cannot place."""
    out, problems = [], []
    for sv in ET.fromstring(xml_text).find("ModelVariables").findall("ScalarVariable"):
        name, vr, causality = sv.get("name"), int(sv.get("valueReference")), sv.get("causality")
        element = next(iter(sv))
        kind, start = element.tag, element.get("start")
        if causality == "parameter" and entries.get(name) in INDEX:
            k = K_TUNABLE_PARAMETER if name in tunable else K_FIXED_PARAMETER
            if kind == "String":
                out.append(Entry(name, vr, kind, k, index=INDEX[entries[name]], text=start))
            else:
                out.append(Entry(name, vr, kind, k, index=INDEX[entries[name]], value=_number(kind, start)))
        elif causality == "calculatedParameter" and name == "load.output_torque":
            out.append(Entry(name, vr, kind, K_OUTPUT_TORQUE, value=float(output_torque)))
        elif causality == "input":
            out.append(Entry(name, vr, kind, K_INPUT, index=input_index[name], value=_number(kind, start)))
        elif name == "model_hash":
            out.append(Entry(name, vr, kind, K_MODEL_HASH))
        elif name == "status_message":
            out.append(Entry(name, vr, kind, K_STATUS))
        elif kind in ("Real", "Integer") and name in slots:
            out.append(Entry(name, vr, kind, K_ARENA, index=slots[name][0], slots=slots[name]))
        else:
            problems.append(f"{name} ({causality} {kind}): no place in the native FMU's tables")
    if problems:
        raise ValueError("; ".join(problems))
    return out


def state_hash(code_hash: str, native_sources: bytes, table: list[Entry]) -> str:
    """SHA-256 of what a saved state belongs to: the model's code, the C layer and the variables."""
    digest = hashlib.sha256()
    for part in (code_hash.encode(), native_sources, repr(table).encode()):
        digest.update(hashlib.sha256(part).digest())
    return digest.hexdigest()


def _fixed(text: str, size: int = 64) -> bytes:
    data = text.encode("ascii")
    if len(data) > size:
        raise ValueError(f"{text!r} is longer than {size} bytes")
    return data.ljust(size, b"\0")


def image_bytes(table: list[Entry], hashes: tuple[str, str], guid: str) -> bytes:
    """The image file's bytes (``hashes``: the state hash and the code hash)."""
    text = bytearray(b"\0")  # offset 0: the empty string
    offsets: dict[str, int] = {"": 0}

    def intern(s: str) -> int:
        if s not in offsets:
            offsets[s] = len(text)
            text.extend(s.encode("utf-8") + b"\0")
        return offsets[s]

    rows = b"".join(
        VARIABLE.pack(e.vr, TYPES[e.type], e.kind, e.index, e.value, intern(e.text), intern(e.name), *e.slots)
        for e in table
    )
    head = MAGIC + struct.pack("<II", VERSION, 0) + _fixed(hashes[0]) + _fixed(hashes[1]) + _fixed(guid)
    return head + struct.pack("<qq", len(table), len(text)) + rows + bytes(text)


def read_state(data: bytes) -> dict[str, Any]:
    """The parts of a serialized FMU state of the native FMU."""
    if data[:8] != STATE_MAGIC:
        raise ValueError("not a serialized state of the native gear-set FMU")
    at = 8 + 64
    mode, fresh = struct.unpack_from("<ii", data, at)
    (start_time,) = struct.unpack_from("<d", data, at + 8)
    at += 16
    values = Values.from_buffer_copy(data, at)
    at += ctypes.sizeof(Values)
    n_reals, n_ints = struct.unpack_from("<qq", data, at)
    at += 16
    if at + 8 * (n_reals + n_ints) != len(data):
        raise ValueError("truncated or corrupt state")
    reals = np.frombuffer(data, "<f8", n_reals, at)
    ints = np.frombuffer(data, "<i8", n_ints, at + 8 * n_reals)
    return {
        "state_hash": data[8:72].decode(), "mode": mode, "fresh": bool(fresh), "start_time": start_time,
        "inputs": list(values.inputs), "setup": list(values.setup), "reals": reals, "ints": ints,
    }  # fmt: skip


def state_kernel_state(data: bytes) -> list[float]:
    """The kernel state [q, q', phi] at the communication time in a serialized native FMU state
    (the outputs' state, as gearset_fmu.cosim.saved_kernel_state reads the pythonfmu FMU's); []
    before the instance was initialised."""
    from gearset.stepper import I_GW, I_M, I_N, I_NH, SEGMENTS, segment_starts

    state = read_state(data)
    if (state["mode"] < M_STEP and not state["fresh"]) or not len(state["ints"]):
        return []
    ints = state["ints"]
    n = int(ints[I_N])
    at = segment_starts(n, int(ints[I_M]), *(int(x) for x in ints[I_GW : I_NH + 1]))[SEGMENTS.index("buf")]
    return state["reals"][at : at + 2 * n + 1].tolist()
