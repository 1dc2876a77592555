"""Misuse of the controller FMUs: illegal call sequences, unknown value references, bad steps,
bad input and bad parameters. Each gives an error or warning status and a log message that
names the culprit, never a crash, and the outputs never become NaN."""

from __future__ import annotations

import ctypes
import math

import numpy as np
import pytest
from fmpy import extract, read_model_description

from controller.build import ensure_controller_fmus
from controller.variables import FORCE_INPUTS, JOINT_OUTPUTS, LAW_CODES, POSE_INPUTS
from fmus.slave import ERROR, OK, WARNING, FMUSlave
from models.control import joint_targets
from models.errors import JointLimitError, UnreachablePoseError
from models.geometry import nominal_pose
from models.parameters import load_params

P = load_params()
TS = P.controller.sample_period
#: these tests are of the proportional law (and the FMU's mechanics): pinned, whatever the
#: default of prototype.toml [controller] law (the accumulating law: test_controller_laws.py)
PROPORTIONAL = LAW_CODES["proportional"]
VERSIONS = ["fmi2", "fmi3"]
REAL = {"fmi2": "Real", "fmi3": "Float64"}
INT = {"fmi2": "Integer", "fmi3": "Int32"}


@pytest.fixture(scope="module")
def fmus():
    return ensure_controller_fmus()


@pytest.fixture(params=VERSIONS)
def slave(request, fmus):
    c = FMUSlave(fmus[request.param])
    yield c
    c.close()


def last_error(c) -> str:
    msgs = c.take_messages()
    assert msgs, "no log message"
    return msgs[-1][2]


def running(c):
    assert c.initialize(law=PROPORTIONAL) == OK
    assert c.step(0.0, TS) == OK
    return c


# ---- state machine ----------------------------------------------------------------------

def test_do_step_before_initialization(slave):
    assert slave.step(0.0, TS) == ERROR
    assert "illegal call sequence" in last_error(slave)


def test_get_before_initialization(slave):
    st, _ = slave.get_vr(slave.vr["theta_11_target"], REAL[f"fmi{slave.version}"])
    assert st == ERROR
    assert "not allowed in state Instantiated" in last_error(slave)


def test_exit_initialization_twice(slave):
    assert slave.initialize(law=PROPORTIONAL) == OK
    assert slave.exit_initialization() == ERROR
    assert "ExitInitializationMode: illegal call sequence" in last_error(slave)


def test_enter_initialization_twice(slave):
    assert slave.enter_initialization() == OK
    assert slave.enter_initialization() == ERROR
    assert "illegal call sequence" in last_error(slave)


def test_step_after_terminate(slave):
    running(slave)
    assert slave.terminate() == OK
    assert slave.step(slave.time, TS) == ERROR
    assert "not allowed in state Terminated" in last_error(slave)
    assert slave.terminate() == ERROR  # twice


def test_reset_returns_to_instantiated(slave):
    running(slave)
    slave.set(k_i1_n_per_mm=30.0)
    assert slave.call("Reset") == OK
    assert slave.step(0.0, TS) == ERROR  # must initialize again
    slave.take_messages()
    assert slave.initialize(law=PROPORTIONAL) == OK
    assert slave.get("k_i1_n_per_mm") == [pytest.approx(15.0)]  # defaults back


def test_fixed_parameter_refused_after_initialization(slave):
    running(slave)
    assert slave.set(distal_length=0.2) == ERROR
    assert "distal_length is a fixed parameter" in last_error(slave)
    assert slave.get("distal_length") == [P.geometry.distal_length]
    assert slave.set(k_i1_n_per_mm=20.0) == OK  # tunable


def test_outputs_and_time_cannot_be_set(slave):
    running(slave)
    for name in ("theta_11_target", "time", "dP_i2"):
        assert slave.set(**{name: 0.0}) == ERROR
        assert f"{name} (value reference" in last_error(slave)
    assert slave.set(status=0) == ERROR


@pytest.mark.parametrize("vr", [999, 2**31])
def test_unknown_value_reference(slave, vr):
    running(slave)
    v = f"fmi{slave.version}"
    for type_ in (REAL[v], INT[v], "Boolean"):
        st, _ = slave.get_vr(vr, type_)
        assert st == ERROR
        assert last_error(slave) == f"Unexpected value reference: {vr}"
        assert slave.set_vr(vr, type_, 0) == ERROR
        assert last_error(slave) == f"Unexpected value reference: {vr}"


def test_wrong_type_for_a_value_reference(slave):
    running(slave)
    st, _ = slave.get_vr(slave.vr["theta_11_target"], INT[f"fmi{slave.version}"])
    assert st == ERROR
    assert "theta_11_target" in last_error(slave)


def test_string_access_is_refused(slave):
    running(slave)
    vrs = (ctypes.c_uint * 1)(3)
    vals = (ctypes.c_char_p * 1)()
    args = (vrs, 1, vals) if slave.version == 2 else (vrs, 1, vals, 1)
    assert slave.call("GetString", *args) == ERROR
    assert last_error(slave) == "variable z_target (value reference 3) is not of type String"


@pytest.mark.parametrize("t_offset", [-TS, 1e-3, 1.0])
def test_wrong_communication_point(slave, t_offset):
    running(slave)
    q = slave.get_reals(JOINT_OUTPUTS)
    assert slave.step(slave.time + t_offset, TS) == ERROR
    assert "does not match the FMU's time" in last_error(slave)
    assert slave.get_reals(JOINT_OUTPUTS) == q
    assert slave.step(slave.time, TS) == OK  # the instance goes on


@pytest.mark.parametrize("h", [0.0, -0.02, math.nan, math.inf])
def test_non_positive_step(slave, h):
    running(slave)
    t = slave.time
    assert slave.step(t, h) == ERROR
    assert "communicationStepSize" in last_error(slave)
    assert slave.get("time") == [t]


def test_wrong_instantiation_token(fmus):
    for version in VERSIONS:
        md = read_model_description(str(fmus[version]))
        unzip = extract(str(fmus[version]))
        if version == "fmi2":
            from fmpy.fmi2 import FMU2Slave as Slave
        else:
            from fmpy.fmi3 import FMU3Slave as Slave
        fmu = Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=unzip,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
        with pytest.raises(Exception, match="(?i)failed to instantiate"):
            fmu.instantiate()
        fmu.freeLibrary()


# ---- bad input --------------------------------------------------------------------------

def assert_held(c, q_before, status):
    q = c.get_reals(JOINT_OUTPUTS)
    assert q == q_before
    assert all(math.isfinite(x) for x in q)
    assert c.get("status") == [status]


@pytest.mark.parametrize("name", [*POSE_INPUTS, *FORCE_INPUTS])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_input_holds_targets(fmus, name, bad):
    for version in VERSIONS:
        with FMUSlave(fmus[version]) as c:
            running(c)
            q = c.get_reals(JOINT_OUTPUTS)
            assert c.set(**{name: bad}) == OK  # accepted, judged at the sample
            assert c.step(c.time, TS) == WARNING
            msg = last_error(c)
            assert msg.startswith(f"input {name} = ") and "holding" in msg
            assert_held(c, q, 2)
            c.set(**{name: nominal_pose(P.geometry)[2] if name == "z_target" else 0.0})
            assert c.step(c.time, TS) == OK  # recovers at the next good sample
            assert c.get("status") == [0]


BAD_POSES = [
    # (pose, status code, Python exception, words of the message)
    ([0.0, 0.0, 0.3, 0.0, 0.0, 0.0], 3, UnreachablePoseError, "reachable 40.00 .. 260.00 mm"),
    ([0.1, 0.1, 0.05, 0.0, 0.0, 0.0], 4, JointLimitError, "joint theta_12 = -50.261 deg"),
    ([0.0, 0.0, 0.0866, 1.3962634015954636, 0.0, 0.0], 4, JointLimitError, "phi_3"),
    ([0.06, 0.0, 0.0, 0.0, 0.0, 0.0], 5, UnreachablePoseError, "A_1 lies on the swing axis"),
]


@pytest.mark.parametrize("pose, code, exc, words", BAD_POSES)
def test_pose_outside_workspace_holds_targets(slave, pose, code, exc, words):
    with pytest.raises(exc):
        joint_targets(P, pose, [0, 0, 0], P.controller.k_i)  # the reference agrees
    running(slave)
    q = slave.get_reals(JOINT_OUTPUTS)
    slave.set(**dict(zip(POSE_INPUTS, pose, strict=True)))
    assert slave.step(slave.time, TS) == WARNING
    msg = last_error(slave)
    assert words in msg and "x_target" in msg and "holding the last valid" in msg
    assert_held(slave, q, code)


def test_bad_initial_input_falls_back_to_nominal_targets(slave):
    slave.set(f_i2=math.nan)
    assert slave.initialize(law=PROPORTIONAL) == WARNING
    assert "input f_i2 = nan" in last_error(slave)
    np.testing.assert_allclose(slave.get_reals(JOINT_OUTPUTS),
                               joint_targets(P, nominal_pose(P.geometry), [0, 0, 0], 1.0),
                               atol=1e-12)
    assert slave.get("status") == [2]


# ---- bad parameters ---------------------------------------------------------------------

@pytest.mark.parametrize("bad", [0.0, -5.0, math.nan, math.inf])
def test_non_positive_k_is_refused(slave, bad):
    running(slave)
    slave.set(f_i2=3.0)
    slave.step(slave.time, TS)
    q = slave.get_reals(JOINT_OUTPUTS)
    assert slave.set(k_i2_n_per_mm=bad) == ERROR
    msg = last_error(slave)
    assert msg.startswith(f"k_i2_n_per_mm = {bad:g} is not allowed") and "keeping 15" in msg
    assert slave.get("k_i2_n_per_mm") == [pytest.approx(15.0)]
    assert slave.step(slave.time, TS) == OK
    assert slave.get_reals(JOINT_OUTPUTS) == q  # same input, same (valid) gain


@pytest.mark.parametrize("name, bad", [("integral_time", 0.0), ("max_correction", -1e-3),
                                       ("max_correction", math.nan)])
def test_bad_tunable_parameters_are_refused(slave, name, bad):
    running(slave)
    before = slave.get(name)
    assert slave.set(**{name: bad}) == ERROR
    assert name in last_error(slave)
    assert slave.get(name) == before


@pytest.mark.parametrize("params, words", [
    ({"distal_length": -0.1}, "distal_length = -0.1 is not allowed"),
    ({"sample_period": 0.0}, "sample_period = 0 is not allowed"),
    ({"swing_min": 0.5, "swing_max": 0.4}, "swing_min = 0.5 rad must be below"),
    ({"plate_circumradius": 0.31}, "plate_circumradius = 0.31 m must be below"),
    ({"proximal_length": 0.01}, "nominal pose"),
])
def test_bad_fixed_parameters(slave, params, words):
    st = slave.set(**params)
    if st == OK:  # consistent one by one, refused as a whole
        assert slave.enter_initialization() == OK
        assert slave.exit_initialization() == ERROR
        assert slave.step(0.0, TS) == ERROR  # still in initialization mode
    assert any(words in m for _, _, m in slave.take_messages())
