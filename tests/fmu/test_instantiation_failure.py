"""An FMU that cannot be instantiated is one SimulationError naming the folder and what the FMU
logged (the CLI prints it as one error line; a Dask task re-raises it on the client)."""

import subprocess
import sys
import textwrap

SCRIPT = textwrap.dedent(
    """
    import sys
    from pathlib import Path
    from gearset.errors import SimulationError
    from harness.fmi.fmu_runner import ExtractedFmu

    fmu = ExtractedFmu(sys.argv[1])
    (Path(fmu.unzip_dir) / "resources" / "gearset_fmu" / "slave" / "bootstrap.py").unlink()
    try:
        fmu.instance()
    except SimulationError as exc:
        print("SimulationError:", exc)
    finally:
        fmu.cleanup()
    """
)


def test_a_broken_unpacked_fmu_is_one_error_naming_the_folder_and_the_cause(built_fmu):
    # a separate process: the host must survive the failed instantiation, and so must this one
    done = subprocess.run([sys.executable, "-c", SCRIPT, str(built_fmu)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    line = done.stdout.strip()
    assert line.startswith("SimulationError: the FMU unpacked in "), line
    assert "could not be instantiated" in line and "FileNotFoundError" in line, line
    assert "Traceback" not in done.stderr
