"""CLI of the sweep commands: --help everywhere, one clear message and exit code 2 on bad input."""

from __future__ import annotations

import pytest

from harness.cli import main

COMMANDS = ["build", "sweep", "compare", "hbm", "params", "bench", "demo", "figures", "study", "drivetrain"]


@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_has_help(command, capsys):
    with pytest.raises(SystemExit) as exc:
        main([command, "--help"])
    assert exc.value.code == 0
    assert "usage" in capsys.readouterr().out


@pytest.mark.parametrize(
    "args, message",
    [
        (["--set", "no_such=1"], "no such parameter"),
        (["--b", "-1"], "backlash"),
        (["--ck", "1.5"], "stiffness_ratio"),
        (["--omega-min", "1.5", "--omega-max", "0.5"], "inverted range"),
        (["--omega-step", "0"], "step"),
        (["--mesh", "s9z[1]"], "meshes"),
        (["--preset", "spur_pair"], "Ravigneaux set only"),
    ],
)
def test_bad_input_is_one_message_and_exit_2(args, message, capsys, tmp_path):
    assert main(["sweep", "--serial", "--out", str(tmp_path), *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and message in err
    assert "Traceback" not in err


@pytest.mark.parametrize(
    "args, message",
    [
        (["--study", "nope"], "--study nope"),
        (["--omega-step", "0"], "step must be positive"),
        (["--hbm-points", "0"], "--hbm-points 0"),
    ],
)
def test_compare_bad_input_is_one_message_and_exit_2(args, message, capsys, tmp_path):
    assert main(["compare", "--serial", "--out", str(tmp_path), *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error:") and message in err and "Traceback" not in err
