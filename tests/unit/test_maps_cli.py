"""``python -m harness map``: bad input is refused before any work, every problem named with its
value; the plan is printed first."""

from __future__ import annotations

from harness.cli import main


def test_every_bad_map_option_is_reported_at_once(capsys, tmp_path):
    code = main(
        [
            "map",
            "--vary",
            "no_such_field",
            "1",
            "0",
            "--omega",
            "2",
            "1",
            "--harmonics",
            "0",
            "--seeds",
            "0",
            "--verify",
            "1",
            "--out",
            str(tmp_path / "m"),
        ]
    )
    err = capsys.readouterr().err
    assert code == 2
    for expected in (
        "'no_such_field'",
        "[1.0, 0.0]",
        "[2.0, 1.0]",
        "--harmonics = 0",
        "--seeds = 0",
        "--verify = 1",
    ):
        assert expected in err, (expected, err)


def test_a_non_scalar_field_and_an_invalid_end_value_are_refused(capsys, tmp_path):
    assert main(["map", "--vary", "excitation", "0", "1", "--out", str(tmp_path / "a")]) == 2
    assert "not a scalar real field" in capsys.readouterr().err
    assert main(["map", "--vary", "stiffness_ratio", "0.5", "1.5", "--out", str(tmp_path / "b")]) == 2
    err = capsys.readouterr().err
    assert "--vary stiffness_ratio = 1.5" in err and "C_k >= 1" in err, err
    assert main(["map", "--vary", "te_amplitude", "x", "1e-6", "--out", str(tmp_path / "c")]) == 2
    assert "LOW = 'x': not a number" in capsys.readouterr().err


def test_the_map_s_vertical_axis_is_labelled_in_the_field_s_unit():
    from harness.maps.run import axis_units

    length = 50e-6
    # lengths in b_d (scaled by it), dimensionless fields '-', others in their SI unit
    assert axis_units("te_amplitude", length) == (length, "b_d")
    assert axis_units("backlash", length) == (length, "b_d")
    assert axis_units("stiffness_ratio", length) == (1.0, "-")
    assert axis_units("damping_ratio", length) == (1.0, "-")
    assert axis_units("input_torque", length) == (1.0, "N.m")
