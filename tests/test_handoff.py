"""The handoff (issue 13): ``cosim export`` writes the scenario's self-contained system as an SSP
package and as one FMU, and other engines reproduce our master on them:

* ``cosim run --ssp`` (our master on the package) equals the scenario's own run, bit for bit;
* fmpy's SSP simulation (one step for all, Jacobi, zero initial values) equals our master to
  1e-9;
* ecos (pip ecospy, its CLI; multi-rate through the OSP step-size hints, the components' own
  parameter sets) equals our master in Jacobi to its CSV's 6 decimals;
* the single FMU (fmu-manipulation-toolbox's container with the multi-rate adapter) in fmpy's
  simulate_fmu equals our master to 1e-9 (FMI 2 and 3, Gauss-Seidel and Jacobi), in fmi-sim to
  its CSV's precision.

The runs are short (0.4 s of fig13c, with the move in it) to keep CI quick.
"""

from __future__ import annotations

import csv
import dataclasses
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.ssp.simulation import simulate_ssp
from fmpy.util import read_csv

from cosim.__main__ import main
from cosim.engine.master import Component, Master
from cosim.engine.run import RECORD, ensure_fmus, run_scenario
from cosim.engine.scenario import load_scenario
from cosim.engine.ssp import cleanup, read_ssp, ssp_parameter_set
from cosim.handoff.export import export_fmu, export_ssp, scenario_system
from fmus.hosts import fmi_sim, python_host_env
from fmus.multirate.build import wrap
from fmus.slave import ERROR, OK, FMUSlave

END = 0.4


@pytest.fixture(scope="module")
def fmus():
    return ensure_fmus()


def short(coupling="gauss-seidel", **kw):
    return dataclasses.replace(load_scenario("fig13c"), end_time_s=END, move_time_s=END,
                               coupling=coupling, **kw)


def ours(sc, fmus, initial="fmu"):
    comps, cons = scenario_system(sc, fmus)
    return Master(comps, cons, sc.coupling, initial).run(sc.end_time_s, {}, RECORD)


def run_host(cmd, cwd, done) -> subprocess.CompletedProcess:
    """Run a non-Python host on the plant (preload recipe). The plant may crash at the
    host's exit (Py_FinalizeEx) after the results are written: ``done()`` tells whether they
    are; a run without them is retried once."""
    for _ in range(2):
        res = subprocess.run(cmd, cwd=cwd, env=python_host_env(), capture_output=True,
                             text=True, timeout=300)
        if done():
            return res
    raise AssertionError(f"{cmd} wrote no result (exit {res.returncode}):\n"
                         f"{res.stdout[-2000:]}\n{res.stderr[-2000:]}")


@pytest.mark.parametrize("coupling", ["gauss-seidel", "jacobi"])
def test_the_controllers_first_sample_is_the_plants_start_measurement(fmus, coupling):
    """Our master passes the initial unknowns on in Initialization Mode (as ecos does, and
    the single FMU through its initialization order): the controller's sample at t = 0 is
    the correction of the plant's start measurement, dP_i = f_i / k_i, not of 0 N."""
    sc = dataclasses.replace(short(coupling), end_time_s=0.04)
    res = ours(sc, fmus)
    for i in (1, 2, 3):
        f0 = res[f"plant.f_i{i}"][0]
        assert abs(f0) > 1.0
        assert res[f"ctrl.dP_i{i}"][0] == pytest.approx(f0 / (sc.k_i_n_per_mm * 1e3), rel=1e-12)


def test_cli_exports_both_and_runs_the_package_as_the_scenario(fmus, tmp_path, capsys):
    toml = tmp_path / "fig13c_short.toml"
    src = load_scenario("fig13c").source
    text = Path(src).read_text().replace('name = "fig13c"', 'name = "fig13c_short"')
    toml.write_text(text.replace("move_time_s = 3.0", f"move_time_s = {END}")
                    .replace("end_time_s = 6.0", f"end_time_s = {END}"))
    ssp, fmu = tmp_path / "a.ssp", tmp_path / "a.fmu"
    assert main(["export", str(toml), "--ssp", str(ssp), "--fmu", str(fmu)]) == 0
    assert ssp.stat().st_size > 1e5 and fmu.stat().st_size > 1e5
    assert main(["--results", str(tmp_path / "res"), "--no-progress", "run", "--ssp",
                 str(ssp)]) == 0
    packaged = read_csv(tmp_path / "res" / "fig13c_short_ssp" / "timeseries.csv")
    own = run_scenario(load_scenario(toml), tmp_path / "own", fmus, progress=False).series
    for col in RECORD:
        assert np.array_equal(packaged[col], own[col]), col
    assert "internal force rms" in capsys.readouterr().out  # the scenario travelled along


def test_package_is_self_contained_and_annotated(fmus, tmp_path):
    sc = short()
    path = export_ssp(sc, tmp_path / "p.ssp", fmus)
    back = read_ssp(path)
    try:
        assert [c.name for c in back.components] == ["ctrl", "plant", "traj"]
        assert back.inputs == [] and back.coupling == "gauss-seidel" and back.stop_time == END
        assert [c.step for c in back.components] == [0.02, 0.01, 0.01]
        assert back.components[0].parameters["feedback"] is True
        assert back.scenario["name"] == "fig13c"
    finally:
        cleanup(back)
    import zipfile

    ssd = zipfile.ZipFile(path).read("SystemStructure.ssd").decode()
    assert '<osp:StepSizeHint value="0.02"/>' in ssd
    assert 'FixedStepMaster description="oms-ma" stepSize="0.01"' in ssd
    assert ssd.count('<ssv:ParameterSet version="1.0" name="scenario">') == 3


def test_fmpy_ssp_simulation_equals_our_master_in_jacobi(fmus, tmp_path):
    """One step for all components (fmpy's SSP simulation has no other), zero initial
    values on the connections (its convention)."""
    sc = short("jacobi", plant_step_ms=20.0)
    path = export_ssp(sc, tmp_path / "j.ssp", fmus)
    h, n = 0.02, round(END / 0.02)
    theirs = simulate_ssp(str(path), stop_time=n * h - h / 2, step_size=h,
                          parameter_set=ssp_parameter_set(path))
    back = read_ssp(path)
    cols = ["plant.f_i1", "plant.f_i2", "plant.f_i3", "ctrl.theta_11_target",
            "ctrl.phi_3_target", "traj.eta_target"]
    try:
        mine = Master(back.components, back.connections, "jacobi", initial="zero").run(
            n * h, {}, cols)
    finally:
        cleanup(back)
    # fmpy labels a row with the step's start time and stores the values after the step
    assert len(theirs) == n
    for col in cols:
        assert np.abs(theirs[col] - mine[col][1:]).max() < 1e-9, col
    assert np.ptp(mine["ctrl.theta_11_target"]) > 1e-3  # the system really moved


def read_ecos_csv(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    names = [n.strip().replace("::", ".").split("[")[0] for n in rows[0]]
    cols = {}
    for j, name in enumerate(names):
        if name:
            cols[name] = np.array([float(r[j]) for r in rows[1:] if len(r) > j])
    return cols


def test_ecos_runs_the_package_multirate_as_our_master_in_jacobi(fmus, tmp_path, ecos_cli):
    exe = ecos_cli
    sc = short("jacobi")
    path = export_ssp(sc, tmp_path / "fig13c.ssp", fmus)
    out = tmp_path / "fig13c.csv"
    n = round(END / 0.01)

    def done():
        return out.exists() and len(out.read_text().splitlines()) == n + 1

    run_host([exe, "simulate", "--path", str(path), "--stepSize", "0.01", "--stopTime",
              repr(END), "--noParallel", "--parameterSet", "scenario"], tmp_path, done)
    theirs = read_ecos_csv(out)
    mine = ours(sc, fmus)
    assert np.abs(theirs["time"] - mine["time"][:n]).max() < 1e-9  # rows at 0 .. 0.39 s
    for col in RECORD:
        assert np.abs(theirs[col] - mine[col][:n]).max() <= 6e-7, col  # 6 decimals
    assert np.ptp(mine["plant.eta"]) > 0.1


@pytest.mark.parametrize("coupling,version", [("gauss-seidel", 2), ("jacobi", 2),
                                              ("gauss-seidel", 3)])
def test_single_fmu_in_fmpy_equals_our_master(fmus, tmp_path, coupling, version):
    sc = short(coupling)
    fmu = export_fmu(sc, tmp_path / "sys.fmu", fmus, fmi_version=version)
    theirs = simulate_fmu(str(fmu), stop_time=END, step_size=0.01, output_interval=0.01,
                          output=list(RECORD))
    mine = ours(sc, fmus)
    assert len(theirs) == len(mine)
    for col in RECORD:
        assert np.abs(theirs[col] - mine[col]).max() < 1e-9, col


def test_single_fmu_in_fmi_sim_equals_our_master(fmus, tmp_path):
    exe = fmi_sim()
    if exe is None:
        pytest.skip("fmi-sim is not installed: run bash .ci/run once, or apt-get install "
                    "libclang-dev && cargo install fmi-sim --version 0.7.0 --locked")
    sc = short()
    fmu = export_fmu(sc, tmp_path / "sys.fmu", fmus)
    out = tmp_path / "out.csv"
    n = round(END / 0.01)

    def done():
        return out.exists() and len(out.read_text().splitlines()) == n + 2

    run_host([exe, "--model", str(fmu), "-o", str(out), "co-simulation", "--step", "0.01",
              "-s", "0", "-f", repr(END)], tmp_path, done)
    with out.open() as fh:
        rows = list(csv.DictReader(fh))
    mine = ours(sc, fmus)
    assert [round(float(r["time"]), 9) for r in rows] == [round(t, 9) for t in mine["time"]]
    for col in rows[0]:
        if col != "time":  # the container's outputs: the recorded, uncoupled variables
            got = np.array([float(r[col]) for r in rows])
            assert np.abs(got - mine[col]).max() < 1e-12, col  # fmi-sim writes 17 digits


def test_the_adapter_steps_its_fmu_at_its_own_rate(fmus, tmp_path):
    """The controller in the adapter, stepped every 10 ms, is the controller stepped every
    20 ms (our master); a step across the window's end is an error with a message."""
    wrapped = wrap(fmus["fmi2"], 0.02, tmp_path / "ctrl.fmu")
    sc = short()
    comps, cons = scenario_system(sc, fmus)
    adapted = [Component("ctrl", wrapped, 0.01, comps[0].parameters), *comps[1:]]
    a = Master(comps, cons).run(0.2, {}, RECORD)
    b = Master(adapted, cons).run(0.2, {}, RECORD)
    for col in RECORD:
        assert np.array_equal(a[col], b[col]), col
    with FMUSlave(wrapped, "ctrl") as c:
        assert c.initialize() == OK
        assert c.step(0.0, 0.01) == OK and c.step(0.01, 0.01) == OK
        assert c.step(0.02, 0.015) == OK  # inside the window from 0.02 s
        assert c.step(0.035, 0.01) == ERROR
        assert "crosses the inner FMU's window end at 0.04 s" in c.take_messages()[-1][2]
        assert c.call("GetFMUstate", None) == ERROR


def test_a_failing_package_run_is_named_and_the_record_written(fmus, tmp_path):
    """The plant fails on a huge load step at 0.3 s: run --ssp stops there with the
    component, the time and the FMU's words, and writes what it recorded."""
    from cosim.engine.master import CosimError
    from cosim.engine.run import run_package
    from cosim.engine.scenario import scenario_from_dict

    sc = scenario_from_dict({"name": "fault", "controller": {"k_i_n_per_mm": 15.0},
                             "motion": {"end_time_s": 1.0, "move_time_s": 0.0},
                             "disturbance": {"wrench": [0, 0, -1e7, 0, 0, 0],
                                             "wrench_on_s": 0.3}})
    path = export_ssp(sc, tmp_path / "fault.ssp", fmus)
    with pytest.raises(CosimError, match=r"fault.ssp failed: component 'plant' at t = 0.3[01]? "
                                         r"s: doStep failed.*Exudyn implicit solver failed") as e:
        run_package(path, tmp_path / "res", progress=False)
    rec = read_csv(tmp_path / "res" / "fault_ssp" / "timeseries.csv")
    t_fail = e.value.time
    assert rec["time"][-1] == pytest.approx(t_fail) and len(rec) == round(t_fail / 0.01) + 1
