"""The figures pipeline through the real FMU, the describing function and the HBM, on a small
case: every claim gets three answers and a cause, the fit and the figures are written, and a
resumed run redoes nothing and gives the same claims."""

from __future__ import annotations

import json

import numpy as np

from harness.paper.claims import CLAIMS, claim
from harness.paper.designs import PaperDesign
from harness.paper.figures import FigureOptions, run_figures
from harness.paper.tasks import fig8_task
from harness.results import read_csv
from harness.sweeps.steady import SteadyOptions
from harness.sweeps.sweep import fmu_model


def test_fig8_case_writes_its_history_and_reads_the_regime_from_it(tmp_path):
    point = PaperDesign(2.0, 0.25, 2.0)
    model = fmu_model(point.design())
    steady = SteadyOptions(tolerance=1e-4, max_periods=300)
    summary = fig8_task(model, 2.0, 1.5, 20, 40, 32, steady, str(tmp_path))
    data = read_csv(tmp_path / summary["csv"])
    assert len(data["delta_bar"]) == 40 * 32
    last = data["delta_bar"][-5 * 32 :]
    assert (summary["min"], summary["max"]) == (last.min(), last.max())
    hand = (
        "no_impact"
        if last.min() > 1.0
        else ("double_sided_impact" if last.min() < -1.0 and last.max() > 1.0 else "single_sided_impact")
    )
    assert summary["regime"] == hand
    assert json.loads((tmp_path / "fig8_b2_Omega1.5.json").read_text()) == summary


def test_small_figures_run_judges_every_claim_and_resumes_to_the_same_answers(tmp_path):
    options = FigureOptions(
        omega_min=0.5,
        omega_max=0.7,
        step=0.1,
        fine_step=0.05,
        fine_margin=0.0,
        steady=SteadyOptions(tolerance=1e-4, max_periods=40),
        hbm_harmonics=2,
        hbm_points=10,
        df_points=60,
        figures=("fig5",),
        xi_grid=(0.05,),
        fit_evaluations=2,
    )
    first = run_figures(options, tmp_path)
    rows = json.loads((tmp_path / "claims.json").read_text())
    assert [r["key"] for r in rows] == [c.key for c in CLAIMS]
    for r in rows:
        for m in ("describing_function", "hbm", "fmu"):
            if m not in claim(r["key"]).methods:
                assert r[m] is None, (r["key"], m)  # the row's reference, not a column
                continue
            want = {"value", "holds", "verdict"} | ({"missing"} if r[m]["holds"] is None else set())
            assert set(r[m]) == want, (r["key"], m)
            assert r[m]["holds"] is not None or r[m]["missing"], (r["key"], m)
        assert r["cause"] is None or r["cause"]["kind"]
    fit = json.loads((tmp_path / "fit.json").read_text())
    assert len(fit["grid"]) == 5 and fit["best_label"]  # 1 xi x 2 gaps x 2 phasings + the other load
    for name in (
        "fig5.png",
        "fig5_describing_function.csv",
        "fig5_hbm.csv",
        "fig5_fmu.csv",
        "open_parameters.png",
    ):
        assert (tmp_path / name).stat().st_size > 0, name
    fmu = read_csv(tmp_path / "fig5_fmu.csv")
    assert set(np.unique(fmu["b"])) == {1.0, 2.0, 4.0}
    before = {p: p.stat().st_mtime_ns for p in tmp_path.rglob("*.json") if p.parent != tmp_path}
    again = run_figures(options, tmp_path, resume=True)
    after = {p: p.stat().st_mtime_ns for p in before}
    assert after == before  # nothing recomputed
    assert json.dumps(again["claims"]) == json.dumps(first["claims"])
