"""The plant FMU: valid for fmpy, same outputs as the in-process stepper, and the same in a
non-Python host (the Rust fmi-sim) with libpython preloaded."""

from __future__ import annotations

import csv
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fmus.hosts import fmi_sim, python_host_env
from fmus.plant.variables import default_values, stepper_from_values
from models.signals import INTERNAL, JOINTS, POSE, WRENCH

DT, N_STEPS = 0.02, 20
INPUTS = [j + "_target" for j in JOINTS] + list(WRENCH)
OUTPUTS = list(JOINTS) + list(INTERNAL) + list(POSE) + ["tau_" + j for j in JOINTS]


@pytest.fixture(scope="module")
def plant_fmu(tmp_path_factory) -> Path:
    from fmus.plant.build import build
    return build(tmp_path_factory.mktemp("fmu"))


def _inputs(k: int, q0: np.ndarray) -> np.ndarray:
    """Inputs held over step k: a small joint motion and a lateral push from step 10 on."""
    q = q0 + np.radians(1.0) * np.sin(2 * np.pi * k * DT / 0.4) * np.array(
        [1, -1, 0.5, -0.5, 1, -1, 0.3, 0.3, 0.3])
    w = np.array([5.0, 0.0, -2.0, 0.0, 0.1, 0.0]) * (k >= 10)
    return np.concatenate([q, w])


def _in_process(q0) -> np.ndarray:
    st = stepper_from_values(default_values())
    rows = []
    for k in range(N_STEPS):
        u = _inputs(k, q0)
        st.set_targets(u[:9])
        st.set_external_wrench(u[9:])
        st.step(DT)
        rows.append(np.concatenate([st.joint_angles(), st.internal_forces(), st.pose(),
                                    st.joint_torques()]))
    return np.array(rows)


def _fmpy(fmu: Path, q0) -> np.ndarray:
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(str(fmu))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="plant")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    rows = []
    for k in range(N_STEPS):
        slave.setReal([vr[n] for n in INPUTS], list(_inputs(k, q0)))
        slave.doStep(currentCommunicationPoint=k * DT, communicationStepSize=DT)
        rows.append(slave.getReal([vr[n] for n in OUTPUTS]))
    slave.terminate()
    slave.freeInstance()
    shutil.rmtree(unzip, ignore_errors=True)
    return np.array(rows)


def _q0():
    from models.geometry import nominal_pose
    from models.kinematics import inverse_kinematics
    from models.parameters import load_params
    p = load_params()
    return inverse_kinematics(p, nominal_pose(p.geometry))


def test_fmpy_validation_reports_no_problem(plant_fmu):
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(plant_fmu)) == []


def test_fmu_steps_like_the_in_process_model(plant_fmu):
    q0 = _q0()
    a, b = _fmpy(plant_fmu, q0), _in_process(q0)
    assert np.abs(a[:, 9:12]).max() > 0.1  # the comparison sees real internal forces
    assert np.abs(a - b).max() < 1e-9


@pytest.mark.skipif(fmi_sim() is None, reason="fmi-sim is not installed: run bash .ci/run "
                    "once, or apt-get install libclang-dev && cargo install fmi-sim --version "
                    "0.7.0 --locked (about 10 min)")
def test_fmu_in_a_non_python_host_matches_fmpy(plant_fmu, tmp_path):
    q0 = _q0()
    inp = tmp_path / "in.csv"
    with inp.open("w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(["time"] + INPUTS)
        for k in range(N_STEPS + 1):
            wr.writerow([f"{k * DT:.17g}"] + [f"{x:.17g}" for x in _inputs(k, q0)])
    out = tmp_path / "out.csv"
    cmd = [fmi_sim(), "--model", str(plant_fmu), "-i", str(inp), "-o", str(out),
           "co-simulation", "--step", str(DT), "-s", "0", "-f", str(N_STEPS * DT), "-n", "0"]
    res = subprocess.run(cmd, env=python_host_env(), capture_output=True, text=True,
                         timeout=300)
    assert res.returncode == 0, f"{cmd}\n{res.stdout[-2000:]}\n{res.stderr[-2000:]}"
    with out.open() as fh:
        rows = list(csv.DictReader(fh))
    got = {round(float(r["time"]), 9): [float(r[n]) for n in OUTPUTS] for r in rows}
    ref = _fmpy(plant_fmu, q0)
    for k in range(N_STEPS):
        t = round((k + 1) * DT, 9)
        assert t in got, f"fmi-sim output has no row at t = {t}"
        assert np.abs(np.array(got[t]) - ref[k]).max() < 1e-9


def test_fmu_parameter_defaults_are_the_parameter_files():
    """The FMU's start values repeat the parameter files; a change there must show here."""
    import math

    from models.parameters import load_params
    from models.plant.params import load_plant_params
    p, pp, v = load_params(), load_plant_params(), default_values()
    pairs = [(v["slit_stiffness_n_per_mm"] * 1e3, p.sensor.slit_stiffness),
             (v["payload_mass_kg"], p.payload.mass), (v["kp_nm_per_rad"], p.servo.kp),
             (v["kd_nms_per_rad"], p.servo.kd),
             (v["gear_stiffness_nm_per_rad"], pp.drive.gear_stiffness),
             (math.radians(v["backlash_deg"]), pp.drive.backlash),
             (math.radians(v["offset_std_deg"]), pp.calibration.offset_std),
             (v["internal_step_ms"] * 1e-3, pp.solver.internal_step),
             (v["z0_m"], p.geometry.nominal_height),
             (float(v["offset_seed"]), pp.calibration.offset_seed),
             (v["filter_time_constant_ms"] * 1e-3, pp.signal.filter_time_constant),
             (v["noise_std_n"], pp.signal.noise_std)]
    for fmu_value, file_value in pairs:
        assert fmu_value == pytest.approx(file_value, rel=1e-12)
