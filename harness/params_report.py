"""The params command's report: the resolved design, its derived quantities and, on request, a
scan of Omega for parametric instability of the in-contact system (``gearset.parametric``)."""

from __future__ import annotations

from typing import Any


def tongue_scan(design, omega_min: float, omega_max: float, step: float) -> dict[str, Any]:
    """The in-contact instability spans over omega_min..omega_max in steps of ``step``
    (dimensionless); every bad value listed in one ParameterError."""
    import numpy as np

    from gearset.errors import ParameterError
    from gearset.parametric import tongues
    from harness.sweeps.options import MAX_POINTS

    problems = []
    if not omega_min > 0:
        problems.append(f"--tongues MIN = {omega_min!r}: must be > 0")
    if not omega_max > omega_min:
        problems.append(f"--tongues MAX = {omega_max!r}: must be above MIN = {omega_min!r}")
    if not step > 0:
        problems.append(f"--tongues STEP = {step!r}: must be > 0")
    elif omega_max > omega_min and (omega_max - omega_min) / step > MAX_POINTS:
        problems.append(f"--tongues: {(omega_max - omega_min) / step:.0f} frequencies (at most {MAX_POINTS})")
    if problems:
        raise ParameterError(problems, "--tongues")
    omegas = omega_min + step * np.arange(round((omega_max - omega_min) / step) + 1)
    spans = tongues(design.network(), omegas)
    return {"omega_min": omega_min, "omega_max": omega_max, "step": step, "spans": spans}


def params_report(design, tongues: tuple[float, float, float] | None = None) -> dict[str, Any]:
    """``gearset.report.describe`` of the design, with the tongue scan when asked for."""
    from gearset.report import describe

    report = describe(design)
    if tongues:
        report["tongues"] = tongue_scan(design, *tongues)
    return report


def format_report(report: dict[str, Any]) -> str:
    """The report as the params command prints it."""
    lines = [f"{key:>20s} = {value}" for key, value in report["parameters"].items()]
    d = report["derived"]
    lines.append(f"{'w_d':>20s} = {d['w_d_rad_per_s']:.6g} rad/s, b_d = {d['b_d_m']:.3g} m")
    freqs = ", ".join(
        f"{w:.4f}{'*' if ip else ''}"
        for w, ip in zip(d["natural_frequencies_dimensionless"], d["in_phase_excited"])
    )
    lines.append(f"{'Omega_n':>20s} = {freqs}   (* driven by in-phase excitation)")
    t = report.get("tongues")
    if t:
        lines.append(
            f"in-contact parametric instability over Omega {t['omega_min']:g}-{t['omega_max']:g} "
            f"(step {t['step']:g}; every mesh in contact: a motion large against the gap "
            "grows there):"
        )
        for span in t["spans"] or [None]:
            lines.append(
                "  none"
                if span is None
                else f"  {span['omega_first']:.4g}-{span['omega_last']:.4g}: |mu| up to "
                f"{span['largest_multiplier']:.4g} per mesh period"
            )
    return "\n".join(lines)


__all__ = ["format_report", "params_report", "tongue_scan"]
