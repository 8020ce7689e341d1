"""Harmonic-balance reference solver: the paper's describing-function method and a
multi-harmonic AFT solver (period-1 and period-n), with Newton, pseudo-arclength continuation,
Floquet stability from the monodromy matrix and branch switching at period doublings.

Module map (one job each):
    fourier       harmonic layout, synthesis/analysis matrices, derivative operator
    options       validated option dataclasses
    describing    the paper's describing functions N^m, N^a (eqs. 10b-f) and their slopes
    gear_problem  the gear-network residual R(x, Omega) with analytic Jacobians (AFT or DF)
    newton        Newton / inverse-Broyden corrector
    continuation  pseudo-arclength continuation and natural-parameter sweeps (mechanics-free)
    stability     Floquet multipliers and bifurcation detection (mechanics-free)
    branching     period-doubling branch switching, starts from simulated steady states
    output        per-point records, CSV/JSON writers
    solve         the frequency-response driver used by the CLI
    cli           ``python -m harness hbm``
"""
