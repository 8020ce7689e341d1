"""The FMU through fmpy: the single-model guarantee, step-size independence, robustness,
saved state and lifecycle."""

from __future__ import annotations

import json
import math
import resource
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from gearset_fmu import fmu_hash
from gearset_fmu.cosim import CoSimModel
from gearset_fmu.interface import build_model_inputs
from harness.fmi.fmu_runner import FMI_DISCARD, FMI_OK

from ..support import OUTPUTS, RATTLING, mesh_period, relative_difference


def _run(extracted, start_values, periods, per_period, outputs=OUTPUTS):
    inst = extracted.instance()
    inst.initialize(start_values)
    period = mesh_period(inst)
    rows = inst.run(periods * period, period / per_period, outputs)
    inst.free()
    return rows, period


def test_fmu_equals_in_process_model(extracted):
    rows, period = _run(extracted, RATTLING, 5, 32)
    values = {name: RATTLING.get(name) for name in RATTLING}
    design, config = build_model_inputs(values)
    model = CoSimModel(design, config)
    inst = extracted.instance()
    model.mesh_frequency = inst.get(["mesh_frequency"])[0]
    inst.free()
    model.input_torque = design.input_torque
    model.output_torque = model.output_torque_static
    model.initialize(0.0)
    readers = model.readers()
    expected = [[0.0] + [readers[o]() for o in OUTPUTS]]
    for i in range(1, rows.shape[0]):
        model.step((i - 1) * period / 32, period / 32)
        expected.append([model.time] + [readers[o]() for o in OUTPUTS])
    expected = np.array(expected)
    assert relative_difference(rows[:, 1:], expected[:, 1:]) <= 1e-13
    # and the scenario is not trivial: the meshes rattle through the backlash
    assert np.ptp(rows[:, OUTPUTS.index("s2b[1].delta") + 1]) > 2 * 50e-6


def test_results_do_not_depend_on_the_communication_step(extracted):
    results = {}
    for per_period in (256, 32, 4, 1):
        rows, _ = _run(extracted, RATTLING, 4, per_period)
        results[per_period] = rows[::per_period]  # samples at whole mesh periods
    for per_period in (32, 4, 1):
        assert results[per_period].shape == results[256].shape
        assert relative_difference(results[per_period][:, 1:], results[256][:, 1:]) < 1e-6


def test_any_positive_step_is_accepted(extracted):
    inst = extracted.instance()
    inst.initialize(RATTLING)
    period = mesh_period(inst)
    for h in (period / 1000, period / 7.3, 3.1 * period, 1e-9):
        assert inst.step(h) == FMI_OK
    assert math.isfinite(inst.get(["s2b[1].delta"])[0])
    inst.free()


def test_bundled_model_executes_even_if_the_host_has_a_gearset(extracted):
    script = textwrap.dedent(f"""
        import json, sys, types
        impostor = types.ModuleType("gearset")
        impostor.__file__ = "/nowhere/gearset/__init__.py"
        sys.modules["gearset"] = impostor
        from harness.fmi.fmu_runner import ExtractedFmu
        fmu = ExtractedFmu({str(extracted.fmu)!r}, {str(extracted.root)!r})
        inst = fmu.instance()
        inst.initialize({{}})
        inst.step(1e-5)
        loaded = sys.modules["ravigneaux_fmu_gearset"].__file__
        adapter = sys.modules["ravigneaux_fmu_adapter"]
        print(json.dumps({{"hash": inst.get(["model_hash"])[0], "file": loaded,
                           "adapter": adapter.__file__,
                           "adapter_physics": adapter.cosim.Simulator.__module__,
                           "impostor_kept": sys.modules["gearset"] is impostor}}))
    """)
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True)
    report = json.loads(out.stdout.strip().splitlines()[-1])
    assert report["hash"] == fmu_hash()  # the bundled copies are this source tree
    # the FMU's own copies (their per-hash cache copy, or the extraction), never the source tree's
    sources = Path(fmu_hash.__code__.co_filename).parents[1]
    assert not report["file"].startswith(str(sources)) and not report["adapter"].startswith(str(sources))
    assert Path(report["adapter"]).parent.parent == Path(report["file"]).parent.parent  # one copy
    assert report["adapter_physics"] == "ravigneaux_fmu_gearset.simulate"  # bound to its own physics
    assert report["impostor_kept"]


def test_invalid_parameters_are_logged_and_every_step_is_refused(extracted):
    import gc

    inst = extracted.instance()
    inst.initialize({"mesh.damping_ratio": -1.0, "geometry.z_r": 80, "mesh.k_s1a": 0.0})
    errors = "\n".join(m.message for m in inst.messages if m.status == 3)  # fmi2Error messages
    for problem in ("damping_ratio = -1.0", "k_s1a = 0.0", "z_r = 80"):
        assert problem in errors
        assert problem in inst.get(["status_message"])[0]  # readable without a logger, too
    assert inst.step(1e-5) == FMI_DISCARD
    assert "invalid parameters" in inst.messages[-1].message and "z_r = 80" in inst.messages[-1].message
    inst.free()
    gc.collect()
    # the host is unharmed: valid instances run in the same process afterwards
    for _ in range(3):
        rows, _ = _run(extracted, {}, 1, 8)
        assert np.all(np.isfinite(rows))
        gc.collect()


def test_simulate_fmu_shows_the_parameter_problems(built_fmu):
    from fmpy import simulate_fmu

    seen = []
    result = simulate_fmu(
        str(built_fmu),
        stop_time=1e-3,
        output_interval=1e-4,
        debug_logging=True,
        start_values={"mesh.backlash": -1e-5},
        output=["s1.w"],
        logger=lambda *args: seen.append((args[2], args[-1].decode())),
    )
    assert result["time"].max() == 0.0  # fmpy stops at the first discarded step
    assert (3, "backlash = -1e-05: must be >= 0") in seen
    assert any(status == 2 and "doStep refused" in text for status, text in seen)


def test_nan_input_is_discarded_and_the_instance_recovers(extracted):
    names = ["s2b[1].delta", "s1.w", "mesh_phase"]
    inst = extracted.instance()
    inst.initialize(RATTLING)
    period = mesh_period(inst)
    w = inst.get(["mesh_frequency"])[0]
    for _ in range(8):
        assert inst.step(period / 8) == FMI_OK
    saved = inst.get_state()
    t_saved = inst.time
    inst.set({"mesh_frequency": float("nan")})
    assert inst.step(period / 8) == FMI_DISCARD
    assert any("mesh_frequency" in m.message and "not finite" in m.message for m in inst.messages)
    inst.set_state(saved)
    inst.time = t_saved
    inst.set({"mesh_frequency": w})
    recovered = []
    for _ in range(8):
        assert inst.step(period / 8) == FMI_OK
        recovered.append(inst.get(names))
    inst.free()
    reference = _run(extracted, RATTLING, 2, 8, names)[0][9:, 1:]
    assert np.array_equal(np.array(recovered), reference)


def test_saved_state_continues_bit_for_bit(extracted):
    names = ["s2b[1].delta", "s1.w", "ab[2].force", "mesh_phase"]
    inst = extracted.instance()
    inst.initialize(RATTLING)
    period = mesh_period(inst)
    for _ in range(13):
        inst.step(period / 16)
    state, t_state = inst.get_state(), inst.time
    blob = inst.serialize(state)

    def continue_run(instance):
        out = []
        for _ in range(20):
            assert instance.step(period / 16) == FMI_OK
            out.append(instance.get(names))
        return np.array(out)

    first = continue_run(inst)
    inst.set_state(state)
    inst.time = t_state
    second = continue_run(inst)
    inst.free()
    fresh = extracted.instance("fresh")
    fresh.initialize({})  # default parameters: the restored state must bring its own
    fresh.set_state(fresh.deserialize(blob))
    fresh.time = t_state
    third = continue_run(fresh)
    fresh.free()
    assert np.array_equal(first, second)
    assert np.array_equal(first, third)


def test_instances_are_independent_and_reset_works(extracted):
    names = ["s2b[1].delta", "c.w"]
    solo_a = _run(extracted, RATTLING, 2, 8, names)[0]
    solo_b = _run(extracted, {"mesh.backlash": 0.0}, 2, 8, names)[0]
    a, b = extracted.instance("a"), extracted.instance("b")
    a.initialize(RATTLING)
    b.initialize({"mesh.backlash": 0.0})
    period = mesh_period(a)
    both_a, both_b = [a.get(names)], [b.get(names)]
    for _ in range(16):
        a.step(period / 8)
        b.step(period / 8)
        both_a.append(a.get(names))
        both_b.append(b.get(names))
    assert np.array_equal(np.array(both_a), solo_a[:, 1:])
    assert np.array_equal(np.array(both_b), solo_b[:, 1:])
    assert not np.array_equal(solo_a[:, 1:], solo_b[:, 1:])
    a.reset()
    a.initialize(RATTLING)
    again = [a.get(names)]
    for _ in range(16):
        a.step(period / 8)
        again.append(a.get(names))
    assert np.array_equal(np.array(again), solo_a[:, 1:])
    a.free()
    b.free()


@pytest.mark.slow  # 36 s: 210 full instantiate-initialise-free cycles
def test_200_instantiate_free_cycles_keep_memory_bounded(extracted):
    def cycle():
        inst = extracted.instance()
        inst.initialize({})
        inst.step(1e-5)
        inst.free()

    for _ in range(10):  # warm up caches and allocators
        cycle()
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    for _ in range(200):
        cycle()
    growth_mb = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    print(f"peak RSS growth over 200 instantiate/free cycles: {growth_mb:.1f} MB")
    assert growth_mb < 50


def test_simulate_fmu_with_inputs_and_start_values(built_fmu):
    from fmpy import simulate_fmu

    w0 = 19000.0
    period = 2 * math.pi / w0
    signal = np.array(
        [(0.0, w0), (6 * period, w0), (6 * period, 1.5 * w0), (12 * period, 1.5 * w0)],
        dtype=[("time", np.float64), ("mesh_frequency", np.float64)],
    )
    result = simulate_fmu(
        str(built_fmu),
        stop_time=12 * period,
        output_interval=period / 16,
        input=signal,
        start_values={"mesh.backlash": 1e-4, "load.input_torque": 150.0},
        output=["mesh_phase", "mesh_rate", "s2b[1].delta"],
    )
    rate = result["mesh_rate"]
    assert np.allclose(rate[result["time"] < 5.9 * period], w0, rtol=1e-12)
    assert np.allclose(rate[result["time"] > 6.1 * period], 1.5 * w0, rtol=1e-12)
    phase = result["mesh_phase"]
    assert np.all(np.diff(phase) > 0)  # continuous and increasing through the frequency change
    assert phase[-1] == pytest.approx(w0 * 6 * period + 1.5 * w0 * 6 * period, rel=2e-3)


def test_motion_driven_input_flange_carries_the_static_torque(extracted):
    """A speed-controlled input: the shaft turns s1 at 100 rad/s against the output torque;
    in steady state the mean shaft torque is the one equilibrium requires (150 N m)."""
    inst = extracted.instance()
    inst.initialize(
        {
            "input_flange.mode": "motion",
            "input_flange.shaft_stiffness": 2e4,
            "input_flange.shaft_damping": 5.0,
            "input_flange.w": 100.0,
            "initial.input_speed": 100.0,
            "mesh.damping_ratio": 0.05,
        }
    )
    period = mesh_period(inst)
    step = period / 8
    names = ["input_flange.shaft_torque", "s1.w", "c.w"]
    rows = inst.run(3000 * period, step, names)
    inst.free()
    last = rows[-800:]
    assert last[:, 1].mean() == pytest.approx(150.0, rel=0.01)
    assert last[:, 2].mean() == pytest.approx(100.0, rel=1e-3)
    # Willis, ring fixed: w_c = w_s1 / (1 - z_r / z_s1)
    assert last[:, 3].mean() == pytest.approx(100.0 / (1 - 75 / 18), rel=1e-3)


def test_torque_inputs_default_to_the_parameters_load_case(extracted):
    inst = extracted.instance()
    inst.initialize({"load.input_torque": 300.0})
    tau_in, tau_out, static_out = inst.get(
        ["input_flange.shaft_torque", "output_flange.shaft_torque", "load.output_torque"]
    )
    assert tau_in == 300.0 and tau_out == pytest.approx(2 * 178.125) and static_out == pytest.approx(tau_out)
    inst.free()
    inst = extracted.instance()
    inst.initialize({"load.input_torque": 300.0, "input_flange.tau": 10.0})  # an explicit input wins
    assert inst.get(["input_flange.shaft_torque"])[0] == 10.0
    inst.free()


def test_structural_planet_count_cannot_change(extracted):
    inst = extracted.instance()
    inst.initialize({"geometry.n_planets": 4})
    assert "geometry.n_planets = 4" in inst.get(["status_message"])[0]
    assert inst.step(1e-5) == FMI_DISCARD
    inst.free()


def test_outputs_read_in_initialization_mode_are_the_initial_ones(extracted):
    """FMI 2.0 lets a master read outputs in Initialization Mode, and masters pass them on to
    connected inputs before the first step: they must be the values at the start time (here a
    motion-driven input flange at a base angle off the static state: a nonzero shaft torque),
    not placeholders; a value set afterwards is taken into account."""
    names = ["input_flange.shaft_torque", "s2b[1].delta", "s1.w"]
    start = {"input_flange.mode": "motion", "input_flange.shaft_stiffness": 2e4, "input_flange.phi": 1e-4}
    inst = extracted.instance()
    inst.slave.setupExperiment(startTime=0.0)
    inst.slave.enterInitializationMode()
    inst.set(start)
    early = inst.get(names)
    inst.set({"input_flange.phi": 2e-4})
    later = inst.get(names)
    inst.slave.exitInitializationMode()
    initial = inst.get(names)
    inst.free()
    assert early[0] != 0.0 and later[0] != early[0]
    assert later == initial
