"""Rattle and stability maps: boundaries of the impact regimes, double-valued and period-2
regions in the plane of Omega and one scalar design field, by two-parameter continuation on
the multi-harmonic balance, with an optional check against an FMU grid.

    plan        MapPlan: what is computed, validation, the plan text
    seeds       one-parameter seed lines (starts of boundaries, region labels)
    boundaries  two-parameter continuation of one boundary, end statuses, cusps
    build       all boundaries of a map from its seed lines; period-doubling curves
    regions     the plane cut by the boundaries, pieces labelled from the seed lines
    files       CSV per boundary, region raster CSV, metadata
    plots       the map's PNG
    verify      the FMU grid (through the study machinery) and the agreement metric
    run         run_map: plan -> files and figure
"""
