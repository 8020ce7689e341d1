"""The bench's per-doStep breakdown runs against the FMU as built: every layer it times is
reachable (the slave's model, its compiled step, the reads) and costs a positive time."""

import math

from harness.bench.dostep import breakdown


def test_every_layer_of_a_dostep_is_timed(extracted):
    w = 2 * math.pi * 500.0
    out = breakdown(extracted, {"mesh_frequency": w}, 2 * math.pi / w, per_period=32, steps=64)
    calls = {**out["per_doStep_seconds"], **out["per_read_seconds"]}
    assert set(calls) >= {"fmpy_doStep", "ctypes_fmi2DoStep", "slave_do_step", "compiled_call"}
    assert all(math.isfinite(t) and t > 0.0 for t in calls.values()), calls
    assert out["internal_steps_per_doStep"] >= 1
    floor = out["pythonfmu_floor_seconds"]["per_communication_step"]
    assert 0.0 < floor < out["per_doStep_harness_loop_seconds"]
