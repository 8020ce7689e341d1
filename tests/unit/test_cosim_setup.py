"""The compiled set-up (gearset.cosim_setup, setup_numbers, problems): what the native FMU runs at
initialisation must be what the Python objects compute, interpreted and compiled alike."""

from __future__ import annotations

import dataclasses
import math
from fractions import Fraction

import numba
import numpy as np
import pytest

from gearset import cosim_setup, problems, setup_vector
from gearset.arena import dims_of, float_views, int_views
from gearset.assembly import assemble
from gearset.layout import kernel_data
from gearset.presets.common import fourth_power
from gearset.presets.ravigneaux import RavigneauxDesign
from gearset.setup_numbers import system_numbers
from gearset_fmu import interface
from gearset_fmu.cosim import CoSimConfig, CoSimModel, Flange, cosim_network
from gearset_fmu.cosim import setup_vector as vector_of

#: designs and options that take every branch of the set-up: phasing, ripple of order 2, contact
#: damping, a rigid fixed member, rolling excitation, other fixed members, motion flanges
CASES = (
    (RavigneauxDesign(backlash=1e-5, te_amplitude=2e-6, stiffness_ratio=0.2), CoSimConfig()),
    (
        RavigneauxDesign(
            mesh_phasing="sequential", input_ripple_amplitude_2=3.0, te_mean=1e-6, backlash=2e-5
        ),
        CoSimConfig(input_flange=Flange("motion"), initial_input_speed=50.0),
    ),
    (
        RavigneauxDesign(excitation="rolling", damping_model="contact", fixed_member_damping="rigid"),
        CoSimConfig(max_mesh_frequency=2e4, output_flange=Flange("motion", 2e5, 5.0), cycle_statistics="off"),
    ),
    (RavigneauxDesign(fixed="c", output_member="r", stiffness_phase=0.7, te_phase=-1.1), CoSimConfig()),
    (RavigneauxDesign(fixed="s2", input_member="s1", output_member="c", n_planets=4, z_s1=19), CoSimConfig()),
)


#: compiled as gearset.jit.setup_entry compiles it (so numba's cache serves both)
COMPILED = numba.njit(cache=True, nogil=True)(cosim_setup.cosim_call)


def _arenas(v, run):
    n_reals, n_ints = cosim_setup.arena_lengths(v)
    reals, ints = np.zeros(n_reals), np.zeros(n_ints, dtype=np.int64)
    model = run(v, reals, ints, reals, ints, cosim_setup.MODEL)
    statics = run(v, reals, ints, reals, ints, cosim_setup.STATIC_STATE)
    return reals, ints, model, statics


@pytest.mark.parametrize("case", range(len(CASES)))
def test_compiled_and_interpreted_set_up_write_the_same_bits(case):
    v = vector_of(*CASES[case])
    ours, theirs = _arenas(v, COMPILED), _arenas(v, cosim_setup.cosim_call)
    for a, b in zip(ours, theirs):
        assert np.asarray(a).tobytes() == np.asarray(b).tobytes()
    assert ours[2][0] == cosim_setup.SETUP_OK and ours[3][0] == cosim_setup.SETUP_OK


@pytest.mark.parametrize("case", range(len(CASES)))
def test_the_arenas_kernel_data_is_the_python_objects_assembly(case):
    """Two routes to one model: the set-up vector through compiled code, and the GearNetwork
    objects through gearset.assembly (the HBM's and the integrator's model), padded to the arena's
    harmonics with zeros."""
    design, config = CASES[case]
    reals, ints, _, _ = _arenas(vector_of(design, config), cosim_setup.cosim_call)
    views = float_views(reals, ints)
    system = assemble(cosim_network(design, config), require_equilibrium=False)
    minv, g_idx, g_val, mesh, dof = kernel_data(system)
    dims = dims_of(ints)
    assert (dims.n, dims.m) == (system.n_dof, system.n_mesh)
    assert np.array_equal(views.minv, minv)
    dense = np.zeros((dims.m, dims.n))
    for k in range(dims.m):
        for j in range(dims.gw):
            dense[k, int_views(ints).g_idx[k, j]] += views.g_val[k, j]
    assert np.array_equal(dense, system.mesh_matrix)
    h, nh = system.n_harmonics, dims.nh
    assert np.array_equal(views.mesh[:, :5], mesh[:, :5])
    for block in range(4):  # KC, KS, EC, ES: the system's orders, then zeros
        ours = views.mesh[:, 5 + block * nh : 5 + (block + 1) * nh]
        assert np.array_equal(ours[:, :h], mesh[:, 5 + block * h : 5 + (block + 1) * h])
        assert not ours[:, h:].any()
    assert np.array_equal(views.dof[:, 0], dof[:, 0])
    assert np.array_equal(views.dof[:, -3:], dof[:, -3:])


def test_the_static_state_is_the_python_statics():
    design, config = CASES[1]
    model = CoSimModel(design, config)
    model.place_static_state()
    system = assemble(cosim_network(design, config), require_equilibrium=False)
    *_, q, residual = system_numbers(
        system.mass, system.mesh_matrix, system.mean_stiffness, system.damping, system.half_backlash,
        system.contact_damping, system.te_mean, system.torque_mean, system.support_stiffness, True,
    )  # fmt: skip
    n = system.n_dof
    assert np.array_equal(model.y[:n], q) and residual < 1e-6 * 150.0
    # the rigid-body speed: the input member turns at the initial speed, the mesh deflections rest
    w = model.y[n : 2 * n]
    assert w[system.index(design.input_member)] == pytest.approx(50.0, rel=1e-14)
    assert np.abs(system.mesh_matrix @ w).max() < 1e-9 * 50.0


def test_every_fmu_parameter_is_one_entry_of_the_set_up_vector():
    targets = {v.target.partition(".")[2] for v in interface.parameters() if v.target}
    fields = {f.name for f in setup_vector.FIELDS}
    assert targets == fields - {"output_torque"}  # output_torque: from the kinematics in the FMU
    for v in interface.parameters():
        if v.target:
            field = setup_vector.BY_NAME[v.target.partition(".")[2]]
            assert field.kind == {"Real": "real", "Integer": "int", "String": "choice"}[v.kind], v.name


def test_every_entry_rejects_a_bad_value_by_its_name():
    """Each entry given a value its checks refuse gets a problem that names it (and only the
    choices' unknown values get distinct codes, so two roles given one name still collide)."""
    design = RavigneauxDesign()
    values = {f.name: getattr(design, f.name) for f in dataclasses.fields(design)}
    values.update({"input_flange.mode": "torque", "input_flange.shaft_stiffness": 1e5})
    bad = {"real": math.nan, "int": 2.5, "choice": "nonsense"}
    names = dict(problems.DISPLAY_NAMES)
    for f in setup_vector.FIELDS:
        if f.name == "output_torque" or f.name not in values and not f.name.startswith("input_flange"):
            continue
        given = {**values, f.name: bad[f.kind]}
        rows = problems.records(setup_vector.pack(given, complete=False), "design")
        if f.name.startswith("input_flange"):
            rows = problems.records(setup_vector.pack(given, complete=False), "options")
        texts = problems.render(rows, given)
        assert any(t.startswith(f"{names.get(f.name, f.name)} = ") for t in texts), (f.name, texts)
    same = setup_vector.pack({**values, "fixed": "x", "input_member": "x"}, complete=False)
    other = setup_vector.pack({**values, "fixed": "x", "input_member": "y"}, complete=False)
    assert same[setup_vector.INDEX["fixed"]] == same[setup_vector.INDEX["input_member"]] < 0
    assert other[setup_vector.INDEX["fixed"]] != other[setup_vector.INDEX["input_member"]]


def test_the_fourth_power_is_correctly_rounded():
    """Against exact rational arithmetic: libm's pow misses the nearest double now and then."""
    rng = np.random.default_rng(4)
    xs = np.concatenate(
        [rng.uniform(0.0, 1.0, 3000), rng.uniform(0.0, 1e3, 3000), 1.25e-3 * np.arange(1, 400)]
    )
    wrong = [x for x in map(float, xs) if fourth_power(x) != float(Fraction(x) ** 4)]
    assert wrong == []
    assert numba.njit(fourth_power)(0.05625) == fourth_power(0.05625) == 0.05625**4
