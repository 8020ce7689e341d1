"""The comparison's metrics on a case with known answers, and on cases built to make them fail.

Case: the spur pair as a backlash oscillator (b = 1, e_a = 0.1), swept up and down over Omega
0.60..0.90 in steps of 0.01 by the model's kernel, warm-started like a stepped FMU sweep. It has
one hysteresis: the HBM folds at 0.6976 and 0.8213, the sweep jumps up between 0.69 and 0.70
(down sweep) and down between 0.82 and 0.83 (up sweep)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import gearset
from gearset.presets import preset, with_dimensionless
from harness.comparison.hbm_reference import ReferenceSpec, Seed, run_reference
from harness.comparison.metrics import compare
from harness.comparison.types import APERIODIC, PERIODIC, SweepPoint
from harness.sweeps.steady import SteadyOptions, detect

GRID = np.round(np.arange(0.60, 0.9001, 0.01), 10)
SPEC = ReferenceSpec(harmonics=5, max_points=200, mesh="g12")


def design(te_amplitude: float = 0.1):
    return with_dimensionless(preset("spur_pair"), backlash=1.0, te_amplitude=te_amplitude)


def kernel_sweep(d) -> tuple[dict[str, list[SweepPoint]], list[Seed]]:
    """Stepped sweeps up then down with the model's kernel: each point runs whole periods from
    the last state until the steady-state detector settles (at most 400 periods)."""
    system = gearset.assemble(d.network())
    sim, sc = gearset.Simulator(system), gearset.scales(system.network)
    opt = SteadyOptions(max_periods=400)
    spp = opt.samples_per_period
    y = sim.static_state()
    sweeps, seeds = {}, []
    for direction, grid in (("up", GRID), ("down", GRID[::-1])):
        points = []
        for index, omega in enumerate(grid):
            w = sc.frequency_from_dimensionless(float(omega))
            per = 4 * spp
            dt = 2 * math.pi / w / per
            chunks, verdict = [], None
            for p in range(opt.max_periods):
                y[-1] = 0.0
                y, rec = sim.advance(y, 0.0, per, dt, w, record_every=4)
                chunks.append(sim.mesh_history(rec[1:], w)[0][:, 0] / sc.length)
                if p + 1 >= opt.min_periods and (p + 1) % opt.check_every == 0:
                    verdict = detect(np.concatenate(chunks[-opt.history_periods :])[:, None], opt)
                    if verdict.settled:
                        break
            y[-1] = 0.0
            x = np.concatenate(chunks)
            last = x[-spp * max(verdict.order, 1) :]
            status = PERIODIC if verdict.settled else verdict.label
            points.append(
                SweepPoint(
                    direction,
                    index,
                    float(omega),
                    status,
                    verdict.order,
                    0.5 * float(np.ptp(last)),
                    tuple(x[spp - 1 :: spp][-8:]),
                )
            )
            if verdict.settled:
                seeds.append(Seed(direction, index, float(omega), verdict.order, tuple(y)))
        sweeps[direction] = points
    return sweeps, seeds


@pytest.fixture(scope="module")
def case():
    sweeps, seeds = kernel_sweep(design())
    return sweeps, seeds, run_reference(design(), 0.6, 0.9, SPEC, tuple(seeds))


def test_the_true_reference_passes(case):
    sweeps, seeds, ref = case
    m = compare(sweeps, ref)
    assert m["points"]["steady"] == m["points"]["all"] == 2 * len(GRID)
    assert m["points"]["steady_with_hbm"] == m["points"]["steady"]
    assert m["amplitude_error"]["max_relative"] < 0.01, m["amplitude_error"]["max_relative"]
    jumps = m["jumps"]
    assert len(jumps) == 2, jumps
    assert m["unmatched_jumps"] == 0
    folds = sorted(j["matched_fold"] for j in jumps)
    assert 0.69 < folds[0] < 0.70 and 0.82 < folds[1] < 0.83, folds
    assert m["unmatched_branch_ends"] == []
    assert m["aperiodic_with_stable_hbm"]["count"] == 0


def test_seeded_branches_reproduce_the_state_they_started_from(case):
    sweeps, _, ref = case
    amplitude = {(p.direction, p.index): p.amplitude for pts in sweeps.values() for p in pts}
    assert ref.projections and all(p.converged for p in ref.projections)
    for p in ref.projections:
        assert abs(p.amplitude - amplitude[p.direction, p.index]) <= 0.01 * amplitude[p.direction, p.index]
        assert p.stable  # a state the sweep sat on is stable
        assert p.branch is not None


def test_a_missing_fold_leaves_a_jump_unmatched(case):
    sweeps, _, ref = case
    upper = max(f.omega for b in ref.branches for f in b.folds)
    branches = tuple(
        dataclasses.replace(b, bifurcations=tuple(f for f in b.bifurcations if f.omega != upper))
        for b in ref.branches
    )
    m = compare(sweeps, dataclasses.replace(ref, branches=branches))
    assert m["unmatched_jumps"] == 1
    lost = next(j for j in m["jumps"] if j["matched_fold"] is None)
    assert lost["direction"] == "up" and "no fold" in lost["reason"]


def test_a_shifted_reference_fails_amplitudes_and_folds(case):
    """The HBM of a pair with 20 % more TE (a branch shifted up, folds moved) against the sweeps."""
    sweeps, seeds, _ = case
    shifted = run_reference(design(te_amplitude=0.12), 0.6, 0.9, SPEC, tuple(seeds))
    m = compare(sweeps, shifted)
    assert m["amplitude_error"]["median_relative"] > 0.05, m["amplitude_error"]
    assert m["unmatched_jumps"] >= 1


def test_a_wrong_label_is_counted_as_a_coexisting_attractor(case):
    sweeps, _, ref = case
    up = list(sweeps["up"])
    up[5] = dataclasses.replace(up[5], status=APERIODIC, order=0)
    m = compare({"up": up, "down": sweeps["down"]}, ref)
    assert m["aperiodic_with_stable_hbm"]["count"] == 1
    assert m["aperiodic_with_stable_hbm"]["points"][0]["omega"] == up[5].omega


def test_fragile_points_and_their_jumps_are_counted_apart(case):
    sweeps, _, ref = case
    whole = compare(sweeps, ref)
    jump = whole["jumps"][0]
    pts = list(sweeps[jump["direction"]])
    k = next(i for i, p in enumerate(pts) if p.omega == jump["omega_from"])
    pts[k] = dataclasses.replace(pts[k], fragile=True)  # the point the jump leaves from
    pts[2] = dataclasses.replace(pts[2], status=APERIODIC, order=0, fragile=True)
    m = compare(sweeps | {jump["direction"]: pts}, ref)
    assert m["points"]["steady"] == whole["points"]["steady"] - 2
    assert m["points"]["fragile"] == 2 and m["points"]["fragile_steady"] == 1
    assert len(m["jumps"]) == len(whole["jumps"]) - 1
    assert [j["omega_from"] for j in m["fragile_jumps"]] == [jump["omega_from"]]
    # a fragile aperiodic point is listed, not counted as a coexisting attractor
    assert m["aperiodic_with_stable_hbm"]["count"] == 0
    assert m["aperiodic_with_stable_hbm"]["fragile"] == 1
