"""What a figures run is asked to do (``FigureOptions``), the options from what a user gives,
and the plan a run states before it starts."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from harness.paper import methods
from harness.paper.claims import (
    PAPER_RESONANCES,
)
from harness.paper.designs import (
    FIG8_CASES,
    PaperDesign,
    figure_designs,
)
from harness.paper.open_parameters import BASE, XI_GRID, OpenParameters, scan_grid
from harness.sweeps.steady import SteadyOptions

MESH = methods.MESH
LINEAR_MESHES = ("s1a[1]", "s2b[1]", "rb[1]", "ab[1]")
ALL_FIGURES = ("fig4", "fig5", "fig6", "fig7", "fig8")


@dataclass(frozen=True)
class FigureOptions:
    """omega_min / omega_max: Omega range of every method. step: the FMU sweeps' step, refined
    to fine_step within fine_margin of the paper's ranges of each design. steady: settling of
    the FMU points (the main job's: 300 periods at most, 1e-4 b_d). hbm_harmonics / hbm_points:
    the converged HBM's H and points per branch from the range ends (half that per branch
    seeded from an FMU state, at most hbm_seeded_branches of those, and hbm_guess_branches from
    describing-function solutions across the paper's jumps). df_points: points per
    describing-function branch. figures: which of fig4..fig8. fig8_settle / fig8_keep /
    fig8_spp: Fig. 8 periods settled from rest, periods kept, samples per period. fit: scan and
    fit the open parameters. xi_grid: damping ratios scanned; fit_evaluations: golden-section
    evaluations of the refinement. fmu: the FMU packaging that runs the sweeps (sweeps.FMU_KINDS)."""

    omega_min: float = 0.05
    omega_max: float = 2.0
    step: float = 0.05
    fine_step: float = 0.005
    fine_margin: float = 0.05
    steady: SteadyOptions = field(default_factory=lambda: SteadyOptions(tolerance=1e-4, max_periods=300))
    hbm_harmonics: int = 8
    hbm_points: int = 100
    hbm_seeded_branches: int = 4
    hbm_guess_branches: int = 4
    df_points: int = 1000
    figures: tuple[str, ...] = ALL_FIGURES
    fig8_settle: int = 260
    fig8_keep: int = 40
    fig8_spp: int = 64
    fit: bool = True
    xi_grid: tuple[float, ...] = XI_GRID
    fit_evaluations: int = 6
    fmu: str = "python"

    def __post_init__(self) -> None:
        problems = []
        if not (
            math.isfinite(self.omega_min)
            and math.isfinite(self.omega_max)
            and 0 < self.omega_min < self.omega_max
        ):
            problems.append(
                f"Omega range [{self.omega_min}, {self.omega_max}]: need 0 < omega_min < omega_max"
            )
        for name in ("step", "fine_step"):
            if not getattr(self, name) > 0:
                problems.append(f"{name} = {getattr(self, name)}: must be positive")
        if self.fine_margin < 0:
            problems.append(f"fine_margin = {self.fine_margin}: must be >= 0")
        for name in ("hbm_seeded_branches", "hbm_guess_branches"):
            if getattr(self, name) < 0:
                problems.append(f"{name} = {getattr(self, name)}: must be >= 0")
        for name in ("hbm_harmonics", "hbm_points", "df_points", "fig8_settle", "fig8_keep", "fig8_spp"):
            if getattr(self, name) < 1:
                problems.append(f"{name} = {getattr(self, name)}: must be >= 1")
        unknown = [f for f in self.figures if f not in ALL_FIGURES]
        if unknown or not self.figures:
            problems.append(f"figures {unknown or '(none)'}: choose from {', '.join(ALL_FIGURES)}")
        if self.fit and (not self.xi_grid or min(self.xi_grid) <= 0 or self.fit_evaluations < 2):
            problems.append("the fit needs positive damping ratios in xi_grid and fit_evaluations >= 2")
        if problems:
            from gearset.errors import ParameterError

            raise ParameterError(problems, "figures options")

    def sweep_options(self, point: PaperDesign, state_size: int = 0):
        from harness.sweeps.sweep import SweepOptions

        return SweepOptions(
            omega_min=self.omega_min,
            omega_max=self.omega_max,
            step=self.step,
            meshes=(MESH,),
            steady=self.steady,
            state_size=state_size,
            source="cycles",
            refine=point.refine_windows(self.fine_margin),
            refine_step=self.fine_step,
            fmu=self.fmu,
        )

    def linear_options(self):
        """Independent FMU points at the paper's two linear resonances, every planet-1 mesh."""
        from harness.sweeps.sweep import SweepOptions

        lo, hi = PAPER_RESONANCES
        return SweepOptions(
            omega_min=lo,
            omega_max=hi,
            step=hi - lo,
            mode="independent",
            meshes=LINEAR_MESHES,
            steady=self.steady,
            fmu=self.fmu,
        )

    def reference_spec(self):
        from harness.comparison.hbm_reference import ReferenceSpec

        return ReferenceSpec(
            harmonics=self.hbm_harmonics,
            max_points=self.hbm_points,
            seeded_points=max(1, self.hbm_points // 2),
            max_seeded_branches=self.hbm_seeded_branches,
            max_guess_branches=self.hbm_guess_branches,
            mesh=MESH,
        )

    def readings(self) -> list[OpenParameters]:
        """Every reading of the open parameters the describing function is run under."""
        if not self.fit:
            return [BASE]
        grid = scan_grid(self.xi_grid)
        return grid if BASE in grid else [BASE, *grid]


def figure_options(
    given: dict[str, Any], figures: tuple[str, ...] | None = None, fit: bool = True, fmu: str = "python"
) -> FigureOptions:
    """The options of a run from what a user gives (``given``: FigureOptions fields, None for
    the default; ``figures``: None for all); more than ``MAX_POINTS`` per sweep direction refused."""
    from gearset.errors import ParameterError
    from harness.sweeps.options import MAX_POINTS

    options = FigureOptions(
        **{k: v for k, v in given.items() if v is not None},
        figures=tuple(figures or FigureOptions.figures),
        fit=fit,
        fmu=fmu,
    )
    most = max(len(options.sweep_options(p).grid()) for p in figure_designs(options.figures))
    if most > MAX_POINTS:
        raise ParameterError(
            [f"--omega-step / --fine-step plan {most} points per sweep direction (more than {MAX_POINTS})"],
            "figures options",
        )
    return options


def linear_design():
    """Fig. 4's linear set: no backlash, constant stiffness, the base TE (dimensionless 2)."""
    return PaperDesign(0.0, 0.0, 2.0).design()


def plan(options: FigureOptions) -> str:
    """What a run covers, said before it starts."""
    points = figure_designs(options.figures)
    n_fmu = sum(2 * len(options.sweep_options(p).grid()) for p in points)
    n_df = len(points) * len(options.readings())
    fit = (
        f"; the fit: damping ratio {', '.join(f'{x:g}' for x in options.xi_grid)} x gap (+-b/2, +-b) x "
        f"phasing, the other load case, then {options.fit_evaluations} golden-section steps"
        if options.fit
        else ""
    )
    return (
        f"figures: {', '.join(options.figures)} on the paper's base study: {len(points)} designs; FMU "
        f"sweeps up and down over Omega {options.omega_min:g}..{options.omega_max:g} (step "
        f"{options.step:g}, {options.fine_step:g} within {options.fine_margin:g} of the paper's ranges; "
        f"{n_fmu} points, at most {options.steady.max_periods} periods each), {len(FIG8_CASES)} Fig. 8 "
        f"time histories, {n_df} describing-function curves (at most {options.df_points} points per "
        f"branch), the HBM per design (H = {options.hbm_harmonics}, at most {options.hbm_points} points "
        f"per branch, started from the range ends, from up to {options.hbm_seeded_branches} steady FMU "
        f"points and up to {options.hbm_guess_branches} describing-function solutions){fit}; then "
        "claims.json"
    )


__all__ = ["ALL_FIGURES", "LINEAR_MESHES", "MESH", "FigureOptions", "figure_options", "linear_design", "plan"]
