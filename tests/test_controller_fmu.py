"""The controller FMUs as FMUs: validation, the one variable table, sample and hold, instances,
FMU state, the source FMU and the on-demand build."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from controller.build import ensure_controller_fmus
from controller.variables import (
    FORCE_INPUTS,
    JOINT_OUTPUTS,
    LAW_CODES,
    POSE_INPUTS,
    VARIABLES,
    start_values,
)
from fmus.__main__ import FMUS
from fmus.buildtools import CFLAGS, compiler
from fmus.slave import OK, FMUSlave
from models.control import joint_targets
from models.geometry import nominal_pose
from models.parameters import DEFAULT_PARAMS, load_params

P = load_params()
TS = P.controller.sample_period
#: these tests are of the proportional law (and the FMU's mechanics): pinned, whatever the
#: default of prototype.toml [controller] law (the accumulating law: test_controller_laws.py)
PROPORTIONAL = LAW_CODES["proportional"]
VERSIONS = ["fmi2", "fmi3"]


@pytest.fixture(scope="module")
def fmus():
    return ensure_controller_fmus()


def ref(pose, f, **kw):
    return joint_targets(P, pose, f, P.controller.k_i, **kw)


@pytest.mark.parametrize("version", VERSIONS)
def test_fmpy_validation_reports_no_problem(fmus, version):
    assert validate_fmu(str(fmus[version])) == []


@pytest.mark.parametrize("version", VERSIONS)
def test_simulate_fmu_holds_the_nominal_targets(fmus, version):
    res = simulate_fmu(str(fmus[version]), stop_time=0.1, output_interval=0.005)
    q = np.column_stack([res[n] for n in JOINT_OUTPUTS])
    np.testing.assert_allclose(q, np.tile(ref(nominal_pose(P.geometry), [0, 0, 0]),
                                          (len(res), 1)), rtol=0, atol=1e-12)
    assert np.all(res["status"] == 0)


@pytest.mark.parametrize("version", VERSIONS)
def test_model_description_and_header_follow_the_table(fmus, version):
    md = read_model_description(str(fmus[version]))
    with zipfile.ZipFile(fmus[version]) as z:
        header = z.read("sources/variables.h").decode()
        names = set(z.namelist())
    enum = dict((n, int(v)) for n, v in re.findall(r"^\s+vr_(\w+) = (\d+),", header, re.M))
    assert enum == {v.name: v.vr for v in VARIABLES}
    got = [(v.name, v.valueReference, v.causality, v.variability) for v in md.modelVariables]
    assert got == [(v.name, v.vr, v.causality, v.variability) for v in VARIABLES]
    units = {v.name: (v.unit or (v.declaredType.unit if v.declaredType else None))
             for v in md.modelVariables}
    assert units == {v.name: (v.unit if v.type == "Real" else None) for v in VARIABLES}
    starts = start_values(P)
    for v in md.modelVariables:
        if v.name in starts:
            want = starts[v.name]
            got_start = v.start.lower() == "true" if isinstance(want, bool) else float(v.start)
            assert got_start == pytest.approx(want, rel=1e-15), v.name
    assert starts["base_inradius"] == P.geometry.base_inradius
    assert starts["k_i2_n_per_mm"] == pytest.approx(15.0)
    assert all(v.description for v in md.modelVariables)
    # sources/ lets another platform compile it; FMI 2 lists them, FMI 3 has a build file
    platform = "linux64" if version == "fmi2" else "x86_64-linux"
    assert f"binaries/{platform}/Controller.so" in names
    assert {"sources/model.c", "sources/cosimulation.c", "sources/config.h"} <= names
    if version == "fmi2":
        with zipfile.ZipFile(fmus[version]) as z:
            xml = z.read("modelDescription.xml").decode()
        listed = re.findall(r'<File name="([^"]+)"', xml)
        assert listed == ["model.c", "cosimulation.c", "fmi2Functions.c"]
    else:
        assert "sources/buildDescription.xml" in names


@pytest.mark.parametrize("version", VERSIONS)
def test_source_fmu_compiles_from_its_sources(fmus, version, tmp_path):
    with zipfile.ZipFile(fmus[version]) as z:
        z.extractall(tmp_path)
    src = tmp_path / "sources"
    glue = f"{version}Functions.c"
    cmd = [compiler(), *CFLAGS, "-shared", f"-I{src}", str(src / "model.c"),
           str(src / "cosimulation.c"), str(src / glue), "-o", str(tmp_path / "x.so"), "-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr


@pytest.mark.skipif(shutil.which("cmake") is None, reason="cmake is not installed")
@pytest.mark.parametrize("version", VERSIONS)
def test_source_fmu_builds_with_fmpy_and_matches(fmus, version, tmp_path):
    """fmpy's own CMake build from sources/ (what another platform would do)."""
    from fmpy.build import build_platform_binary
    from fmpy.util import read_csv

    from controller.reference import INPUT_CSV, REFS, STOP_TIME

    with zipfile.ZipFile(fmus[version]) as z:
        z.extractall(tmp_path / "fmu")
    shutil.rmtree(tmp_path / "fmu" / "binaries")
    (tmp_path / "cmake").mkdir()
    build_platform_binary(tmp_path / "fmu", build_dir=tmp_path / "cmake")
    res = simulate_fmu(str(tmp_path / "fmu"), stop_time=STOP_TIME, step_size=TS,
                       output_interval=TS, input=read_csv(str(INPUT_CSV)))
    ref = read_csv(str(REFS[P.controller.law]))  # the start values: the default law
    for name in JOINT_OUTPUTS:
        np.testing.assert_allclose(res[name], ref[name], rtol=0, atol=1e-9, err_msg=name)


def set_inputs(c, pose, f):
    return c.set(**dict(zip(POSE_INPUTS, pose, strict=True)),
                 **dict(zip(FORCE_INPUTS, f, strict=True)))


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("start", [0.0, 1.37])
def test_sample_and_hold_with_5_ms_steps(fmus, version, start):
    pose0 = nominal_pose(P.geometry)
    pose1 = pose0 + [0.01, 0.0, 0.005, 0.0, 0.1, 0.0]
    f1 = [3.0, -1.0, 0.5]
    q0, q1 = ref(pose0, [0, 0, 0]), ref(pose1, f1)
    with FMUSlave(fmus[version]) as c:
        assert c.initialize(law=PROPORTIONAL, start_time=start) == OK
        set_inputs(c, pose1, f1)
        h = 0.005
        for n in range(1, 4):  # t = start + 5, 10, 15 ms: held
            assert c.step(start + (n - 1) * h, h) == OK
            np.testing.assert_allclose(c.get_reals(JOINT_OUTPUTS), q0, atol=1e-12)
        assert c.step(start + 3 * h, h) == OK  # crosses start + 20 ms
        np.testing.assert_allclose(c.get_reals(JOINT_OUTPUTS), q1, atol=1e-12)
        set_inputs(c, pose0, [0, 0, 0])
        # A step ending just before the instant holds; the next, tiny one applies it.
        assert c.step(c.time, 0.02 - 1e-6) == OK
        np.testing.assert_allclose(c.get_reals(JOINT_OUTPUTS), q1, atol=1e-12)
        assert c.step(c.time, 2e-6) == OK
        np.testing.assert_allclose(c.get_reals(JOINT_OUTPUTS), q0, atol=1e-12)


@pytest.mark.parametrize("version", VERSIONS)
def test_long_step_applies_every_crossed_instant(fmus, version):
    """With the integral term each crossed sample instant integrates once."""
    f = np.array([2.0, 0.0, 0.0])
    u = f[0] / P.controller.k_i
    t_i = 0.1
    with FMUSlave(fmus[version]) as c:
        assert c.initialize(law=PROPORTIONAL, integral=True, integral_time=t_i,
                            max_correction=1.0) == OK
        c.set(f_i1=f[0])
        assert c.step(0.0, 0.05) == OK  # instants 0.02 and 0.04
        d = c.get("dP_i1")[0]
    assert d == pytest.approx(u * (1 + 2 * TS / t_i), rel=1e-12)


@pytest.mark.parametrize("version", VERSIONS)
def test_two_instances_do_not_share_state(fmus, version):
    pose_a = nominal_pose(P.geometry) + [0.02, 0, 0, 0, 0, 0]
    pose_b = nominal_pose(P.geometry) + [0, -0.02, 0.01, 0.1, 0, 0]
    with FMUSlave(fmus[version], "a") as a, FMUSlave(fmus[version], "b") as b:
        assert a.initialize(law=PROPORTIONAL, k_i1_n_per_mm=10.0, integral=True) == OK
        assert b.initialize(law=PROPORTIONAL) == OK
        set_inputs(a, pose_a, [5.0, 0, 0])
        set_inputs(b, pose_b, [0, -4.0, 0])
        for _ in range(5):
            assert a.step(h=TS) == OK
            assert b.step(h=TS) == OK
        b.set(x_target=float("nan"))
        assert b.step(h=TS) == 1  # b holds; a is untouched
        assert a.step(h=TS) == OK
        qa, qb = np.array(a.get_reals(JOINT_OUTPUTS)), np.array(b.get_reals(JOINT_OUTPUTS))
        assert a.get("status", "k_i1_n_per_mm") == [0, 10.0]
        assert b.get("status", "k_i1_n_per_mm") == [2, 15.0]
        assert a.get("dP_i1")[0] > 5.0 / 10e3  # a integrates
        assert b.messages and not a.messages
    np.testing.assert_allclose(qb, ref(pose_b, [0, -4.0, 0]), atol=1e-12)
    assert np.max(np.abs(qa - joint_targets(P, pose_a, [5.0, 0, 0], 10e3))) > 1e-6


@pytest.mark.parametrize("version", VERSIONS)
def test_fmu_state_round_trip(fmus, version):
    with FMUSlave(fmus[version]) as c:
        assert c.initialize(law=PROPORTIONAL, integral=True) == OK
        c.set(f_i1=4.0)
        c.step(h=TS)
        fmu = c.fmu
        state = fmu.getFMUstate() if version == "fmi2" else fmu.getFMUState()
        saved = c.get_reals([*JOINT_OUTPUTS, "dP_i1", "time"])
        c.set(f_i1=-9.0, z_target=0.1)
        c.step(h=TS)
        assert c.get_reals(["dP_i1"]) != saved[-2:-1]
        if version == "fmi2":
            fmu.setFMUstate(state)
            fmu.freeFMUstate(state)
        else:
            fmu.setFMUState(state)
            fmu.freeFMUState(state)
        assert c.get_reals([*JOINT_OUTPUTS, "dP_i1", "time"]) == saved


def test_ensure_builds_once_and_rebuilds_on_change(tmp_path):
    first = ensure_controller_fmus(tmp_path)
    guid = read_model_description(str(first["fmi3"])).guid
    mtimes = {k: p.stat().st_mtime_ns for k, p in first.items()}
    again = ensure_controller_fmus(tmp_path)
    assert {k: p.stat().st_mtime_ns for k, p in again.items()} == mtimes
    params = tmp_path / "other.toml"
    params.write_text(DEFAULT_PARAMS.read_text().replace(
        "k_i_n_per_mm = 15.0", "k_i_n_per_mm = 7.5"))
    changed = ensure_controller_fmus(tmp_path, params_path=params)
    md = read_model_description(str(changed["fmi3"]))
    assert md.guid != guid  # the instantiation token follows the hash
    k = next(v for v in md.modelVariables if v.name == "k_i1_n_per_mm")
    assert float(k.start) == 7.5
    assert changed["fmi3"].stat().st_mtime_ns != mtimes["fmi3"]


def test_python_m_fmus_build(tmp_path):
    res = subprocess.run([sys.executable, "-m", "fmus", "build", "--out", str(tmp_path),
                          "--no-plant"], capture_output=True, text=True,
                         cwd=Path(__file__).resolve().parents[1])
    assert res.returncode == 0, res.stderr
    lines = res.stdout.splitlines()
    paths = [Path(line.split()[-1]) for line in lines]
    assert [p.name for p in paths] == ["Controller_fmi2.fmu", "Controller_fmi3.fmu",
                                       "Trajectory_fmi2.fmu", "Trajectory_fmi3.fmu",
                                       "MultiRate.so"]
    assert all(p.exists() for p in paths)
    assert all(line.startswith(f"{what:62s} FMI {version}  ")  # what it is, its FMI
               for line, (what, version) in zip(lines, list(FMUS.values())[:5], strict=True))
    assert all(" built " in line for line in lines)  # a new folder: each one built now
    again = subprocess.run([sys.executable, "-m", "fmus", "build", "--out", str(tmp_path),
                            "--no-plant"], capture_output=True, text=True,
                           cwd=Path(__file__).resolve().parents[1])
    assert all(" up to date " in line for line in again.stdout.splitlines())


def test_build_command_calls_the_plant_build(tmp_path, monkeypatch, capsys):
    import fmus.plant.build as plant_build
    from fmus.__main__ import main

    calls = []

    def ensure_plant_fmu(out_dir, force=False, fmi_version=2):
        calls.append((Path(out_dir), fmi_version))
        return Path(out_dir) / ("Plant.fmu" if fmi_version == 2 else "Plant_fmi3.fmu")

    def ensure_standalone_plant_fmu(out_dir, force=False, fmi_version=2):
        calls.append((Path(out_dir), f"standalone {fmi_version}"))
        return Path(out_dir) / ("Plant_standalone.fmu" if fmi_version == 2
                                else "Plant_standalone_fmi3.fmu")

    import fmus.plant.standalone.build as standalone_build

    monkeypatch.setattr(plant_build, "ensure_plant_fmu", ensure_plant_fmu)
    monkeypatch.setattr(standalone_build, "ensure_standalone_plant_fmu",
                        ensure_standalone_plant_fmu)
    assert main(["build", "--out", str(tmp_path)]) == 0
    # the plant in FMI 2.0 and 3.0, slim and self-contained
    assert calls == [(tmp_path, 2), (tmp_path, 3), (tmp_path, "standalone 2"),
                     (tmp_path, "standalone 3")]
    plant = capsys.readouterr().out.splitlines()[-4:]
    assert [line.split()[-1] for line in plant] == [
        str(tmp_path / n) for n in ("Plant.fmu", "Plant_fmi3.fmu", "Plant_standalone.fmu",
                                    "Plant_standalone_fmi3.fmu")]
    assert "plant (Exudyn" in plant[0] and "FMI 2.0" in plant[0] and "FMI 3.0" in plant[1]
    assert "self-contained" in plant[2] and "FMI 3.0" in plant[3]
    calls.clear()
    assert main(["build", "--out", str(tmp_path), "--no-plant"]) == 0
    assert calls == []
