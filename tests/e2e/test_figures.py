"""The figures module through the real FMU, on small cases: a Fig. 8 time history with its
labels, PNGs and CSV; Fig. 4 (linear analytic curve, FMU sweeps, HBM) on a narrow Omega range."""

from __future__ import annotations

import json

import numpy as np

from gearset.presets import preset
from harness.results import read_csv
from harness.studies.figures import FigureOptions, fig8_case, run_figures, save_fig8, study_points
from harness.sweeps.sweep import fmu_model


def test_study_points_are_the_papers_families_around_each_base():
    from harness.comparison.studies import study

    points = study_points(study("paper"), ("fig4", "fig5", "fig6", "fig7"))
    # the paper's Figs. 5-7: b = 1, 2, 4; C_k = 0, 0.25, 0.5; e_a = 0.2, 1, 2 around (2, 0.25, 2)
    expected = {
        (2.0, 0.25, 2.0),
        (1.0, 0.25, 2.0),
        (4.0, 0.25, 2.0),
        (2.0, 0.0, 2.0),
        (2.0, 0.5, 2.0),
        (2.0, 0.25, 0.2),
        (2.0, 0.25, 1.0),
    }
    assert points[0] == (2.0, 0.25, 2.0) and set(points) == expected
    show = set(study_points(study("showcase"), ("fig7",)))
    assert show == {(2.0, 0.05, 0.006), (2.0, 0.05, 0.03), (2.0, 0.05, 0.06)}


def test_fig8_one_case_writes_data_figures_and_labels(tmp_path):
    from gearset.presets import with_dimensionless

    options = FigureOptions(settle_periods=20, history_periods=40, samples_per_period=32)
    model = fmu_model(with_dimensionless(preset("ravigneaux_reference"), backlash=2.0))
    case = fig8_case(model, 2.0, 1.5, options)
    assert len(case["delta"]) == 40 * 32
    # the regime and label against the raw history: extremes of the last five periods against
    # +-b/2 = +-1, and the once-per-period samples of the last 20 periods
    last = np.asarray(case["delta"][-5 * 32 :])
    hand_regime = (
        "no_impact"
        if last.min() > 1.0
        else ("double_sided_impact" if last.min() < -1.0 and last.max() > 1.0 else "single_sided_impact")
    )
    assert case["regime"] == hand_regime
    samples = np.asarray(case["delta"][-20 * 32 :: 32])
    repeats = [n for n in range(1, 9) if np.ptp(samples[n:] - samples[:-n]) < 1e-3 * np.ptp(case["delta"])]
    if case["label"].startswith("period-"):
        assert int(case["label"].split("-")[1]) == repeats[0]
    else:
        assert case["label"] in ("aperiodic", "not_settled") and not repeats
    (summary,) = save_fig8(tmp_path, [case])
    assert summary["regime"] == case["regime"] and summary["label"] == case["label"]
    data = read_csv(tmp_path / summary["csv"])
    assert set(data) == {"time", "delta_bar", "delta_bar_rate"}
    assert np.allclose(data["delta_bar"], case["delta"])
    assert (tmp_path / "fig8_time.png").stat().st_size > 0 and (
        tmp_path / "fig8_phase.png"
    ).stat().st_size > 0


def test_fig4_narrow_range_overlays_linear_sweeps_and_hbm(tmp_path):
    options = FigureOptions(
        omega_min=1.2, omega_max=1.3, step=0.05, hbm_points=60, figures=("fig4",), studies=("paper",)
    )
    result = run_figures(options, tmp_path)
    assert set(result["figures"]["paper"]) == {"fig4"}
    assert result["claims"] == []  # the claims need Figs. 5-8
    assert (tmp_path / "figures.json").exists()
    tmp_path = tmp_path / "paper"
    for name in (
        "fig4.png",
        "fig4_sweeps.csv",
        "fig4_hbm.csv",
        "fig4_linear.csv",
        "fig4.json",
    ):
        assert (tmp_path / name).exists(), name
    sweeps = read_csv(tmp_path / "fig4_sweeps.csv")
    assert len(sweeps["omega"]) == 6  # 3 Omega values, up and down
    linear = read_csv(tmp_path / "fig4_linear.csv")
    assert np.all(linear["amplitude"] > 0)
    summary = json.loads((tmp_path / "fig4.json").read_text())
    assert len(summary["curves"]) == 1 and summary["curves"][0]["hbm"]["harmonics"] == 5
    assert read_csv(tmp_path / "fig4_hbm.csv")["omega"].size > 0
