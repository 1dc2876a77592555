"""The paper's experiments through the FMUs, as numbers (co-simulation issue)."""

import dataclasses

import numpy as np
import pytest
from fmpy.util import read_csv

from cosim.engine.inprocess import run_inprocess
from cosim.engine.master import CosimError
from cosim.engine.run import ensure_fmus, run_scenario
from cosim.engine.scenario import load_scenario, scenario_from_dict
from cosim.engine.summary import fig12_classes
from models.loop import worst_class
from models.parameters import load_params
from models.plant import internal_stiffness
from models.plant.params import load_plant_params


@pytest.fixture(scope="module")
def fmus():
    return ensure_fmus()


@pytest.fixture(scope="module")
def paper(fmus, tmp_path_factory):
    out = tmp_path_factory.mktemp("results")
    runs = {}
    for name in ("fig13a", "fig13b", "fig13c", "fig13c_integral", "fig12", "payload"):
        for sc in load_scenario(name).variants():
            runs[sc.name] = (sc, run_scenario(sc, out, fmus, progress=False))
    return runs


def _m(paper, name):
    return paper[name][1].metrics


def test_fig13b_leaves_a_standing_internal_force_from_the_actuator_errors(paper):
    noise = load_plant_params().signal.noise_std
    assert _m(paper, "fig13b")["internal_force_rms_after_move_n"] > 50 * noise


def test_fig13c_proportional_law_reduces_it_about_as_the_loop_analysis_predicts(paper):
    """The paper's law leaves (I + K_int / k)^-1 of the standing force on a frictionless
    plant: with the servo-dominated K_int (4.3-5.2 N/mm) and k = 15 N/mm about 75 %, far
    from the 25 % the issue asks (reaching it would need k below ~2 N/mm, where Fig 12's loop
    oscillates). The gear friction makes the loop a dead-band one: the servos move only once
    a correction breaks their gearheads loose, so the residual depends on where each stuck;
    measured 60-80 %."""
    f0 = np.array([paper["fig13b"][1].series[f"plant.f_i{i}"][-50:].mean() for i in (1, 2, 3)])
    k_int = internal_stiffness(load_params(), load_plant_params())
    predicted = np.linalg.solve(np.eye(3) + k_int / 15e3, f0)
    assert 0.6 < np.linalg.norm(predicted) / np.linalg.norm(f0) < 0.9
    ratio = (_m(paper, "fig13c")["internal_force_rms_after_move_n"]
             / _m(paper, "fig13b")["internal_force_rms_after_move_n"])
    assert 0.5 < ratio < 0.9


def test_fig13c_integral_extension_reaches_the_25_percent(paper):
    ratio = (_m(paper, "fig13c_integral")["internal_force_rms_after_move_n"]
             / _m(paper, "fig13b")["internal_force_rms_after_move_n"])
    assert ratio <= 0.25


def test_proportional_feedback_tracks_the_pose_as_well_as_without(paper):
    b, c = _m(paper, "fig13b"), _m(paper, "fig13c")
    assert c["position_error_rms_mm"] <= 1.3 * b["position_error_rms_mm"]
    assert c["angle_error_rms_deg"] <= 1.3 * b["angle_error_rms_deg"]


def test_integral_feedback_pays_for_the_last_internal_force_with_pose(paper):
    """With the gear friction the integral's corrections are not pose-neutral: the joints
    answer them each after its own dead band (friction / kp), so the pose drifts while the
    internal force goes to ~10 %; measured 1.4-1.6x the pose error of (b)."""
    b, c = _m(paper, "fig13b"), _m(paper, "fig13c_integral")
    assert c["position_error_rms_mm"] <= 2.0 * b["position_error_rms_mm"]
    assert c["angle_error_rms_deg"] <= 2.0 * b["angle_error_rms_deg"]


def test_fig13a_nonredundant_does_not_follow_out_of_the_singular_region(paper):
    a, c = _m(paper, "fig13a"), _m(paper, "fig13c")
    assert a["eta_error_rms_0_2s_deg"] >= 5 * c["eta_error_rms_0_2s_deg"]


def _fig13a(paper):
    """(t, eta [deg], |f| [N], index of the release) of the fig13a run."""
    res = paper["fig13a"][1].series
    t, eta = res["time"], np.degrees(res["plant.eta"])
    fn = np.linalg.norm(np.column_stack([res[f"plant.f_i{i}"] for i in (1, 2, 3)]), axis=1)
    away = np.abs(eta - eta[0]) > 5.0
    return t, eta, fn, int(np.argmax(away)) if away.any() else len(t) - 1


def test_fig13a_friction_holds_it_singular_while_the_internal_force_grows(paper):
    """The paper's first half: the swing gearheads (motors off) hold the plate at the
    singular pose for ~2 s while the targets move away, and the legs load each other."""
    t, eta, fn, i = _fig13a(paper)
    assert 1.5 <= t[i] <= 2.5  # within 5 deg of the start for at least 1 s (paper: ~2 s)
    assert fn[i - 5] > 5 * fn[np.searchsorted(t, 0.25)]  # the internal force grows
    # then a sudden release toward the target: the fastest tilt change, a few deg in 0.1 s
    j = np.searchsorted(t, t[i] + 0.1)
    assert eta[max(i - 10, 0)] - eta[j] > 3.0


def test_fig13a_then_jams_because_nothing_drives_swing_1(paper):
    """The paper's second half does not appear: the jump stops after ~5 deg, not at the
    target (paper: 'a sudden jump takes it to the intended pose'). Why (cosim friction,
    results/friction/): the target needs phi_1 to swing 25 deg, but leg 1's in-plane forces
    have no moment about its own base edge, so phi_1 is loaded only through the plate,
    never above its gearhead's static friction; it stays put and leg 1's motors stall
    against it beyond the peak torque. A driven swing (the redundant actuator) moves it."""
    res = paper["fig13a"][1].series
    t, eta, fn, i = _fig13a(paper)
    assert eta[-1] > 15.0  # jammed, the target is 0
    phi1 = np.degrees(res["plant.phi_1"])
    assert np.abs(phi1 - phi1[0]).max() < 1.0
    assert np.abs(res["plant.tau_phi_1"]).max() < 0.7  # far below phi_2, phi_3 (~3 N m)
    assert max(np.abs(res["plant.tau_phi_2"]).max(), np.abs(res["plant.tau_phi_3"]).max()) > 2.0
    peak = load_params().actuators.peak_torque
    assert min(abs(res["plant.tau_theta_11"][-1]), abs(res["plant.tau_theta_12"][-1])) > peak


def test_fig12_oscillatory_at_5_and_10_not_at_15(paper):
    got = {k: worst_class(fig12_classes(*[paper[f"fig12_k{k}"][0], paper[f"fig12_k{k}"][1].series]))
           for k in (15, 10, 5)}
    assert got == {15: "non-oscillatory", 10: "oscillatory", 5: "oscillatory"}
    for k in (15, 10, 5):  # bounded
        f = paper[f"fig12_k{k}"][1].series["plant.f_i1"]
        assert np.abs(f).max() < 3 * np.abs(f[:25]).max() + 1.0


def test_payload_2_5_kg_is_stable_at_k15(paper):
    m = _m(paper, "payload")
    assert m["samples_held"] == 0  # the gear torque touches the 1.3 N m peak near the start
    assert np.linalg.norm(m["pose_error_final"][:3]) < 0.01
    f = np.column_stack([paper["payload"][1].series[f"plant.f_i{i}"] for i in (1, 2, 3)])
    assert np.all(np.isfinite(f)) and np.abs(f[-50:] - f[-50:].mean(axis=0)).max() < 0.5


def test_results_folder_is_complete(paper):
    out = paper["fig13c"][1].out_dir
    res = read_csv(out / "timeseries.csv")
    assert "plant.f_i1" in res.dtype.names and len(res) == 601
    import json

    info = json.loads((out / "run.json").read_text())
    assert len(info["components"][0]["sha256"]) == 64 and "exudyn" in info["versions"]
    assert (out / "fig13c.png").stat().st_size > 10_000


def test_same_result_in_process_and_through_the_fmus(fmus, tmp_path):
    sc = dataclasses.replace(load_scenario("fig13c"), end_time_s=1.0, move_time_s=1.0)
    ours = run_inprocess(sc)
    fmu = run_scenario(sc, tmp_path, fmus, progress=False).series
    for col in ours.dtype.names:
        assert np.abs(ours[col] - fmu[col]).max() < 1e-9, col


def test_a_plant_failure_stops_with_the_time_and_keeps_the_record(fmus, tmp_path):
    sc = scenario_from_dict({"name": "fault", "controller": {"k_i_n_per_mm": 15.0},
                             "motion": {"end_time_s": 1.0, "move_time_s": 0.0},
                             "disturbance": {"wrench": [0, 0, -1e7, 0, 0, 0],
                                             "wrench_on_s": 0.3}})
    # the solver retries a failing step in halves: the plate may collapse through the
    # base for a step (10 MN) before it gives up, within the first two steps of the load
    with pytest.raises(CosimError, match=r"component 'plant' at t = 0.3[01]? s: doStep failed.*"
                                         r"Exudyn implicit solver failed near t = 0\.3[01]") as e:
        run_scenario(sc, tmp_path, fmus, progress=False)
    t_fail = e.value.time
    rec = read_csv(tmp_path / "fault" / "timeseries.csv")
    assert rec["time"][-1] == pytest.approx(t_fail) and len(rec) == round(t_fail / 0.01) + 1


def test_a_missing_fmu_is_refused_before_anything_runs(fmus, tmp_path):
    sc = load_scenario("fig13c")
    with pytest.raises(CosimError, match="FMU file .*nowhere.fmu does not exist"):
        run_scenario(sc, tmp_path, {**fmus, "plant": tmp_path / "nowhere.fmu"}, progress=False)


def test_a_failing_set_mid_run_is_named_and_the_record_written(fmus, tmp_path, monkeypatch):
    """A second trajectory source drives the controller's gain k_i1 from 10 to -10 N/mm over
    1 s: at 0.5 s the controller refuses k = 0 (fmi2SetReal returns an error). The run stops
    there naming component, variable, time and FMI function, and writes what it recorded."""
    import json

    import cosim.engine.run as run
    from cosim.engine.master import Component, Connection
    from fmus.trajectory.variables import parameters

    real = run.system

    def with_a_bad_gain(*args, **kw):
        comps, cons, inputs = real(*args, **kw)
        gain = parameters([10.0] + [0.0] * 5, [-10.0] + [0.0] * 5, 1.0)
        comps.append(Component("gain", fmus["trajectory_fmi2"], 0.01, gain))
        cons.append(Connection("gain.x_target", "ctrl.k_i1_n_per_mm"))
        return comps, cons, inputs

    monkeypatch.setattr(run, "system", with_a_bad_gain)
    sc = dataclasses.replace(load_scenario("fig13c"), end_time_s=1.0, move_time_s=1.0)
    # the batch of the call is named; the FMU's own message names the culprit
    with pytest.raises(CosimError, match=r"component 'ctrl' at t = 0.5 s: fmi2SetReal of "
                                         r"x_target, .*, k_i1_n_per_mm failed.* said: "
                                         r"\[error\] k_i1_n_per_mm = 0 is not allowed") as e:
        run_scenario(sc, tmp_path, fmus, progress=False)
    assert e.value.time == pytest.approx(0.5)
    rec = read_csv(tmp_path / "fig13c" / "timeseries.csv")
    assert rec["time"][-1] == pytest.approx(0.5) and len(rec) == 51
    info = json.loads((tmp_path / "fig13c" / "run.json").read_text())
    assert "k_i1_n_per_mm = 0 is not allowed" in info["error"]
