"""The one CSV writer: fmpy reads what it writes, a torn last row is dropped on resume, and a file
of another run is not extended."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy.util import read_csv as fmpy_read_csv

from harness.results import CsvAppender, complete_rows, read_csv, write_csv


def test_fmpy_reads_the_written_table_exactly(tmp_path):
    columns = {"time": np.linspace(0, 1, 5), "s2b[1].delta": np.array([1e-5, -2e-5, 1 / 3, np.pi, 0.0])}
    path = write_csv(tmp_path / "t.csv", columns)
    back = fmpy_read_csv(str(path))
    assert back.dtype.names == ("time", "s2b[1].delta")
    assert np.array_equal(back["s2b[1].delta"], columns["s2b[1].delta"])  # %.17g round-trips
    assert np.array_equal(read_csv(path)["time"], columns["time"])


def test_resume_drops_a_torn_row_and_keeps_the_complete_ones(tmp_path):
    path = tmp_path / "sweep.csv"
    table = CsvAppender(path, ["omega", "amplitude"])
    table.append([0.1, 1.5])
    table.append([0.2, 2.5])
    with path.open("a") as f:
        f.write("0.3,3.")  # a kill in the middle of a row
    assert complete_rows(path, 2) == [[0.1, 1.5], [0.2, 2.5]]
    resumed = CsvAppender(path, ["omega", "amplitude"], resume=True)
    assert resumed.rows == [[0.1, 1.5], [0.2, 2.5]]
    resumed.append([0.3, 3.5])
    assert path.read_text().splitlines()[1:] == [
        "0.10000000000000001,1.5",
        "0.20000000000000001,2.5",
        "0.29999999999999999,3.5",
    ]


def test_resume_refuses_a_file_with_another_header(tmp_path):
    path = tmp_path / "sweep.csv"
    CsvAppender(path, ["omega", "amplitude"]).append([0.1, 1.0])
    with pytest.raises(ValueError, match="header"):
        CsvAppender(path, ["omega", "phase"], resume=True)
    assert complete_rows(path, 2) == [[0.1, 1.0]]  # nothing lost


def test_strings_are_quoted_only_when_needed(tmp_path):
    path = tmp_path / "study.csv"
    CsvAppender(path, ["key", "label"]).append(["b1_ck0.25", "a,b"])
    assert path.read_text().splitlines()[1] == 'b1_ck0.25,"a,b"'


def test_metadata_records_the_resolved_versions_and_the_numerical_machine(tmp_path):
    import importlib.metadata
    import json
    import subprocess
    import sys

    import numpy
    import scipy

    from harness.results import write_metadata

    meta = json.loads(write_metadata(tmp_path / "meta.json").read_text())
    assert meta["versions"]["numpy"] == numpy.__version__ and meta["versions"]["scipy"] == scipy.__version__
    assert meta["versions"]["ravigneaux-fmu"] == importlib.metadata.version("ravigneaux-fmu")
    # the OpenBLAS kernel family as OpenBLAS itself reports it, in a process told which to use
    probe = "import json; from harness.numerics import numerics; print(json.dumps(numerics()['openblas']))"
    forced = subprocess.run(
        [sys.executable, "-c", probe],
        env={**__import__("os").environ, "OPENBLAS_CORETYPE": "Haswell"},
        capture_output=True,
        text=True,
        check=True,
    )
    assert set(json.loads(forced.stdout).values()) == {"Haswell"}
    assert meta["numerics"]["openblas"] and "cpu" in meta["numerics"]
