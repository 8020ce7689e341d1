"""``python -m harness drivetrain``: build the drivetrain SSP, run the run-up in a master and write
the order analysis (Campbell PNG, CSV, JSON). Imports are lazy so the CLI stays light."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path
from typing import Any

import numpy as np

from harness.drivetrain.system import MASTERS


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--master", choices=MASTERS, default="libcosim", help="the co-simulation master that runs the system"
    )
    parser.add_argument("--out", type=Path, default=Path("results/drivetrain"), help="output folder")
    parser.add_argument(
        "--build-dir", type=Path, default=None, help="FMU/SSP folder (default build/drivetrain)"
    )
    parser.add_argument("--stop-time", type=float, default=None, help="override the run-up's stop time, s")


def analyse(records: dict[str, np.ndarray], setup: Any, out: Path) -> dict[str, Any]:
    """Campbell diagram of the s1-a1 mesh force and the output shaft torque, order tracks at the
    mesh orders and the engine order, and the mesh-frequency check; all written to ``out``."""
    from harness import drivetrain as dt
    from harness.drivetrain.order_analysis import order_track, plot_campbell, waterfall
    from harness.results import write_csv, write_metadata

    kin = dt.kinematics(setup)
    t, speed = records["time"], records["engine.w"]
    block, hop = 0.04, 0.02  # s: 25 Hz resolution; the speed moves ~1 % of its range per block
    signals = {
        "s1a[1] mesh force, N": "gear.s1a[1].force",
        "output shaft torque, N m": "gear.output_flange.shaft_torque",
    }
    wfs = {label: waterfall(t, records[key], speed, block, hop) for label, key in signals.items()}
    orders = {"mesh": kin.mesh_order, "2 x mesh": 2 * kin.mesh_order, "engine firing": setup.ripple_order}
    wn = dt.natural_frequencies(setup)
    nyquist = 0.5 / setup.step
    png = plot_campbell(out / "campbell.png", list(wfs.items()), orders, wn, min(0.8 * nyquist, 8000.0))
    tracks: dict[str, np.ndarray] = {"speed_rad_s": next(iter(wfs.values())).speeds}
    peaks: dict[str, Any] = {}
    for (_label, wf), key in zip(wfs.items(), signals.values()):
        for name, k in orders.items():
            track = order_track(wf, k)
            tracks[f"{key} order {k:.6g}"] = track
            peaks[f"{key} {name}"] = float(np.abs(wf.speeds[int(np.argmax(track))]))
    write_csv(out / "order_tracks.csv", tracks)
    keep = [n for n in records if "delta" not in n]
    write_csv(out / "run_up.csv", {n: records[n] for n in keep})
    crossings = dt.resonance_crossing_speeds(wn[wn < 2 * np.pi * nyquist], list(orders.values()))
    check = dt.mesh_frequency_check(records, kin.z_s1)
    summary = {
        "setup": dataclasses.asdict(setup),
        "power_flow": "ring fixed, s1 in, s2 out",
        "ratio_s2_over_s1": kin.ratio,
        "mesh_order": kin.mesh_order,
        "orders": orders,
        "natural_frequencies_rad_s": wn.tolist(),
        "crossing_speeds_rad_s": crossings,
        "peak_speeds_rad_s": peaks,
        "mesh_frequency_check": check,
        "energy_balance": dataclasses.asdict(dt.energy_balance(records, setup)),
        "files": {"campbell": png.name, "order_tracks": "order_tracks.csv", "run_up": "run_up.csv"},
    }
    write_metadata(out / "run_up.json", dt.gear_design(setup), **summary)
    return summary


def run(args: argparse.Namespace) -> int:
    import json
    import tempfile
    import time

    from harness import drivetrain as dt
    from harness.drivetrain.fmus import build

    setup = dt.RUN_UP if args.stop_time is None else dataclasses.replace(dt.RUN_UP, stop_time=args.stop_time)
    paths = build(args.build_dir, setup)
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="drivetrain_ssp_") as extract_to:
        records = dt.run(args.master, paths["ssp"], setup, extract_to)
    print(f"{args.master}: {setup.steps} steps in {time.perf_counter() - start:.1f} s")
    summary = analyse(records, setup, args.out)
    print(
        json.dumps(
            {k: summary[k] for k in ("mesh_frequency_check", "energy_balance", "peak_speeds_rad_s")},
            indent=2,
            default=float,
        )
    )
    print(f"wrote {args.out}/campbell.png, order_tracks.csv, run_up.csv, run_up.json")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
