"""The FE plate in the plant (plant.toml [plate] plate = "fe"): assembly and read-outs, the
parameter and its refusals, the FMU parameters and the study axis, the FE plant against the
spring plant with matched stiffness, and the paper's criteria on the FE plant (in-process)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from cosim.engine.inprocess import run_inprocess
from cosim.engine.scenario import load_scenario
from cosim.engine.summary import fig12_classes
from models.errors import ParameterError
from models.geometry import input_points, nominal_pose
from models.loop import worst_class
from models.parameters import load_params
from models.plant import internal_stiffness, plate_fe
from models.plant import readouts as ro
from models.plant.builder import build_plant
from models.plant.params import DEFAULT_PLANT_PARAMS, load_plant_params, plant_params_from_dict
from models.plant.stepper import PlantStepper
from models.schema import read_toml

P, PP = load_params(), load_plant_params()
FE = PP.replace("plate", plate="fe")
RED = plate_fe.default_reduced()


def _f(res) -> np.ndarray:
    return np.column_stack([res[f"plant.f_i{i}"] for i in (1, 2, 3)])


def test_springs_stay_the_default():
    assert PP.plate.plate == "springs"
    SC, mbs, h = build_plant(P, PP)
    assert h.plate.kind == "springs"


def test_fe_plant_assembles_with_the_pads_at_the_input_points():
    pose = nominal_pose(P.geometry) + np.array([0.01, -0.005, 0.0, 0.1, -0.05, 0.2])
    SC, mbs, h = build_plant(P, FE, pose=pose, payload_mass=1.0)
    assert h.plate.kind == "fe"
    a = input_points(P.geometry, pose)
    np.testing.assert_allclose(ro.pad_positions(mbs, h.plate), a, atol=1e-12)
    np.testing.assert_allclose(ro.hub_pose(mbs, h.plate), pose, atol=1e-12)
    assert ro.assembly_residual(mbs, h, P) < 1e-9


def test_fe_read_outs_from_the_coordinates_match_exudyn():
    st = PlantStepper(P, FE, payload_mass=1.0)
    st.set_external_wrench([2.0, -1.0, 3.0, 0.1, 0.05, -0.1])
    for _ in range(5):
        st.step(0.02)
    x = ro.coordinates(st.mbs)
    np.testing.assert_allclose(ro.pad_positions(st.mbs, st.h.plate, x),
                               st.h.plate.pad_positions(st.mbs), atol=1e-12)
    np.testing.assert_allclose(ro.raw_signal(st.mbs, st.h.plate, x),
                               st.h.plate.raw_signal(st.mbs), rtol=1e-12, atol=1e-18)
    assert np.all(np.isfinite(st.internal_forces()))


def test_plate_choice_is_checked():
    data = read_toml(DEFAULT_PLANT_PARAMS)
    data["plate"]["plate"] = "beam"
    with pytest.raises(ParameterError, match=r"\[plate\] plate = 'beam' must be one of "
                                             r"\['springs', 'fe'\]"):
        plant_params_from_dict(data)
    data["plate"]["plate"] = "fe"
    data["plate"]["fe_signal"] = "laser"
    with pytest.raises(ParameterError, match=r"fe_signal = 'laser' must be one of"):
        plant_params_from_dict(data)


def test_a_web_thickness_without_a_body_is_refused_naming_the_committed_ones():
    assert plate_fe.available_web_thicknesses_mm() == [0.8, 1.0, 1.2, 1.5, 2.0]
    with pytest.raises(ParameterError, match=r"fe_web_thickness_mm = 1.3: no reduced plate "
                                             r"body .* 0.8, 1, 1.2, 1.5, 2\. .*python -m "
                                             r"models plate"):
        build_plant(P, FE.replace("plate", fe_web_thickness=1.3e-3))


def test_web_thickness_picks_its_body():
    for w in (0.8, 2.0):
        SC, mbs, h = build_plant(P, FE.replace("plate", fe_web_thickness=w * 1e-3))
        assert h.plate.reduced.design["flexure"]["web_thickness_mm"] == w
    ks = [np.diag(plate_fe.side_stiffness(plate_fe.reduced_for(
        plate_fe.load_design(web_thickness_mm=w)))).mean() / 1e3 for w in (0.8, 1.2, 2.0)]
    assert ks[0] < ks[1] < ks[2]  # 309, 705, 1577 N/mm


def test_fmu_parameters_select_the_fe_plate_and_its_web():
    from fmus.plant.variables import BY_NAME, stepper_from_values, study_fields

    assert BY_NAME["fe_plate"].start is False and BY_NAME["fe_web_thickness_mm"].start == 1.2
    assert "fe_web_thickness_mm" in {f.key for f in study_fields()}
    st = stepper_from_values({"fe_plate": True, "fe_web_thickness_mm": 0.8})
    assert st.h.plate.kind == "fe"
    assert st.h.plate.reduced.design["flexure"]["web_thickness_mm"] == 0.8
    assert stepper_from_values({}).h.plate.kind == "springs"


def test_the_web_study_and_the_fe_scenario_load():
    from cosim.study.runners import runner
    from cosim.study.study import load_study

    st = load_study("plate_web")
    assert [p["fe_web_thickness_mm"] for p in st.points] == [0.8, 1.0, 1.2, 1.5, 2.0]
    for p in st.points:
        runner("cosim").check(p, "plate_web")
    assert load_scenario("fig13c_fe").plate == "fe"
    assert load_scenario("fig13c").plate is None  # plant.toml's: the spring plate


def test_fe_effective_internal_stiffness_is_servo_dominated_as_the_springs():
    eig = np.linalg.eigvalsh(internal_stiffness(P, FE)) / 1e3
    assert np.allclose(eig, [4.31, 4.31, 5.21], rtol=0.01)  # springs: tests/test_plant_...


# --- the FE plant against the spring plant with the FE plate's stiffness and mass --------

#: the spring plate matched to the FE plate: its side stiffness (diagonal mean) as the slit
#: stiffness, its mass as the plate's, and the FE plate's damping: the modal damping is
#: stiffness-proportional (tau K, tau = the slit damping over the slit stiffness,
#: plate_fe.slit_stiffness_damping), so the matched sides get tau k_s and the hub mount tau
#: times the FE plate's vertical mount (the payload's bounce; the spring plate's mount
#: stiffness, 20 N/mm, is the FE's vertical 21 N/mm already). With the prototype's slit
#: damping (0.05 N s/mm against the FE's 0.18 N s/mm) fig12 k = 5 differed by 2.3 %.
K_SIDE = float(np.diag(plate_fe.side_stiffness(RED)).mean())
TAU = plate_fe.slit_stiffness_damping(P.sensor)
MATCHED = P.replace("sensor", slit_stiffness=K_SIDE, slit_damping=TAU * K_SIDE).replace(
    "inertia", plate_mass=float(RED.mass))
MOUNT_Z = float(plate_fe.mount_and_side_springs(RED)["mount_rtz"][:, 2].mean())


@pytest.fixture(scope="module")
def pairs():
    """Frictionless fig13b and fig12 on the FE plant (both signals) and on the matched spring
    plant. The gear friction is left out: with it the standing force is wherever each
    gearhead stuck (a dead band), and two plants that differ at all differ there by ~10-25 %
    (measured; even the default spring plate against the matched one: 9 %)."""
    pp = PP.without_friction()
    spp = pp.replace("plate", hub_mount_damping=TAU * MOUNT_Z)
    out = {}
    scs = [load_scenario("fig13b"), *load_scenario("fig12").variants()]
    for sc in scs:
        out[sc.name] = {
            "springs": run_inprocess(dataclasses.replace(sc, plate="springs"), params=MATCHED,
                                     plant_params=spp),
            **{sig: run_inprocess(dataclasses.replace(sc, plate="fe"),
                                  plant_params=pp.replace("plate", fe_signal=sig))
               for sig in ("gauge", "extension")}}
    return out


def _standing(name, res):
    t = res["time"]
    return _f(res)[t >= t[-1] - 1.0].mean(axis=0) if name == "fig13b" else \
        _f(res)[t < 0.5].mean(axis=0)


@pytest.mark.parametrize("signal", ["extension", "gauge"])
def test_fe_and_matched_springs_agree_on_the_standing_force_of_fig13b(pairs, signal):
    """Within 2 % with either signal (measured: pad distances 0.27 %, gauges 0.25 %). The
    gauges' point layout read 2.75 % here: its F_z cross-talk (1.57 %) read the 13 N weight
    of plate and payload as ~0.2 N of internal force; the grids across the slit faces'
    depth cancel it (F_z 0.17 %)."""
    ref = _standing("fig13b", pairs["fig13b"]["springs"])
    fe = _standing("fig13b", pairs["fig13b"][signal])
    rel = np.linalg.norm(fe - ref) / np.linalg.norm(ref)
    print(f"fig13b standing force: springs {np.round(ref, 3)}, FE {signal} {np.round(fe, 3)}"
          f": {100 * rel:.2f} %")
    assert rel < 0.02


@pytest.mark.parametrize("signal", ["extension", "gauge"])
def test_fe_and_matched_springs_agree_on_fig12(pairs, signal):
    """Every sample of the three fig12 runs within 2 % of the standing force (measured,
    gauges: 0.57, 0.85, 1.70 % at k = 15, 10, 5 N/mm; pad distances 0.28, 0.57, 1.42 %; the
    readings' quantisation step is 0.28 % of it). The largest difference is in k = 5's
    transient after the loop closes, where the damping matters: with the prototype's slit
    damping on the matched springs instead of the FE plate's (see MATCHED) it was 2.3 %."""
    for k in (15, 10, 5):
        run = pairs[f"fig12_k{k}"]
        ref = np.linalg.norm(_standing("fig12", run["springs"]))
        rel = np.abs(_f(run[signal]) - _f(run["springs"])).max() / ref
        print(f"fig12 k = {k}: FE {signal} vs springs max |df| = {100 * rel:.2f} % of the "
              f"standing {ref:.2f} N")
        assert rel < 0.02


# --- the paper's criteria on the FE plant (gear friction on, gauges) ---------------------

@pytest.fixture(scope="module")
def fe_runs():
    out = {}
    for sc in (*load_scenario("fig12").variants(), load_scenario("fig13b"),
               load_scenario("fig13c_fe"), load_scenario("payload")):
        out[sc.name] = (sc, run_inprocess(dataclasses.replace(sc, plate="fe")))
    return out


def _rms_after_move(sc, res) -> float:
    fn = np.linalg.norm(_f(res), axis=1)
    return float(np.sqrt(np.mean(fn[res["time"] >= sc.move_time_s - 1e-9] ** 2)))


def test_fe_fig12_oscillatory_at_5_and_10_and_bounded(fe_runs):
    for k in (10, 5):
        assert worst_class(fig12_classes(*fe_runs[f"fig12_k{k}"])) == "oscillatory"
    for k in (15, 10, 5):
        f = _f(fe_runs[f"fig12_k{k}"][1])
        assert np.abs(f).max() < 3 * np.abs(f[:25]).max() + 1.0


def test_fe_fig12_at_15_what_holds(fe_runs):
    """The paper's k = 15 N/mm is non-oscillatory on the spring plant; on the FE plant two
    channels are, the third overshoots its settled value once by 13 % of the initial
    deviation (the limit is 10 %) and then alternates in the gearheads' dead band by
    +-0.35 N (springs: +-0.25 N), so it counts as oscillatory for 3 of 4 noise seeds
    (seed 9: non-oscillatory). What holds: the correction removes the standing force
    without growing swings, the overshoot stays below 20 %, the residual below 0.5 N."""
    sc, res = fe_runs["fig12_k15"]
    classes = fig12_classes(sc, res)
    assert classes.count("non-oscillatory") >= 2
    t, f = res["time"], _f(res)
    after = f[t >= sc.feedback_on_s - 1e-9]
    settled = after[len(after) * 3 // 4:].mean(axis=0)
    rel = (after - settled) / (after[0] - settled)
    assert rel.min() > -0.2
    tail = after[len(after) * 3 // 4:]
    assert np.abs(tail - settled).max() < 0.5
    assert np.abs(settled).max() < 0.2 * np.abs(after[0]).max()


def test_fe_fig13b_standing_and_fig13c_reduces_it(fe_runs):
    """As on the spring plant (tests/test_cosim.py): (b) leaves a standing internal force
    from the actuator errors, (c) the paper's law keeps 50-90 % of it (measured 65 %;
    springs 60 %)."""
    noise = PP.signal.noise_std
    b = _rms_after_move(*fe_runs["fig13b"])
    c = _rms_after_move(*fe_runs["fig13c_fe"])
    print(f"FE plate: fig13b {b:.3f} N, fig13c {c:.3f} N: {100 * c / b:.0f} %")
    assert b > 50 * noise
    assert 0.5 < c / b < 0.9


def test_fe_payload_2_5_kg_is_stable_at_k15(fe_runs):
    sc, res = fe_runs["payload"]
    pose = np.column_stack([res[n] for n in ("plant.x", "plant.y", "plant.z")])
    assert np.linalg.norm(pose[-1] - np.array(sc.target[:3])) < 0.01
    f = _f(res)
    assert np.all(np.isfinite(f)) and np.abs(f[-50:] - f[-50:].mean(axis=0)).max() < 0.5


def test_fig13c_fe_through_the_fmus_as_in_process(tmp_path):
    """The plant FMU carries the reduced bodies in its resources (the models package with
    models/params/plates/): fig13c_fe's first 0.4 s through the FMUs equals the in-process
    run to round-off."""
    from cosim.engine.run import ensure_fmus, run_scenario

    sc = dataclasses.replace(load_scenario("fig13c_fe"), end_time_s=0.4, move_time_s=0.4)
    ours = run_inprocess(sc)
    fmu = run_scenario(sc, tmp_path, ensure_fmus(), progress=False).series
    for col in ours.dtype.names:
        assert np.abs(ours[col] - fmu[col]).max() < 1e-9, col
    info = (tmp_path / sc.name / "run.json").read_text()
    assert '"fe_plate": true' in info
