"""What the figures run plans, without running it: the paper's designs with their refined
windows, and the command giving the library its defaults or the options it is told."""

from __future__ import annotations

import numpy as np

from harness.paper.designs import PaperDesign, figure_designs
from harness.paper.figures import FigureOptions


def test_the_figures_need_the_papers_seven_designs_with_refined_windows():
    points = figure_designs(("fig4", "fig5", "fig6", "fig7", "fig8"))
    keys = {(p.b, p.ck, p.ea) for p in points}
    assert points[0] == PaperDesign(2.0, 0.25, 2.0)
    assert keys == {(2.0, 0.25, 2.0), (1.0, 0.25, 2.0), (4.0, 0.25, 2.0), (2.0, 0.0, 2.0), (2.0, 0.5, 2.0),
                    (2.0, 0.25, 0.2), (2.0, 0.25, 1.0)}  # fmt: skip
    # the base carries both figures' ranges (0.52-0.535 in Fig. 5, 0.53-0.535 in Fig. 6, 0.92-0.985)
    assert PaperDesign(2.0, 0.25, 2.0).refine_windows(0.05) == ((0.47, 0.585), (0.87, 1.035))
    assert PaperDesign(2.0, 0.25, 1.0).refine_windows(0.05) == ()
    opt = FigureOptions()
    grid = opt.sweep_options(PaperDesign(1.0, 0.25, 2.0)).grid()
    inside = grid[(grid >= 0.51) & (grid <= 0.73)]
    assert np.allclose(np.diff(inside), 0.005) and np.diff(grid).max() <= 0.05 + 1e-12


def test_the_figures_command_runs_the_librarys_defaults_unless_told_otherwise():
    from harness.cli import build_parser
    from harness.cli.jobs import figures_options_from

    parser = build_parser()
    assert figures_options_from(parser.parse_args(["figures"])) == FigureOptions()
    argv = ["figures", "--omega-step", "0.1", "--fine-step", "0.01", "--hbm-points", "7", "--df-points", "9"]
    argv += [
        "--omega-min",
        "0.2",
        "--omega-max",
        "1.5",
        "--hbm-harmonics",
        "3",
        "--figure",
        "fig5",
        "--no-fit",
    ]
    given = dict(omega_min=0.2, omega_max=1.5, step=0.1, fine_step=0.01, hbm_harmonics=3, hbm_points=7)
    want = FigureOptions(**given, df_points=9, figures=("fig5",), fit=False)
    assert figures_options_from(parser.parse_args(argv)) == want
