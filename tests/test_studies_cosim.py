"""Studies of co-simulations on Dask: Fig 12 as a 3-point study, the 6 x 6 stability map
against the boundary predicted from the plant's identified response."""

import functools

import numpy as np
import pytest

from cosim.analysis.stability import identify, mode_response, predict_class
from cosim.engine.scenario import load_scenario
from cosim.study.plots import class_grid, stability_map
from cosim.study.study import StudyError, load_study, read_points, run_study, study_from_dict
from models.loop import CLASSES


def test_fig12_study_reproduces_the_paper_on_one_and_two_workers(tmp_path):
    """The paper's three gains (the fig12 scenario family, the one home of that sweep)."""
    ks = list(load_scenario("fig12").family)
    st = study_from_dict({"name": "fig12", "runner": "cosim", "fixed": {"scenario": "fig12"},
                          "grid": {"k_i_n_per_mm": ks}})
    one = run_study(st, tmp_path / "one", n_workers=1, progress=False)
    two = run_study(st, tmp_path / "two", n_workers=2, progress=False)
    assert one.table.read_text() == two.table.read_text()  # FMUs and noise are deterministic
    got = {r["params"]["k_i_n_per_mm"]: r["metrics"]["stability_class"]
           for r in read_points(st, tmp_path / "one")}
    assert got == {15.0: "non-oscillatory", 10.0: "oscillatory", 5.0: "oscillatory"}


def test_a_bad_cosim_point_refuses_the_study_naming_the_key():
    with pytest.raises(StudyError, match=r"points\[1\] unknown parameter\(s\) \['colour'\]"):
        study_from_dict({"name": "bad", "runner": "cosim", "fixed": {"scenario": "fig12"},
                         "points": [{"k_i_n_per_mm": 15.0},
                                    {"k_i_n_per_mm": 15.0, "colour": 1.0}]})
    with pytest.raises(StudyError, match=r"\[grid\] backlash_deg = 9.0 is out of range"):
        study_from_dict({"name": "bad", "runner": "cosim", "grid": {"backlash_deg": [9.0]}})
    with pytest.raises(StudyError, match=r"plant_step_ms = 3.0 must divide the controller"):
        study_from_dict({"name": "bad", "runner": "cosim", "points": [{"plant_step_ms": 3.0}]})


def test_mode_response_closed_forms():
    """A lag-free plant (step reached within one sample): f_n = 1 - (s/k) f_{n-1}."""
    s, k = np.r_[0.0, np.full(30, 4.0)], 10.0
    f = mode_response(s, k, 8)
    assert np.allclose(f[1:], 1 - (s[1] / k) * f[:-1])


def _run_map(tmp_path_factory, name):
    st = load_study(f"cosim/studies/{name}.toml")
    out = tmp_path_factory.mktemp(name)
    run_study(st, out, n_workers=2, progress=False)
    return st, out


@pytest.fixture(scope="module")
def stability_map_run(tmp_path_factory):
    return _run_map(tmp_path_factory, "stability_map")


@pytest.fixture(scope="module")
def frictionless_map_run(tmp_path_factory):
    return _run_map(tmp_path_factory, "stability_map_frictionless")


def _first(row, level):
    """Index of the first grid cell whose class index exceeds ``level``."""
    idx = [CLASSES.index(c) for c in row]
    return next((i for i, c in enumerate(idx) if c > level), len(idx))


def test_the_linear_plant_boundary_agrees_with_the_predicted_within_one_cell(
        frictionless_map_run):
    """The loop model is identified on the plant's linear part (gear friction off): the
    co-simulated map of that plant agrees with its prediction within one cell."""
    st, out = frictionless_map_run
    ks, slits, grid = class_grid(st, out, "k_i_n_per_mm", "slit_stiffness_n_per_mm")
    assert grid.shape == (6, 6) and "" not in grid
    ident = functools.lru_cache(None)(identify)
    for j, slit in enumerate(slits):
        predicted = [predict_class(ident(float(slit)), k * 1e3) for k in ks]
        for level in (0.5, 1.5):  # stability limit, oscillation onset
            assert abs(_first(grid[j], level) - _first(predicted, level)) <= 1, (slit, level)


def test_gear_friction_only_damps_and_gives_the_papers_column(stability_map_run,
                                                              frictionless_map_run):
    """With the gear friction no cell is less stable than without it (its dead band
    damps: the linear part's oscillation at k >= 10-15 N/mm and its instability at 2.5
    N/mm go), and the prototype's sensor shows Fig 12: oscillatory at 5 and 10, not at 15."""
    st, out = stability_map_run
    ks, slits, grid = class_grid(st, out, "k_i_n_per_mm", "slit_stiffness_n_per_mm")
    _, _, linear = class_grid(*frictionless_map_run, "k_i_n_per_mm",
                              "slit_stiffness_n_per_mm")
    assert grid.shape == (6, 6) and "" not in grid
    rank = np.vectorize(CLASSES.index)
    assert np.all(rank(grid) >= rank(linear)), (grid, linear)
    assert np.count_nonzero(rank(grid) > rank(linear)) >= 12  # and it does damp
    col = {k: grid[list(slits).index(200.0), i] for i, k in enumerate(ks)}
    assert (col[5.0], col[10.0], col[15.0]) == ("oscillatory", "oscillatory", "non-oscillatory")
    ident = functools.lru_cache(None)(identify)
    png = stability_map(st, out, "k_i_n_per_mm", "slit_stiffness_n_per_mm",
                        lambda k, s: predict_class(ident(float(s)), k * 1e3))
    assert png.stat().st_size > 10_000


def test_any_plant_or_controller_parameter_can_be_varied(tmp_path):
    st = study_from_dict({"name": "params", "runner": "cosim", "fixed": {"scenario": "fig12"},
                          "points": [{"k_i_n_per_mm": 15.0, "filter_time_constant_ms": 0.0},
                                     {"k_i_n_per_mm": 15.0, "coupling": "jacobi",
                                      "payload_mass_kg": 0.5, "kp_nm_per_rad": 50.0,
                                      "noise_std_n": 0.05,
                                      "sample_period_s": 0.02}]})
    run = run_study(st, tmp_path, n_workers=1, progress=False)
    assert run.failed == 0
    recs = read_points(st, tmp_path)
    # without the amplifier's lag the paper's k = 15 N/mm oscillates (cf. the identification)
    assert recs[0]["metrics"]["stability_class"] == "oscillatory"
    assert recs[1]["metrics"]["stability_class"] in CLASSES
