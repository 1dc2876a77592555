"""The study engine on Dask: resume, failures, worker-count independence, bad files."""

import importlib.util
import json

import pytest

from cosim.study.plots import class_grid, stability_map
from cosim.study.study import StudyError, load_study, read_points, run_study, study_from_dict

BASE = {"name": "t", "runner": "loop-model",
        "fixed": {"sample_period_s": 0.02, "servo_tau_s": 0.035, "delay": 1, "samples": 80},
        "grid": {"k_side_n_per_mm": [2.0, 3.5], "k_i_n_per_mm": [5.0, 10.0, 15.0]}}


def test_study_file_errors_name_the_key():
    with pytest.raises(StudyError, match=r"unknown key\(s\) \['grdi'\]"):
        study_from_dict({**BASE, "grdi": {}})
    with pytest.raises(StudyError, match="runner 'magic' is unknown"):
        study_from_dict({**BASE, "runner": "magic"})
    with pytest.raises(StudyError, match="grid axis 'k_side_n_per_mm' must be a non-empty list"):
        study_from_dict({**BASE, "grid": {"k_side_n_per_mm": []}})
    with pytest.raises(StudyError, match="has no points"):
        study_from_dict({"name": "t", "runner": "loop-model"})
    with pytest.raises(StudyError, match="cannot read study file"):
        load_study("/nonexistent/study.toml")


def test_grid_order_and_keys():
    s = study_from_dict(BASE)
    assert len(s.points) == 6 and s.points[1]["k_i_n_per_mm"] == 10.0
    assert len({s.key(p) for p in s.points}) == 6
    assert s.key(s.points[0], model="fmus-v1") != s.key(s.points[0], model="fmus-v2")


def test_bad_parameters_refuse_the_study_before_any_point_runs(tmp_path):
    with pytest.raises(StudyError, match=r"\[grid\] k_i_n_per_mm = -1.0 is out of "
                                         r"range; allowed \(0, 1e\+06\]"):
        study_from_dict({**BASE, "grid": {"k_i_n_per_mm": [5.0, -1.0]}})
    with pytest.raises(StudyError, match=r"\[fixed\] unknown parameter\(s\) \['colour'\]"):
        study_from_dict({**BASE, "fixed": {**BASE["fixed"], "colour": 1}})
    with pytest.raises(StudyError, match=r"points\[0\] delay = 2 is out of range"):
        study_from_dict({**BASE, "points": [{"k_side_n_per_mm": 3.0, "delay": 2}]})
    with pytest.raises(StudyError, match=r"missing key k_side_n_per_mm"):
        study_from_dict({**BASE, "grid": {"k_i_n_per_mm": [5.0]}})
    assert not (tmp_path / "points").exists()


#: a runner of the user's own (module:function), which checks its parameters itself
FLAKY = "study_helpers:fail_on_negative_gain"


def test_resume_runs_only_missing_points_and_failures_are_recorded(tmp_path):
    data = {**BASE, "runner": FLAKY,
            "points": [{"k_side_n_per_mm": 3.0, "k_i_n_per_mm": -1.0}]}
    s = study_from_dict(data)
    first = run_study(s, tmp_path, n_workers=1, progress=False, limit=3)
    assert (first.computed, first.finished) == (3, 3)
    again = run_study(s, tmp_path, n_workers=1, progress=False)
    assert (again.computed, again.failed, again.finished) == (4, 1, 7)
    assert run_study(s, tmp_path, n_workers=1, progress=False).computed == 0
    recs = read_points(s, tmp_path)
    bad = [r for r in recs if r["status"] == "failed"]
    assert len(bad) == 1 and "gain k_i must be positive" in bad[0]["error"]
    assert all(r["metrics"]["stability_class"] for r in recs if r["status"] == "ok")
    assert (tmp_path / "points" / f"{s.key(s.points[0])}.npz").exists()
    assert json.loads((tmp_path / "study.json").read_text())["name"] == "t"


def test_same_table_on_one_and_two_workers(tmp_path):
    s = study_from_dict(BASE)
    one = run_study(s, tmp_path / "one", n_workers=1, progress=False)
    two = run_study(s, tmp_path / "two", n_workers=2, progress=False)
    assert one.table.read_text() == two.table.read_text()
    assert "oscillatory" in one.table.read_text()
    # the map shows the simulated classes, with the model's predicted boundaries over them
    xs, ys, grid = class_grid(s, tmp_path / "one", "k_i_n_per_mm", "k_side_n_per_mm")
    assert list(xs) == [5.0, 10.0, 15.0] and list(ys) == [2.0, 3.5]
    assert grid[1, 0] == "oscillatory" and grid[0, 2] == "non-oscillatory"
    png = stability_map(s, tmp_path / "one", "k_i_n_per_mm", "k_side_n_per_mm",
                        predicted=lambda kx, ky: "oscillatory" if ky / kx > 0.3 else
                        "non-oscillatory")
    assert png.stat().st_size > 10_000


def test_the_table_loads_in_one_line(tmp_path):
    pd = pytest.importorskip("pandas")
    run_study(study_from_dict(BASE), tmp_path, n_workers=1, progress=False)
    df = pd.read_csv(tmp_path / "results.csv")
    assert len(df) == 6 and df["k_i_n_per_mm"].tolist() == [5.0, 10.0, 15.0] * 2
    assert set(df["status"]) == {"ok"} and df["spectral_radius"].dtype == float
    if importlib.util.find_spec("pyarrow") is None:
        assert not (tmp_path / "results.parquet").exists()


def test_the_table_is_also_parquet_when_pyarrow_is_installed(tmp_path):
    pd = pytest.importorskip("pandas")
    pytest.importorskip("pyarrow", reason="pip install -e '.[parquet]' writes Parquet too")
    run_study(study_from_dict(BASE), tmp_path, n_workers=1, progress=False)
    df = pd.read_csv(tmp_path / "results.csv")
    pq = pd.read_parquet(tmp_path / "results.parquet")
    assert pq.drop(columns="error").equals(df.drop(columns="error"))
