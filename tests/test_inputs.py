"""Inputs a newcomer gets wrong: each is refused before anything is computed or written,
with one line naming the key or file and what is allowed, and a non-zero exit code."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import pytest

from cosim.__main__ import main
from cosim.engine.scenario import ScenarioError, load_scenario, scenario_from_dict
from cosim.study.study import StudyError, load_study

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = """name = "{name}"
[controller]
k_i_n_per_mm = 15.0
[motion]
end_time_s = 0.4
move_time_s = 0.2
"""


def _refused(capsys, argv, tmp_path, *patterns) -> str:
    results = tmp_path / "results"
    assert main(["--results", str(results), *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1, err  # one line
    for pat in patterns:
        assert pat in err, err
    assert not results.exists()  # nothing computed or written before the refusal
    return err


def _study(tmp_path, body: str) -> Path:
    f = tmp_path / "study.toml"
    f.write_text('name = "bad"\nrunner = "cosim"\n' + body)
    return f


def test_a_study_naming_an_unknown_parameter_is_refused(capsys, tmp_path):
    f = _study(tmp_path, '[fixed]\nscenario = "fig12"\nslit_stifness_n_per_mm = 5.0\n'
                         '[grid]\nk_i_n_per_mm = [5.0, 15.0]\n')
    _refused(capsys, ["study", str(f)], tmp_path, "[fixed] unknown parameter(s) "
             "['slit_stifness_n_per_mm']", "allowed [", "'slit_stiffness_n_per_mm'")


def test_a_study_with_a_value_out_of_range_is_refused(capsys, tmp_path):
    f = _study(tmp_path, '[grid]\nslit_stiffness_n_per_mm = [50.0, 0.0]\n')
    _refused(capsys, ["study", str(f)], tmp_path,
             "[grid] slit_stiffness_n_per_mm = 0.0 is out of range; allowed (0, 1e+06]")


def test_a_study_with_failed_points_ends_with_their_table_and_exit_1(capsys, tmp_path):
    f = tmp_path / "flaky.toml"
    f.write_text('name = "flaky"\nrunner = "study_helpers:fail_on_negative_gain"\n'
                 '[fixed]\nsample_period_s = 0.02\nk_side_n_per_mm = 3.5\nsamples = 40\n'
                 '[grid]\nk_i_n_per_mm = [15.0, -1.0]\n')
    assert main(["--results", str(tmp_path), "--no-progress", "study", str(f)]) == 1
    err = capsys.readouterr().err
    assert "1 point(s) failed:" in err and "gain k_i must be positive" in err
    assert "'k_i_n_per_mm': -1.0" in err


def test_studies_are_found_by_name_and_by_path_from_any_directory(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    assert load_study("stability-map").name == "stability-map"
    assert load_study("loop_map").name == "loop-map"
    assert load_study("cosim/studies/loop_map.toml").name == "loop-map"
    with pytest.raises(StudyError, match="cannot read study file nope.toml.*loop_map"):
        load_study("nope.toml")


def test_an_unreachable_scheduler_is_one_line_within_the_timeout(capsys, tmp_path):
    t0 = time.perf_counter()
    err = _refused(capsys, ["study", "loop_map", "--scheduler", "tcp://127.0.0.1:9",
                            "--connect-timeout", "1"], tmp_path,
                   "cannot reach the Dask scheduler at 'tcp://127.0.0.1:9' within 1 s",
                   "--connect-timeout")
    assert time.perf_counter() - t0 < 20, err


def test_an_unreachable_scheduler_is_said_for_a_finished_study_too(capsys, tmp_path):
    f = tmp_path / "one.toml"
    f.write_text('name = "one"\nrunner = "loop-model"\n[fixed]\nsample_period_s = 0.02\n'
                 'k_side_n_per_mm = 3.5\nsamples = 40\n[grid]\nk_i_n_per_mm = [15.0]\n')
    results = tmp_path / "results"
    assert main(["--results", str(results), "--no-progress", "study", str(f),
                 "--workers", "1"]) == 0
    files = {p: p.read_bytes() for p in results.rglob("*") if p.is_file()}
    capsys.readouterr()
    assert main(["--results", str(results), "study", str(f), "--scheduler",
                 "tcp://127.0.0.1:9", "--connect-timeout", "1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: cannot reach the Dask scheduler at 'tcp://127.0.0.1:9' "
                          "within 1 s") and err.count("\n") == 1, err
    assert {p: p.read_bytes() for p in results.rglob("*") if p.is_file()} == files


def test_a_scenario_with_an_unreachable_start_is_refused(capsys, tmp_path):
    f = tmp_path / "far.toml"
    f.write_text(SCENARIO.format(name="far") + "start = [0, 0, 300, 0, 0, 0]\n")
    _refused(capsys, ["run", str(f)], tmp_path, "[motion] start = [0, 0, 300, 0, 0, 0] is "
             "not reachable", "reachable 40.00 .. 260.00 mm")


def test_a_trajectory_through_an_unreachable_pose_is_refused():
    with pytest.raises(ScenarioError, match=r"the trajectory .* at t = .* is not reachable"):
        scenario_from_dict({"name": "t", "controller": {"k_i_n_per_mm": 15.0},
                            "motion": {"start": [-69.2, -69.1, 65.9, -7.1, 3.2, -23.5],
                                       "target": [-75.4, 61.7, 71.3, 0.1, -48.4, -42.9],
                                       "end_time_s": 1.0, "move_time_s": 1.0}})


@pytest.mark.parametrize("name", ["../escape", "a/b", ".hidden", ""])
def test_a_scenario_name_that_leaves_the_results_folder_is_refused(capsys, tmp_path, name):
    f = tmp_path / "bad.toml"
    f.write_text(SCENARIO.format(name=name))
    _refused(capsys, ["run", str(f)], tmp_path, f"'name' = {name!r} must be", "letters")


def test_a_plant_step_that_does_not_divide_the_sample_is_refused(capsys, tmp_path):
    f = tmp_path / "step.toml"
    f.write_text(SCENARIO.format(name="step") + "[cosim]\nplant_step_ms = 3.0\n")
    _refused(capsys, ["run", str(f)], tmp_path, "[cosim] plant_step_ms = 3.0 must divide the "
             "controller sample of 20 ms")


def test_non_utf8_and_directory_scenario_files_are_one_clear_line(capsys, tmp_path):
    f = tmp_path / "latin1.toml"
    f.write_bytes(SCENARIO.format(name="caf\xe9").encode("latin-1"))
    _refused(capsys, ["run", str(f)], tmp_path, f"scenario file {f} is not UTF-8 text",
             "byte 0xe9")
    d = tmp_path / "adir.toml"
    d.mkdir()
    _refused(capsys, ["run", str(d)], tmp_path, f"scenario file {d} is a directory")


def test_a_failure_before_the_first_step_writes_no_made_up_row(tmp_path):
    """The plant refuses its parameters at initialisation: no row was computed, none is
    written (the record of a failed run holds only computed rows)."""
    from cosim.engine.master import CosimError
    from cosim.engine.run import ensure_fmus, run_scenario, system

    sc = load_scenario("fig13c")
    fmus = ensure_fmus()
    comps, _, _ = system(sc, fmus)
    import cosim.engine.run as run

    real = run.system

    def broken(*args, **kw):
        comps, cons, inputs = real(*args, **kw)
        comps[1] = type(comps[1])(comps[1].name, comps[1].fmu, comps[1].step,
                                  {**comps[1].parameters, "backlash_deg": -1.0})
        return comps, cons, inputs

    run.system = broken
    try:
        with pytest.raises(CosimError, match="nothing was recorded"):
            run_scenario(sc, tmp_path, fmus, progress=False)
    finally:
        run.system = real
    import json

    assert not (tmp_path / "fig13c" / "timeseries.csv").exists()
    info = json.loads((tmp_path / "fig13c" / "run.json").read_text())
    assert "backlash_deg" in info["error"] and info["metrics"] == {}


def test_the_readme_commands_name_existing_entry_points():
    res = subprocess.run([sys.executable, "-m", "cosim", "--help"], capture_output=True,
                         text=True, cwd=ROOT)
    assert res.returncode == 0 and "ssp" not in res.stdout.split("positional")[0]
