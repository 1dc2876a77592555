"""Studies beyond a grid, on the cheap loop model: the class boundary found adaptively
against a 20 x 20 grid, Sobol indices against the exact ones, Morris screening, and the
kinds' study files refused up front naming the key."""

import csv
import json

import numpy as np
import pytest

from cosim.__main__ import main
from cosim.report.html import study_report
from cosim.study.adaptive import crossings, levels
from cosim.study.plots import study_figures
from cosim.study.runners import run_loop_point
from cosim.study.study import StudyError, load_study, read_points, run_study, study_from_dict
from models.loop import CLASSES

LOOP = {"sample_period_s": 0.02, "servo_tau_s": 0.035, "delay": 1}


def _first_above(row, level) -> int:
    """Index of the first grid cell whose class index exceeds ``level`` (len: none)."""
    return next((i for i, c in enumerate(row) if c > level), len(row))


def test_adaptive_boundary_within_one_cell_of_a_20x20_grid_with_a_third_of_its_points(tmp_path):
    st = load_study("loop_boundary")  # the loop map's axes, k_i x the side stiffness
    spec = st.spec
    first = run_study(st, tmp_path, n_workers=2, progress=False, limit=40)
    rest = run_study(st, tmp_path, n_workers=2, progress=False)  # resumes from the 40
    recs = read_points(st, tmp_path)
    assert (first.computed, first.failed, rest.failed) == (40, 0, 0)
    assert len(recs) == 40 + rest.computed <= 400 // 3
    assert run_study(st, tmp_path, n_workers=1, progress=False).computed == 0  # found
    xs = np.linspace(*spec["x_bounds"], 20)
    ys = np.linspace(*spec["y_bounds"], 20)
    grid = [[CLASSES.index(run_loop_point({**st.fixed, spec["x"]: float(x), spec["y"]: float(y)}
                                          )[0]["stability_class"]) for x in xs] for y in ys]
    for level in levels(spec):  # the stability limit and the oscillation onset
        found = crossings(spec, recs, level, ys)
        assert np.isfinite(found).sum() >= 10, level
        for j, x in enumerate(found):
            cell = len(xs) if np.isnan(x) else int(np.searchsorted(xs, x))
            assert abs(cell - _first_above(grid[j], level)) <= 1, (ys[j], level, x)
    with open(tmp_path / "boundary.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert {r["boundary"] for r in rows} == {"stability limit", "oscillation onset"}
    assert all(float(r[spec["x"]]) > 0 and float(r[spec["y"]]) > 0 for r in rows)  # numbers
    assert study_figures(st, tmp_path)[0].stat().st_size > 10_000
    html = study_report(tmp_path, point_reports=False).read_text()
    assert "Boundary found adaptively" in html and f"{len(recs)} points sampled" in html


def test_a_log_axis_maps_its_ends_exactly_and_stored_points_at_them_belong():
    from cosim.study.adaptive import belongs, to_param, to_unit

    spec = dict(ADAPTIVE["adaptive"], x_scale="log", y_scale="linear", x_bounds=[5.0, 200.0])
    assert (to_param(spec, "x", 0.0), to_param(spec, "x", 1.0)) == (5.0, 200.0)
    assert to_param(spec, "x", 0.5) == pytest.approx(np.sqrt(5.0 * 200.0))
    assert to_unit(spec, "x", to_param(spec, "x", 0.3)) == pytest.approx(0.3)
    inside = {**LOOP, "k_i_n_per_mm": 4.999999999999999, "k_side_n_per_mm": 8.0}
    assert belongs(spec, LOOP, inside)  # rounding at a bound, as another writer may store
    assert not belongs(spec, LOOP, {**inside, "k_i_n_per_mm": 4.99})
    assert not belongs(spec, LOOP, {**inside, "delay": 0})


def _steady(ki, ks):
    """The proportional law's residual force on channel 1 of a unit standing force:
    (I + K_e / k_i)^-1 with K_e = k_s N N^T (eigenvalues 3 k_s once, 1.5 k_s twice)."""
    r = ks / ki
    return (1 / 3) / (1 + 3 * r) + (2 / 3) / (1 + 1.5 * r)


def _exact_indices(ki_range, ks_range, n=200):
    """First- and total-order Sobol indices of _steady over uniform k_i, k_s (Gauss-Legendre
    quadrature of the variance decomposition; the servo lag has none)."""
    x, w = np.polynomial.legendre.leggauss(n)
    u, w = (x + 1) / 2, w / 2
    y = _steady(ki_range[0] + np.ptp(ki_range) * u[:, None],
                ks_range[0] + np.ptp(ks_range) * u[None, :])
    mean = w @ y @ w
    var = w @ y ** 2 @ w - mean ** 2
    v_ki = w @ (y @ w) ** 2 - mean ** 2
    v_ks = w @ (w @ y) ** 2 - mean ** 2
    return ({"k_i_n_per_mm": v_ki / var, "k_side_n_per_mm": v_ks / var,
             "servo_tau_s": 0.0},
            {"k_i_n_per_mm": 1 - v_ks / var, "k_side_n_per_mm": 1 - v_ki / var,
             "servo_tau_s": 0.0})


def test_sobol_indices_of_the_loop_model_match_the_exact_ones_within_their_confidence(tmp_path):
    st = load_study("loop_sobol")
    bounds = st.spec["parameters"]
    run = run_study(st, tmp_path, n_workers=2, progress=False)
    assert (run.computed, run.failed) == (128 * 5, 0)
    recs = read_points(st, tmp_path)
    for r in recs[:20]:  # the metric is the closed form the reference integrates
        p = r["params"]
        assert r["metrics"]["steady_internal_force"] == pytest.approx(
            _steady(p["k_i_n_per_mm"], p["k_side_n_per_mm"]), abs=1e-9)
    s1, st_ = _exact_indices(bounds["k_i_n_per_mm"], bounds["k_side_n_per_mm"])
    rows = [r for r in json.loads((tmp_path / "indices.json").read_text())["rows"]
            if r["metric"] == "steady_internal_force"]
    assert len(rows) == 6 and all(r["used"] == r["planned"] == 128 for r in rows)
    for r in rows:
        exact = (s1 if r["index"] == "S1" else st_)[r["parameter"]]
        # an exact zero is estimated as zero (to rounding), with a zero interval
        assert abs(r["value"] - exact) <= r["conf"] + 1e-9, r
        assert r["conf"] < 0.2, r
    with open(tmp_path / "indices.csv") as fh:
        assert len(list(csv.DictReader(fh))) == len(json.loads(
            (tmp_path / "indices.json").read_text())["rows"])
    assert study_figures(st, tmp_path)[0].name == "indices.png"
    html = study_report(tmp_path, point_reports=False).read_text()
    assert "Sensitivity indices" in html and "all 640 points finished" in html


def test_morris_screening_ranks_the_servo_lag_last_for_the_residual_force(tmp_path):
    st = study_from_dict({"name": "m", "kind": "morris", "runner": "loop-model",
                          "fixed": {"sample_period_s": 0.02, "delay": 1},
                          "morris": {"trajectories": 8, "seed": 2,
                                     "metrics": ["steady_internal_force", "no_such_metric"]},
                          "parameters": {"k_i_n_per_mm": [10.0, 30.0],
                                         "k_side_n_per_mm": [1.0, 4.0],
                                         "servo_tau_s": [0.01, 0.03]}})
    assert len(st.points) == 8 * 4
    run_study(st, tmp_path, n_workers=1, progress=False)
    info = json.loads((tmp_path / "indices.json").read_text())
    mu = {r["parameter"]: r["value"] for r in info["rows"] if r["index"] == "mu_star"}
    assert mu["servo_tau_s"] < 1e-9 < 0.01 < min(mu["k_i_n_per_mm"],
                                                  mu["k_side_n_per_mm"])
    assert info["notes"] == [f"no_such_metric: not a metric of this runner; its metrics are "
                             f"{sorted(read_points(st, tmp_path)[0]['metrics'])}"]


def test_a_sensitivity_study_from_the_command_line(tmp_path, capsys):
    f = tmp_path / "m.toml"
    f.write_text('name = "m"\nkind = "morris"\nrunner = "loop-model"\n'
                 '[fixed]\nsample_period_s = 0.02\nservo_tau_s = 0.035\n'
                 '[morris]\ntrajectories = 4\nseed = 5\n'
                 '[parameters]\nk_i_n_per_mm = [10.0, 30.0]\n'
                 'k_side_n_per_mm = [1.0, 4.0]\n')
    assert main(["--results", str(tmp_path), "--no-progress", "study", str(f),
                 "--workers", "1"]) == 0
    out = capsys.readouterr().out
    folder = tmp_path / "studies" / "m"
    assert "(0 failed), 12 of 12 finished" in out  # Morris paths may share points
    assert f"indices: {folder / 'indices.csv'}" in out and str(folder / "indices.png") in out
    assert "not analysed: peak_internal_force: the same value 1 at every point" in out
    assert "Sensitivity indices" in (folder / "report.html").read_text()


ADAPTIVE = {"name": "a", "kind": "adaptive", "runner": "loop-model", "fixed": LOOP,
            "adaptive": {"x": "k_i_n_per_mm", "x_bounds": [2.5, 30.0],
                         "y": "k_side_n_per_mm", "y_bounds": [1.0, 8.0], "max_points": 50}}
SOBOL = {"name": "s", "kind": "sobol", "runner": "loop-model", "fixed": LOOP,
         "sobol": {"samples": 8}, "parameters": {"k_i_n_per_mm": [10.0, 30.0],
                                                 "k_side_n_per_mm": [1.0, 4.0]}}


def _with(base, section, **kw):
    return {**base, section: {**base[section], **kw}}


@pytest.mark.parametrize("data, message", [
    ({**ADAPTIVE, "kind": "adaptiv"}, r"kind = 'adaptiv' is unknown; allowed \['adaptive', "
                                      r"'grid', 'morris', 'sobol'\]"),
    ({**ADAPTIVE, "grid": {}}, r"unknown key\(s\) \['grid'\] for kind = 'adaptive'"),
    ({**ADAPTIVE, "adaptive": None}, r"kind = 'adaptive' needs a table \[adaptive\]"),
    (_with(ADAPTIVE, "adaptive", max_points=3), r"\[adaptive\] max_points = 3 is out of range; "
                                                r"allowed \[8, 100000\]"),
    (_with(ADAPTIVE, "adaptive", x_bounds=[30.0, 2.5]), r"x_bounds = \[30, 2.5\] must increase"),
    (_with(ADAPTIVE, "adaptive", x_bounds=[-1.0, 2.5]),
     r"\[adaptive\] x_bounds: k_i_n_per_mm = -1.0 is out of range"),
    (_with(ADAPTIVE, "adaptive", y="k_i_n_per_mm"), r"x and y are both"),
    (_with(ADAPTIVE, "adaptive", y="colour"), r"unknown parameter\(s\) \['colour'\]"),
    (_with(ADAPTIVE, "adaptive", boundaries=["edge"]),
     r"boundaries = \['edge'\] must be a non-empty list of \['stability limit'"),
    ({**ADAPTIVE, "fixed": {**LOOP, "k_side_n_per_mm": 2.0}}, r"y = 'k_side_n_per_mm' is "
                                                              r"also in \[fixed\]"),
    (_with(SOBOL, "sobol", samples=100), r"\[sobol\] samples = 100 must be a power of 2"),
    (_with(SOBOL, "sobol", resamples=True), r"resamples = True is a bool"),
    ({**SOBOL, "parameters": {"k_i_n_per_mm": [10.0, 30.0]}},
     r"\[parameters\] must be a table of at least two parameters"),
    (_with(SOBOL, "parameters", k_side_n_per_mm=[4.0, 1.0]),
     r"\[parameters\] k_side_n_per_mm = \[4.0, 1.0\] must be \[lo, hi\] with lo < hi"),
    (_with(SOBOL, "parameters", samples=[100, 200]),
     r"\[parameters\] samples is not a real parameter \(kind 'int'\); only real ones"),
    (_with(SOBOL, "parameters", samples_s=[0.0, 1.0]), r"unknown parameter\(s\) \['samples_s'\]"),
    (_with(SOBOL, "parameters", integral_gain=[-1.0, 1.0]),
     r"\[parameters\] integral_gain = -1.0 is out of range; allowed \[0, 10\]"),
    ({**{k: v for k, v in SOBOL.items() if k != "sobol"}, "kind": "morris",
      "morris": {"trajectories": 4, "levels": 3}}, r"\[morris\] levels = 3 must be even"),
    ({**SOBOL, "morris": {"trajectories": 4}}, r"unknown key\(s\) \['morris'\] for kind = "
                                               r"'sobol'"),
])
def test_the_kinds_study_files_are_refused_naming_the_key(data, message, tmp_path):
    with pytest.raises(StudyError, match=message):
        study_from_dict(data, "f.toml")


def test_the_cosim_sensitivity_studies_are_checked_at_both_ends_of_their_ranges():
    for name in ("sensitivity", "screening", "stability_map_adaptive"):
        st = load_study(name)
        assert st.planned in (64 * 12, 10 * 11, 133)
    bad = {"name": "b", "kind": "sobol", "runner": "cosim", "fixed": {"scenario": "fig12"},
           "sobol": {"samples": 4}, "parameters": {"backlash_deg": [0.0, 9.0],
                                                   "k_i_n_per_mm": [5.0, 15.0]}}
    with pytest.raises(StudyError, match=r"backlash_deg = 9.0 is out of range"):
        study_from_dict(bad)
