"""FMU sweeps against the harmonic-balance reference.

Module map (one job each):
    types          the typed records: sweep points, HBM branches, projections, the reference
    studies        the reference studies: the paper's base study and our showcase
    hbm_reference  the HBM reference of a study, seeded by the FMU's steady states
    metrics        amplitude errors, jumps matched to folds, coexisting attractors
    plots          the overlay, the bifurcation diagram
    job            the compare command: sweeps, reference, metrics, figures and files
"""
