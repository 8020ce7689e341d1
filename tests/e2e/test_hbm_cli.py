"""``python -m harness hbm``: files written per point, metadata, modes, option errors."""

from __future__ import annotations

import json

import numpy as np

from harness.cli import main
from harness.results import read_csv


def test_continuation_writes_csv_and_metadata(tmp_path, capsys):
    out = tmp_path / "cont"
    argv = [
        *(
            "hbm --preset spur_pair --b 1 --ea 0.1 --harmonics 5 --omega-min 0.6 --omega-max 0.95 --out"
        ).split(),
        str(out),
    ]
    assert main(argv) == 0
    cols = read_csv(out / "hbm.csv")
    meta = json.loads((out / "hbm.json").read_text())
    assert meta["status"] == "reached_end"
    assert meta["points"] == len(cols["omega"]) == meta["converged"]
    folds = [b["omega"] for b in meta["bifurcations"] if b["kind"] == "fold"]
    assert len(folds) == 2 and 0.69 < folds[0] < 0.83 and 0.69 < folds[1] < 0.83
    assert set(np.unique(cols["stable"])) == {0.0, 1.0}
    assert set(np.unique(cols["g12.regime"])) == {0.0, 1.0}  # no impact and single-sided
    assert np.all(cols["g12.amplitude"] > 0) and "g1.q.b5" in cols and "g12.delta.a5" in cols
    assert meta["harmonic_balance"]["samples"] == 160
    assert meta["parameters"]["parameters"]["backlash"] == 1.0 * 50e-6
    assert np.all(cols["period"] == 1.0)
    assert [b["status"] for b in meta["branches"]] == ["reached_end"]
    captured = capsys.readouterr()
    assert '"status": "reached_end"' in captured.out
    assert "budget" in captured.err and "points per branch" in captured.err  # the plan, said up front


def test_period_two_branch_from_a_simulated_state_of_the_paper_study(tmp_path):
    """At Omega = 1.6 the paper's base study moves with period 2: started there, the period-2
    branch goes to its own file, each row saying its period."""
    out = tmp_path / "p2"
    argv = [
        *(
            "hbm --start-omega 1.6 --start-period 2 --omega-min 1.55 --omega-max 1.65 "
            "--max-points 60 --doublings 0 --out"
        ).split(),
        str(out),
    ]
    assert main(argv) in (0, 1)
    cols = read_csv(out / "hbm_period2.csv")
    meta = json.loads((out / "hbm.json").read_text())
    assert not (out / "hbm.csv").exists()
    assert np.all(cols["period"] == 2.0) and len(cols["omega"]) >= 5
    assert meta["branches"][0]["period"] == 2 and "time integration" in meta["branches"][0]["origin"]
    assert 1.6 in cols["omega"]
    # a genuine period-2 solution: the half-order subharmonic of the deflection is not zero
    assert np.abs(cols["s2b[1].delta.a1"]).max() + np.abs(cols["s2b[1].delta.b1"]).max() > 1e-7


def test_sweep_mode_with_describing_functions(tmp_path):
    out = tmp_path / "sweep"
    argv = [
        *(
            "hbm --preset spur_pair --b 1 --ea 0.1 --method df --mode sweep --sweep-step 0.05 "
            "--omega-min 0.5 --omega-max 1.0 --out"
        ).split(),
        str(out),
    ]
    assert main(argv) == 0
    cols = read_csv(out / "hbm.csv")
    assert len(cols["omega"]) == 22  # 11 up + 11 down
    assert np.all(cols["converged"] == 1.0)
    assert np.allclose(cols["omega"][:11], np.linspace(0.5, 1.0, 11))
    assert list(cols["branch"][:11]) == [0.0] * 11 and list(cols["branch"][11:]) == [1.0] * 11


def test_invalid_options_exit_with_an_error(tmp_path, capsys):
    for bad in (
        ["--method", "fem"],
        ["--harmonics", "0"],
        ["--harmonics", "4", "--samples", "8"],
        ["--omega-min", "1.0", "--omega-max", "0.5"],
        ["--mode", "zigzag"],
        ["--start-period", "0"],
        ["--start-omega", "3.0"],
        ["--doublings", "-1"],
    ):
        assert main(["hbm", "--preset", "spur_pair", "--out", str(tmp_path), *bad]) == 2
        assert "error:" in capsys.readouterr().err
