"""CLI of the sweep commands: --help everywhere, one clear message and exit code 2 on bad input."""

from __future__ import annotations

import pytest

from harness.cli import main


def test_every_command_says_what_it_does_and_documents_every_option(capsys):
    import argparse

    from harness.cli import build_parser

    commands = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    described = {c.dest.split(" ")[0]: c.help for c in commands._choices_actions}  # "grid (study)"
    seen = set()
    for name, parser in commands.choices.items():
        if id(parser) in seen:  # an alias of a command already checked
            continue
        seen.add(id(parser))
        assert described.get(name), f"{name}: no help line in the command list"
        undocumented = [a.dest for a in parser._actions if not a.help and a.dest != "help"]
        assert not undocumented, (name, undocumented)


@pytest.mark.parametrize(
    "command, args, message",
    [
        ("sweep", "--set no_such=1", "no such parameter"),
        ("sweep", "--b -1", "backlash"),
        ("sweep", "--ck 1.5", "stiffness_ratio"),
        ("sweep", "--omega-min 1.5 --omega-max 0.5", "inverted range"),
        ("sweep", "--omega-step 0", "step"),
        ("sweep", "--mesh s9z[1]", "meshes"),
        ("sweep", "--preset spur_pair", "Ravigneaux set only"),
        ("compare", "--study nope", "--study nope"),
        ("compare", "--omega-step 0", "step = 0.0: must be positive"),
        ("compare", "--hbm-points 0", "max_points = 0"),
        ("grid", "--b -1", "backlash"),
        ("grid", "--grid damping_ratio", "KEY=V1"),
        ("grid", "--grid nope=1,2", "no such"),
    ],
)
def test_bad_input_is_one_message_and_exit_2(command, args, message, capsys, tmp_path):
    assert main([command, "--serial", "--out", str(tmp_path), *args.split()]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and message in err
    assert "Traceback" not in err
