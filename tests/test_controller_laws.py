"""The two readings of eq (23) (``law``: proportional, accumulating), through the chain: the C
controller against the Python reference models.control sample by sample (FMI 2 and 3), the
accumulating sum in the FMU state, bad values refused, the scenario key, the master and the
in-process runner, the exported SSP package, and what the law does to the standing internal
force of a run."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from controller.build import ensure_controller_fmus
from controller.variables import FORCE_INPUTS, JOINT_OUTPUTS, LAW_CODES, POSE_INPUTS
from cosim.engine.inprocess import run_inprocess
from cosim.engine.scenario import ScenarioError, load_scenario, scenario_from_dict
from fmus.slave import ERROR, OK, FMUSlave
from models.control import (
    LAWS,
    accumulated_internal_displacement,
    internal_correction,
    targets_from_correction,
)
from models.geometry import nominal_pose
from models.parameters import load_params

P = load_params()
TS = P.controller.sample_period
DPI = ["dP_i1", "dP_i2", "dP_i3"]
VERSIONS = ["fmi2", "fmi3"]


@pytest.fixture(scope="module")
def fmus():
    return ensure_controller_fmus()


def tour(n: int, seed: int):
    """Poses in the moderate box around the nominal pose, forces +-20 N, and the feedback
    switched off for samples 40-59 (the sum must restart from zero after)."""
    rng = np.random.default_rng(seed)
    poses = np.column_stack([
        rng.uniform(-0.03, 0.03, n), rng.uniform(-0.03, 0.03, n), rng.uniform(0.06, 0.11, n),
        np.radians(rng.uniform(-15.0, 15.0, (n, 3)))])
    forces = rng.uniform(-20.0, 20.0, (n, 3)) + [6.0, -4.0, 2.0]  # a drift: the sum grows
    feedback = np.ones(n, dtype=bool)
    feedback[40:60] = False
    return poses, forces, feedback


def reference(law, poses, forces, feedback, k_i, bound):
    """(joint targets, dP_i) of models.control, sample by sample."""
    state, q, d = np.zeros(3), [], []
    for pose, f, on in zip(poses, forces, feedback, strict=True):
        dpi, state = internal_correction(law, state, f, k_i, bound, feedback=on)
        q.append(targets_from_correction(P, pose, dpi))
        d.append(dpi)
    return np.array(q), np.array(d)


def through_the_fmu(path, law, poses, forces, feedback, k_i_n_per_mm, bound):
    """(joint targets, dP_i, status) of the C controller: one doStep of one sample per row."""
    gains = {f"k_i{i + 1}_n_per_mm": k for i, k in enumerate(k_i_n_per_mm)}
    q, d, status = [], [], []
    with FMUSlave(path) as c:
        assert c.initialize(law=LAW_CODES[law], max_correction=bound, **gains) == OK
        for pose, f, on in zip(poses, forces, feedback, strict=True):
            c.set(feedback=bool(on), **dict(zip(POSE_INPUTS, pose, strict=True)),
                  **dict(zip(FORCE_INPUTS, f, strict=True)))
            assert c.step(h=TS) == OK, c.messages[-1:]
            q.append(c.get_reals(JOINT_OUTPUTS))
            d.append(c.get_reals(DPI))
            status.append(c.get("status")[0])
    return np.array(q), np.array(d), np.array(status)


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("law", LAWS)
def test_c_law_equals_the_python_reference_sample_by_sample(fmus, version, law):
    poses, forces, feedback = tour(150, seed=11)
    k_i_n_per_mm = np.array([12.0, 15.0, 21.0])  # unequal channels catch a swapped k
    bound = 2.5e-3
    q_ref, d_ref = reference(law, poses, forces, feedback, k_i_n_per_mm * 1e3, bound)
    q, d, status = through_the_fmu(fmus[version], law, poses, forces, feedback,
                                   k_i_n_per_mm, bound)
    assert np.max(np.abs(q - q_ref)) < 1e-9
    assert np.max(np.abs(d - d_ref)) < 1e-15
    peak = np.max(np.abs(d_ref), axis=1)
    np.testing.assert_array_equal(status == 1, np.isclose(peak, bound, rtol=1e-12, atol=0))
    assert np.all(d[40:60] == 0.0)  # feedback off: no correction
    if law == "accumulating":
        assert np.mean(status == 1) > 0.3  # the bound acted on the sum (anti-windup)
        # the sum is not the newest reading's correction: the test sees the law
        _, d_prop = reference("proportional", poses, forces, feedback, k_i_n_per_mm * 1e3,
                              bound)
        assert np.median(np.max(np.abs(d - d_prop), axis=1)) > 5e-4


@pytest.mark.parametrize("version", VERSIONS)
def test_the_sum_starts_at_the_first_sample_with_the_feedback_on(fmus, version):
    """Feedback off for 3 samples, then on: dP_i = n K^-1 f after n samples on, exactly as
    the reference's accumulated_internal_displacement; off again: 0, and on: from 0."""
    f = np.array([3.0, -1.5, 0.75])
    u = f / P.controller.k_i
    with FMUSlave(fmus[version]) as c:
        assert c.initialize(law=1, feedback=False,
                            **dict(zip(POSE_INPUTS, nominal_pose(P.geometry), strict=True))
                            ) == OK
        c.set(**dict(zip(FORCE_INPUTS, f, strict=True)))
        got = []
        for on in (False,) * 3 + (True,) * 4 + (False,) + (True,) * 2:
            c.set(feedback=on)
            assert c.step(h=TS) == OK
            got.append(c.get_reals(DPI))
    s, expected = np.zeros(3), []
    for on in (False,) * 3 + (True,) * 4 + (False,) + (True,) * 2:
        s = accumulated_internal_displacement(s, f, P.controller.k_i) if on else np.zeros(3)
        expected.append(s)
    np.testing.assert_array_equal(got, expected)
    np.testing.assert_allclose(got[6], 4 * u, rtol=1e-14)
    np.testing.assert_allclose(got[9], 2 * u, rtol=1e-14)


def _get_state(c, version):
    return c.fmu.getFMUstate() if version == "fmi2" else c.fmu.getFMUState()


def _set_state(c, version, state):
    if version == "fmi2":
        c.fmu.setFMUstate(state)
    else:
        c.fmu.setFMUState(state)


def _free_state(c, version, state):
    if version == "fmi2":
        c.fmu.freeFMUstate(state)
    else:
        c.fmu.freeFMUState(state)


@pytest.mark.parametrize("version", VERSIONS)
def test_fmu_state_round_trip_keeps_the_accumulated_sum(fmus, version):
    f = np.array([4.0, -2.0, 1.0])
    with FMUSlave(fmus[version]) as c:
        assert c.initialize(law=1) == OK
        c.set(**dict(zip(FORCE_INPUTS, f, strict=True)))
        for _ in range(5):
            c.step(h=TS)
        state = _get_state(c, version)
        saved, t_saved = c.get_reals(DPI), c.time

        def go_on():
            out = []
            for k in range(4):
                c.set(f_i1=-3.0 + k, f_i2=2.0, f_i3=0.5 * k)
                assert c.step(h=TS) == OK
                out.append(c.get_reals([*DPI, *JOINT_OUTPUTS]))
            return np.array(out)

        first = go_on()
        _set_state(c, version, state)
        c.time = t_saved  # the slave's own clock (the FMU's is in its state)
        assert c.get_reals(DPI) == saved and c.get_reals(["time"]) == [t_saved]
        again = go_on()
        _free_state(c, version, state)
    np.testing.assert_array_equal(first, again)
    # the restored state carries the sum: the next correction builds on 5 samples of f
    np.testing.assert_allclose(saved, 5 * f / P.controller.k_i, rtol=1e-14)
    np.testing.assert_allclose(first[0, :3], saved + np.array([-3.0, 2.0, 0.0]) /
                               P.controller.k_i, rtol=1e-14)


@pytest.mark.parametrize("version", VERSIONS)
def test_serialized_state_carries_the_sum_into_another_instance(fmus, version):
    """Serialize the state after 6 samples of the accumulating law, deserialize it into a
    second instance (its own sum 0): both go on alike; a damaged blob is refused, named."""
    f = np.array([2.0, 1.0, -3.0])

    def go_on(c):
        out = []
        for k in range(3):
            c.set(f_i1=1.0 - k, f_i2=0.5, f_i3=2.0)
            assert c.step(h=TS) == OK
            out.append(c.get_reals([*DPI, *JOINT_OUTPUTS]))
        return np.array(out)

    with FMUSlave(fmus[version], "a") as a, FMUSlave(fmus[version], "b") as b:
        assert a.initialize(law=1) == OK and b.initialize(law=1) == OK
        a.set(**dict(zip(FORCE_INPUTS, f, strict=True)))
        for _ in range(6):
            a.step(h=TS)
        state = _get_state(a, version)
        blob = a.fmu.serializeFMUState(state)
        _free_state(a, version, state)
        first = go_on(a)
        other = b.fmu.deserializeFMUState(blob)
        _set_state(b, version, other)
        _free_state(b, version, other)
        b.time = 6 * TS
        np.testing.assert_allclose(b.get_reals(DPI), 6 * f / P.controller.k_i, rtol=1e-14)
        second = go_on(b)
        with pytest.raises(Exception, match="DeserializeFMUState|DeSerializeFMUstate"):
            b.fmu.deserializeFMUState(blob[:-8])
        assert "a state of this FMU has" in b.take_messages()[-1][2]
        damaged = bytearray(blob)
        damaged[10] ^= 0xFF  # inside the instantiation token
        with pytest.raises(Exception, match="DeserializeFMUState|DeSerializeFMUstate"):
            b.fmu.deserializeFMUState(bytes(damaged))
        assert "not a state of this build" in b.take_messages()[-1][2]
    np.testing.assert_array_equal(first, second)


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("value", [2, -1, 7])
def test_a_bad_law_is_refused_naming_the_value_and_what_is_allowed(fmus, version, value):
    default = LAW_CODES[P.controller.law]  # the FMU's start value
    with FMUSlave(fmus[version]) as c:
        assert c.initialize() == OK
        assert c.get("law") == [default]
        assert c.set(law=value) == ERROR
        msg = c.take_messages()[-1][2]
        assert msg == (f"law = {value} is not allowed: it must be 0 (proportional) or 1 "
                       f"(accumulating); keeping {default}")
        assert c.get("law") == [default]
        assert c.step(h=TS) == OK  # the instance stays usable


@pytest.mark.parametrize("version", VERSIONS)
def test_the_integral_extension_is_refused_with_the_accumulating_law(fmus, version):
    with FMUSlave(fmus[version]) as c:
        assert c.initialize(law=0, integral=True) == OK
        assert c.set(law=1) == ERROR
        msg = c.take_messages()[-1][2]
        assert "law = 1 (accumulating) is not allowed with integral = true" in msg
        assert c.get("law") == [0]
        assert c.set(integral=False) == OK and c.set(law=1) == OK
        assert c.set(integral=True) == ERROR
        assert "integral = true is not allowed with law = 1" in c.take_messages()[-1][2]
        assert c.get("integral") == [False]
        assert c.step(h=TS) == OK


# ---- the scenario key and the chain -------------------------------------------------------

def _doc(**controller) -> dict:
    return {"name": "law", "controller": controller,
            "motion": {"end_time_s": 1.0, "move_time_s": 0.0}}


def test_scenario_law_defaults_to_the_parameter_file_and_is_checked():
    assert scenario_from_dict(_doc()).law == P.controller.law
    for law in LAWS:
        assert scenario_from_dict(_doc(), p=P.replace("controller", law=law)).law == law
        assert scenario_from_dict(_doc(law=law)).law == law
    with pytest.raises(ScenarioError, match=r"\[controller\] law = 'integrating' must be one "
                                            r"of \['proportional', 'accumulating'\]"):
        scenario_from_dict(_doc(law="integrating"))
    with pytest.raises(ScenarioError, match=r"law = 'accumulating' with integral = true: the "
                                            r"integral term extends the proportional law"):
        scenario_from_dict(_doc(law="accumulating", integral=True))
    # a file that asks for the integral term and writes no law gets the law it extends,
    # whatever the default (fig13c_integral)
    for law in LAWS:
        sc = scenario_from_dict(_doc(integral=True), p=P.replace("controller", law=law))
        assert sc.law == "proportional" and sc.integral


@pytest.fixture(scope="module")
def system_fmus():
    from cosim.engine.run import ensure_fmus

    return ensure_fmus()


@pytest.mark.parametrize("law", LAWS)
def test_the_master_passes_the_law_to_the_controller(system_fmus, law):
    from cosim.engine.run import system

    sc = dataclasses.replace(load_scenario("fig13c"), law=law)
    comps, _, _ = system(sc, system_fmus)
    ctrl = next(c for c in comps if c.name == "ctrl")
    assert ctrl.parameters["law"] == LAW_CODES[law] and isinstance(ctrl.parameters["law"], int)


def _short(law: str):
    return dataclasses.replace(load_scenario("fig13c"), end_time_s=1.0, move_time_s=1.0,
                               law=law, name=f"fig13c_{law}")


def test_same_accumulating_run_in_process_and_through_the_fmus(system_fmus, tmp_path):
    from cosim.engine.run import run_scenario

    sc = _short("accumulating")
    ours = run_inprocess(sc)
    fmu = run_scenario(sc, tmp_path, system_fmus, progress=False).series
    for col in ours.dtype.names:
        assert np.abs(ours[col] - fmu[col]).max() < 1e-9, col
    # the accumulating law acted: its corrections are not the proportional law's
    prop = run_inprocess(_short("proportional"))
    assert np.abs(ours["plant.f_i1"] - prop["plant.f_i1"]).max() > 0.1


@pytest.mark.parametrize("law", LAWS)
def test_the_exported_package_carries_the_law_and_runs_as_the_scenario(system_fmus, tmp_path,
                                                                      law):
    from cosim.engine.run import run_package, run_scenario
    from cosim.engine.ssp import cleanup, read_ssp
    from cosim.handoff.export import export_ssp

    sc = dataclasses.replace(_short(law), end_time_s=0.4, move_time_s=0.4)
    path = export_ssp(sc, tmp_path / f"{law}.ssp", system_fmus)
    back = read_ssp(path)
    try:
        ctrl = next(c for c in back.components if c.name == "ctrl")
        assert ctrl.parameters["law"] == LAW_CODES[law]
        assert back.scenario["law"] == law
    finally:
        cleanup(back)
    package = run_package(path, tmp_path / "pkg", progress=False).series
    direct = run_scenario(sc, tmp_path / "direct", system_fmus, progress=False).series
    for col in direct.dtype.names:
        np.testing.assert_array_equal(package[col], direct[col], err_msg=col)


def test_the_accumulating_law_removes_the_standing_force_the_proportional_law_leaves():
    """Fig 12's experiment on a linear plant (the gear friction off, no backlash): the
    feedback switched on at 0.5 s over the standing force f_0 of the calibration offsets.
    The proportional law leaves (I + K_int K^-1)^-1 f_0 (models.loop.proportional_residual,
    K_int the plant's effective internal stiffness); the accumulating law drives it to zero
    (up to the sensor's noise and quantisation)."""
    from models.loop import proportional_residual
    from models.plant import internal_stiffness
    from models.plant.params import load_plant_params

    pp = load_plant_params().without_friction().replace("drive", backlash=0.0)
    k_int = internal_stiffness(P, pp)
    base = load_scenario("fig12").variants()[0]  # 15 N/mm, on at 0.5 s
    f0, left = None, {}
    for law in LAWS:
        r = run_inprocess(dataclasses.replace(base, law=law, end_time_s=2.0), plant_params=pp)
        t, f = r["time"], np.column_stack([r[f"plant.{n}"] for n in FORCE_INPUTS])
        f0 = f[(t > 0.3) & (t < 0.5)].mean(axis=0)
        left[law] = f[t >= 1.5].mean(axis=0)
    assert np.linalg.norm(f0) > 3.0  # a standing force well above the 0.02 N noise
    predicted = proportional_residual(k_int, base.k_i_n_per_mm * 1e3) @ f0
    assert np.linalg.norm(predicted) > 0.5 * np.linalg.norm(f0)
    assert (np.linalg.norm(left["proportional"] - predicted)
            < 0.05 * np.linalg.norm(predicted))
    assert np.linalg.norm(left["accumulating"]) < 0.01 * np.linalg.norm(f0)


def test_the_single_fmu_runs_the_accumulating_law_as_our_master(system_fmus, tmp_path):
    from fmpy import simulate_fmu

    from cosim.engine.master import Master
    from cosim.engine.run import RECORD
    from cosim.handoff.export import export_fmu, scenario_system

    sc = dataclasses.replace(_short("accumulating"), end_time_s=0.4, move_time_s=0.4)
    fmu = export_fmu(sc, tmp_path / "sys.fmu", system_fmus)
    theirs = simulate_fmu(str(fmu), stop_time=sc.end_time_s, step_size=0.01,
                          output_interval=0.01, output=list(RECORD))
    comps, cons = scenario_system(sc, system_fmus)
    mine = Master(comps, cons, sc.coupling).run(sc.end_time_s, {}, RECORD)
    proportional = Master(*scenario_system(dataclasses.replace(sc, law="proportional"),
                                           system_fmus), sc.coupling).run(sc.end_time_s, {},
                                                                          RECORD)
    assert len(theirs) == len(mine)
    for col in RECORD:
        assert np.abs(theirs[col] - mine[col]).max() < 1e-9, col
    assert np.abs(mine["ctrl.dP_i1"] - proportional["ctrl.dP_i1"]).max() > 1e-4
