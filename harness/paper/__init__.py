"""The paper's figures and claims on the reconstructed reference set.

Module map (one job each):
    claims           the paper's statements, each a function of one method's answers
    answers          the three answers behind one interface: branches (describing function,
                     converged HBM) and the FMU's sweeps
    methods          each method's answer for one design, and its JSON file
    designs          the designs of Figs. 4-8, the Fig. 8 cases and where the FMU sweeps are refined
    open_parameters  what the paper leaves open (damping, gap, phasing, load) and the fit helpers
    tasks            the work a Dask worker runs for the figures
    claims_table     claims.json / claims.md: verdicts and the cause of every "no"
    plots            the figures as the paper draws them
    figure_options   what a figures run is asked to do, and the plan it states
    fit              the fit of the open parameters to the paper's double-valued ranges
    figures          the figures command: the pipeline's results, the fit, claims and files
    demo             the Fig. 8 time histories with the in-process model
"""
