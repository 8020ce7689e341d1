"""Build build/RavigneauxGearset.fmu: a thin script over gearset_fmu.build (``--help`` for options)."""

from gearset_fmu.build import main

if __name__ == "__main__":
    raise SystemExit(main())
