"""What the figures run plans, without running it: the paper's designs with their refined
windows, and the command's help stating the library's defaults."""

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


def test_the_figures_help_states_the_librarys_defaults():
    import re

    from harness.cli import build_parser

    sub = next(a for a in build_parser()._subparsers._group_actions if a.dest == "command" or a.choices)
    helps = {a.dest: a.help for a in sub.choices["figures"]._actions}
    opt = FigureOptions()
    fields = {
        "omega_min": opt.omega_min,
        "omega_max": opt.omega_max,
        "omega_step": opt.step,
        "fine_step": opt.fine_step,
        "hbm_harmonics": opt.hbm_harmonics,
        "hbm_points": opt.hbm_points,
        "df_points": opt.df_points,
    }
    for dest, value in fields.items():
        stated = re.search(r"\(default ([0-9.]+)\)", helps[dest])
        assert stated and float(stated.group(1)) == value, (dest, helps[dest], value)
