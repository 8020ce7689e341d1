"""An interrupted map resumes from the boundary files it wrote: the boundaries traced before are
read back, not traced again, and the finished map equals one run without interruption."""

from __future__ import annotations

import pytest

from gearset.errors import ParameterError
from gearset.presets import preset, with_dimensionless
from harness.cli_checks import interrupted_message
from harness.maps.boundaries import trace_options
from harness.maps.plan import MapPlan
from harness.maps.run import run_map
from harness.results import read_csv

B_D = 50e-6


def plan(**changes) -> MapPlan:
    base = dict(harmonics=3, seeds=1, trace=trace_options(max_points=30, step=0.02, max_step=0.1))
    base.update(changes)
    design = with_dimensionless(preset("spur_pair"), backlash=1.0)
    return MapPlan(design, "te_amplitude", 0.001 * B_D, 0.25 * B_D, 0.55, 1.45, kinds=("grazing",), **base)


class Stop(KeyboardInterrupt):
    pass


def stop_after_first_boundary(line: str) -> None:
    if line.startswith("boundary 1:"):
        raise Stop


def test_an_interrupted_map_resumes_from_its_boundary_files_and_only_for_its_plan(tmp_path):
    full = run_map(plan(), tmp_path / "full", report=lambda _: None)
    assert full["boundaries"]
    with pytest.raises(Stop):
        run_map(plan(), tmp_path / "cut", report=stop_after_first_boundary)
    assert not (tmp_path / "cut" / "map.json").exists()
    lines: list[str] = []
    resumed = run_map(plan(), tmp_path / "cut", report=lines.append, resume=True)
    assert "resumed 1 boundaries traced before" in lines
    assert not any(line.startswith("boundary 1:") for line in lines)  # not traced again
    for name in ("regions.csv", *(p.rsplit("/", 1)[-1] for p in full["boundaries"])):
        a, b = read_csv(tmp_path / "full" / name), read_csv(tmp_path / "cut" / name)
        assert a.keys() == b.keys() and all((a[k] == b[k]).all() for k in a), name
    assert len(resumed["boundaries"]) == len(full["boundaries"])
    # the record names its plan: resuming another plan there is refused
    with pytest.raises(ParameterError, match="another plan"):
        run_map(plan(harmonics=4), tmp_path / "cut", report=lambda _: None, resume=True)


def test_the_map_command_takes_resume_and_its_interruption_says_so(tmp_path):
    from harness.cli import build_parser

    args = build_parser().parse_args(["map", "--resume", "--out", str(tmp_path)])
    assert args.resume
    (tmp_path / "boundary_00_single_sided_onset.csv").write_text('"omega"\n1\n')
    assert "--resume" in interrupted_message(tmp_path, hasattr(args, "resume"))


def test_the_map_command_resumes_a_finished_map_to_the_same_files(tmp_path):
    from harness.cli import main

    command = [
        "map", "--preset", "spur_pair", "--set", f"backlash={B_D}", "--vary", "te_amplitude",
        f"{0.001 * B_D}", f"{0.25 * B_D}", "--omega", "0.55", "1.45", "--seeds", "1",
        "--max-points", "30", "--boundaries", "grazing", "--out", str(tmp_path),
    ]  # fmt: skip
    assert main(command) == 0
    first = {p.name: p.read_bytes() for p in tmp_path.glob("boundary_*.csv")}
    assert first
    assert main(command) == 2  # a folder with a map in it, and neither --resume nor --overwrite
    assert main([*command, "--resume"]) == 0
    assert {p.name: p.read_bytes() for p in tmp_path.glob("boundary_*.csv")} == first
