"""FMU sweeps against the harmonic-balance reference.

Module map (one job each):
    types          the typed records: sweep points, HBM branches, projections, the reference
    studies        the study definitions: the paper's base study and our showcase
    pipeline       a study's cases: sweeps, the seeded reference and the metrics, resumable
    sweep_points   a study's sweep files as typed points and seeds
    hbm_reference  the HBM reference of a study, seeded by the FMU's steady states
    metrics        amplitude errors, jumps matched to folds, coexisting attractors
    plots          the overlay, the bifurcation diagram
    job            the compare command: the pipeline over the studies, then tables, figures, summary
"""
