"""The paper's figures and claims, and parameter-grid studies.

Module map (one job each):
    paper_claims   the paper's statements, each a function of one method's answers
    answers        the three answers behind one interface: branches (describing function,
                   converged HBM) and the FMU's sweeps
    methods        each method's answer for one design, and its JSON file
    paper_designs  the designs of Figs. 4-8 and where their FMU sweeps are refined
    paper_open     what the paper leaves open (damping, gap, phasing, load) and the fit helpers
    paper_tasks    the work a Dask worker runs for the figures
    claims_table   claims.json / claims.md: verdicts and the cause of every "no"
    paper_plots    the figures as the paper draws them
    figures        the figures command: phases, resume, files
    study          a grid of FMU sweeps into one table
    demo           the Fig. 8 time histories with the in-process model
"""
