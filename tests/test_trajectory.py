"""The trajectory source FMU (fmus/trajectory/, on the shared glue fmus/cglue/): its outputs are
the scenario's signals to the last bit (cosim.engine.scenario.quintic, the load step, the feedback
switch), sampled and held; misuse is refused with a message, never a crash; and the system
with it runs exactly as the system fed by the master's ``inputs`` pseudo-component."""

from __future__ import annotations

import dataclasses
import math
import re
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from cosim.engine.master import Master
from cosim.engine.run import RECORD, ensure_fmus, system
from cosim.engine.scenario import load_scenario, quintic, scenario_from_dict
from fmus.slave import ERROR, OK, FMUSlave
from fmus.trajectory.build import ensure_trajectory_fmus
from fmus.trajectory.variables import POSE_OUTPUTS, VARIABLES, WRENCH_OUTPUTS, parameters

VERSIONS = ["fmi2", "fmi3"]
H = 0.01


@pytest.fixture(scope="module")
def fmus():
    return ensure_trajectory_fmus()


def _slave(fmus, version, **par):
    s = FMUSlave(fmus[version], "traj")
    assert s.initialize(**par) == OK, s.messages
    return s


@pytest.mark.parametrize("version", VERSIONS)
def test_fmu_validates_and_follows_the_table(fmus, version):
    assert validate_fmu(str(fmus[version])) == []
    md = read_model_description(str(fmus[version]))
    got = [(v.name, v.valueReference, v.causality, v.variability) for v in md.modelVariables]
    assert got == [(v.name, v.vr, v.causality, v.variability) for v in VARIABLES]
    with zipfile.ZipFile(fmus[version]) as z:
        header = z.read("sources/variables.h").decode()
        names = set(z.namelist())
    enum = dict((n, int(v)) for n, v in re.findall(r"^\s+vr_(\w+) = (\d+),", header, re.M))
    assert enum == {v.name: v.vr for v in VARIABLES}
    # the same glue as the controller, shipped as sources
    assert {"sources/model.c", "sources/cosimulation.c", f"sources/{version}Functions.c"} <= names


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("move_time", [0.0, 0.37, 3.0])
def test_pose_target_is_the_scenarios_quintic_to_the_last_bit(fmus, version, move_time):
    rng = np.random.default_rng(13)
    a, b = rng.normal(size=6) * 0.05, rng.normal(size=6) * 0.05
    ref = quintic(a, b, move_time)
    with _slave(fmus, version, **parameters(a, b, move_time, sample_period=H)) as s:
        assert np.array_equal(s.get_reals(POSE_OUTPUTS), ref(0.0))
        for k in range(1, 400):
            assert s.step(s.time, H) == OK
            got = np.array(s.get_reals(POSE_OUTPUTS))
            assert np.array_equal(got, ref(k * H)), (k, got - ref(k * H))


@pytest.mark.parametrize("version", VERSIONS)
def test_linear_profile_load_step_and_feedback_switch(fmus, version):
    a, b = np.zeros(6), np.arange(1.0, 7.0)
    load = (1.0, -2.0, 3.0, 0.1, -0.2, 0.3)
    par = parameters(a, b, 0.5, load, load_on_time=0.03, feedback_on_time=0.05,
                     sample_period=H, profile="linear")
    with _slave(fmus, version, **par) as s:
        for k in range(1, 80):
            s.step(s.time, H)
            t = k * H
            np.testing.assert_allclose(s.get_reals(POSE_OUTPUTS), b * min(t / 0.5, 1.0),
                                       rtol=1e-15, atol=0)
            want = load if t >= 0.03 - 1e-9 else (0.0,) * 6
            assert s.get_reals(WRENCH_OUTPUTS) == list(want), t
            assert s.get("feedback")[0] == (t >= 0.05 - 1e-9), t


@pytest.mark.parametrize("version", VERSIONS)
def test_samples_are_held_between_the_instants(fmus, version):
    """Steps of 2.5 ms on a 10 ms source: the outputs change only where an instant is crossed,
    to the value at that instant (not at the step's end)."""
    a, b = np.zeros(6), np.ones(6)
    ref = quintic(a, b, 0.2)
    with _slave(fmus, version, **parameters(a, b, 0.2, sample_period=H)) as s:
        for n in range(1, 41):
            s.step(s.time, H / 4)
            held = math.floor(n / 4 + 1e-9) * H
            assert np.array_equal(s.get_reals(POSE_OUTPUTS), ref(held)), n


@pytest.mark.parametrize("version", VERSIONS)
def test_bad_parameters_and_misuse_are_refused_with_a_message(fmus, version):
    s = FMUSlave(fmus[version], "traj")
    try:
        for name, value, words in (("move_time", -1.0, "move_time = -1 is not allowed"),
                                   ("x_end", math.nan, "x_end = nan is not allowed"),
                                   ("sample_period", 0.0, "sample_period = 0 is not allowed"),
                                   ("profile", 2, "profile = 2 is not allowed")):
            assert s.set(**{name: value}) == ERROR
            assert words in s.take_messages()[-1][2]
        assert s.initialize(move_time=1.0) == OK  # the instance goes on, refused values kept out
        assert s.get("move_time", "sample_period", "profile") == [1.0, 0.01, 0]
        assert s.set(move_time=2.0) == ERROR
        assert "fixed parameter" in s.take_messages()[-1][2]
        assert s.set(x_target=0.3) == ERROR
        assert "cannot be set" in s.take_messages()[-1][2]
        assert s.step(0.0, 0.0) == ERROR and s.step(0.5, H) == ERROR
        assert s.step(0.0, H) == OK
        assert all(math.isfinite(x) for x in s.get_reals([*POSE_OUTPUTS, *WRENCH_OUTPUTS]))
    finally:
        s.close()


def test_outputs_follow_the_parameters_in_initialization_mode(fmus):
    """An importer that passes values on before ExitInitializationMode (ecos, the FMU
    container) sees the trajectory's start, not zeros."""
    a = np.array([0.01, 0.02, 0.09, 0.1, 0.2, 0.3])
    with FMUSlave(fmus["fmi2"], "traj") as s:
        s.set(**parameters(a, np.zeros(6), 1.0))
        assert s.enter_initialization() == OK
        assert np.array_equal(s.get_reals(POSE_OUTPUTS), a)


@pytest.mark.parametrize("name,changes", [
    ("fig12", {"end_time_s": 0.7}),  # the feedback switched on at 0.5 s
    ("fig13c", {"end_time_s": 0.4, "move_time_s": 0.4}),
    ("load", None),
])
def test_system_with_the_source_equals_the_inputs_pseudo_component(name, changes):
    """Gauss-Seidel, the main job's coupling: exactly equal (0.0), so the switch to the source
    FMU left the paper's runs unchanged."""
    if changes is None:  # a load step on the plate at 0.15 s
        sc = scenario_from_dict({"name": "load", "controller": {"k_i_n_per_mm": 15.0},
                                 "motion": {"end_time_s": 0.4, "move_time_s": 0.2},
                                 "disturbance": {"wrench": [2.0, 0, -5.0, 0, 0.1, 0],
                                                 "wrench_on_s": 0.15}})
    else:
        sc = dataclasses.replace(load_scenario(name).variants()[0], **changes)
    fmus = ensure_fmus()
    comps, cons, inputs = system(sc, fmus)
    assert [c.name for c in comps] == ["ctrl", "plant", "traj"] and inputs == {}
    ours = Master(comps, cons, sc.coupling).run(sc.end_time_s, {}, RECORD)
    comps, cons, inputs = system(sc, fmus, external="functions")
    ref = Master(comps, cons, sc.coupling).run(sc.end_time_s, inputs, RECORD)
    for col in RECORD:
        assert np.array_equal(ours[col], ref[col]), col
