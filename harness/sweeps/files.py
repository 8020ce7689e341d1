"""The files of one sweep direction: ``sweep_<direction>.csv`` (one row per finished point,
appended and flushed at once), a signature of what determines the results, and for stepped
sweeps the FMU state after the last point (with that point's row inside it).

Only the process that owns the output folder writes them: the serial sweep, or the Dask client
(workers send rows and states back). ``resume`` continues from them; a point is never redone
nor lost, also when the run was killed between two writes.
"""

from __future__ import annotations

import base64
import json
import os
from pathlib import Path

from gearset.errors import ParameterError
from harness.results import CsvAppender


class ResumeError(ParameterError):
    """The files in the output folder belong to a different run."""


def csv_path(out: str | Path, direction: str) -> Path:
    return Path(out) / f"sweep_{direction}.csv"


def _checkpoint_path(out: str | Path, direction: str) -> Path:
    return Path(out) / f".sweep_{direction}.checkpoint.json"


#: FMU state after a point: (serialized FMU state, FMU time)
State = tuple[bytes, float]


class DirectionFiles:
    """Opens (or resumes) one direction's files; ``record`` writes a finished point.

    ``rows`` are the points already on disk, ``state`` the FMU state to continue a stepped
    sweep from (None: start from rest), ``missing`` the point indices still to run.
    Independent points may finish in any order; they are matched by their index column."""

    def __init__(
        self,
        out: str | Path,
        direction: str,
        names: list[str],
        count: int,
        signature: str,
        stepped: bool,
        resume: bool = False,
    ) -> None:
        self.path = csv_path(out, direction)
        self.checkpoint = _checkpoint_path(out, direction)
        self.signature, self.stepped = signature, stepped
        self.index_column = names.index("index")
        self.state: State | None = None
        sig_file = Path(out) / f".sweep_{direction}.signature"
        resuming = resume and self.path.exists()
        if resuming and (not sig_file.exists() or sig_file.read_text() != signature):
            raise ResumeError([f"{self.path} was written with other parameters or options"], "resume")
        # a torn last row is dropped: its point is restored from the checkpoint or recomputed
        self.table = CsvAppender(self.path, names, resume=resuming)
        self.rows = self.table.rows
        if resuming:
            if self.checkpoint.exists():
                saved = json.loads(self.checkpoint.read_text())
                # killed between the checkpoint and the CSV append: the row is in the checkpoint
                if saved["index"] == len(self.rows):
                    self.table.append(saved["row"])
                if saved["index"] == len(self.rows) - 1:
                    self.state = (base64.b64decode(saved["state"]), saved["time"])
            if self.rows and stepped and self.state is None:
                raise ResumeError([f"{self.path} has points but no matching FMU checkpoint"], "resume")
        else:
            self.checkpoint.unlink(missing_ok=True)
            sig_file.write_text(signature)
        done = {int(r[self.index_column]) for r in self.rows}
        self.missing = [i for i in range(count) if i not in done]

    def record(self, index: int, row: list[float], state: State | None = None) -> None:
        """Write a finished point: for a stepped sweep the checkpoint first, with the row inside
        it, so a kill between the two writes loses nothing (resume appends it)."""
        if self.stepped:
            blob, t = state
            payload = {
                "signature": self.signature,
                "index": index,
                "time": t,
                "row": row,
                "state": base64.b64encode(blob).decode(),
            }
            tmp = self.checkpoint.with_suffix(".tmp")
            tmp.write_text(json.dumps(payload))
            os.replace(tmp, self.checkpoint)
        self.table.append(row)

    def sorted_rows(self) -> list[list[float]]:
        return sorted(self.rows, key=lambda r: r[self.index_column])


__all__ = ["DirectionFiles", "ResumeError", "State", "csv_path"]
