"""Mechanical joint stops of the plant (plant.toml [stops], ranges from prototype.toml
[joint_limits]): inert inside the range, a penalty spring beyond it, and what they are for:
the non-redundant plant released at the Fig 2(a) singular pose under a payload stays above
its base instead of falling through into another assembly mode."""

from __future__ import annotations

import dataclasses
import tomllib

import exudyn.itemInterface as ei
import numpy as np
import pytest

from models.errors import ParameterError
from models.geometry import singular_pose
from models.kinematics import inverse_kinematics
from models.parameters import load_params
from models.plant import joint_ranges
from models.plant.params import DEFAULT_PLANT_PARAMS, load_plant_params, plant_params_from_dict
from models.plant.stepper import PlantStepper

P = load_params()
# free hinges (no gearheads on the unpowered swings): the passive swings must be pushed and
# fall onto their stops; with the gearheads' friction the non-redundant plate is held at the
# singular pose for about 2 s (tests/test_cosim.py's Fig 13(a))
FREE = load_plant_params().without_friction().replace("friction",
                                                     swing_gearheads_unpowered=False)
# the free swings' stop moved to the range's end (-60 - 25 = -85 deg): the release falls far
PP = FREE.replace("stops", free_swing_stop_past_singular=np.radians(25.0))
PP_OFF = PP.replace("stops", stiffness=0.0, damping=0.0)
RANGES = joint_ranges(P)


def _beyond(q: np.ndarray) -> np.ndarray:
    """How far (9,) [rad] each joint is outside its range (negative: inside)."""
    return np.maximum(RANGES[:, 0] - q, q - RANGES[:, 1])


def test_ranges_are_the_prototype_joint_limits_in_joint_order():
    lim = P.joint_limits
    assert RANGES[0].tolist() == [lim.motor1_min, lim.motor1_max]
    assert RANGES[5].tolist() == [lim.motor2_min, lim.motor2_max]
    assert RANGES[8].tolist() == [lim.swing_min, lim.swing_max]


def test_inside_the_ranges_the_stops_change_nothing():
    """A motion with every error source on that never reaches a stop: same outputs to 1e-12
    as a plant built without stop objects."""
    amp = np.radians(3.0) * np.array([1, -1, 1, -1, 1, -1, 0.5, 0.5, 0.5])
    runs = []
    for pp in (PP, PP_OFF):
        st = PlantStepper(P, pp, payload_mass=1.0)
        q0, out, margin = st.targets.copy(), [], np.inf
        for _ in range(40):
            st.set_targets(q0 + amp * np.sin(2 * np.pi * 1.0 * st.time))
            st.step(0.02)
            margin = min(margin, -_beyond(st.joint_angles()).max())
            out.append(np.concatenate([st.joint_angles(), st.encoder_angles(), st.pose(),
                                       st.joint_torques(), st.internal_forces(),
                                       st.internal_forces(measured=False)]))
        runs.append((len(st.h.oStops), margin, np.array(out)))
    (n_on, margin, a), (n_off, _, b) = runs
    assert (n_on, n_off) == (9, 0)
    assert margin > np.radians(5.0)  # never near a stop
    assert np.abs(a - b).max() < 1e-12


def _pushed_swing(side: str, torque: float, pp, t_end: float):
    """Non-redundant plant (no gravity, no errors), the swing range's min (or max) moved to
    phi_1's assembly angle, a torque [N m] on phi_1 pushing it out of the range. The plate is
    tilted so that phi_2, phi_3 stay inside: eta = 15 deg, phi = (-44.9, -31.7, -31.7) deg
    for the min, eta = -15 deg, phi = (-29.9, -39.0, -39.0) deg for the max."""
    eta = np.radians(15.0 if side == "min" else -15.0)
    pose = np.array([0.0, 0.0, P.geometry.nominal_height, 0.0, eta, 0.0])
    phi0 = inverse_kinematics(P, pose)[6]
    lim = dataclasses.replace(P.joint_limits, **{f"swing_{side}": float(phi0)})
    p = dataclasses.replace(P, joint_limits=lim)
    st = PlantStepper(p, pp.without_errors(), redundant=False, pose=pose, gravity=False,
                      offsets=np.zeros(9))
    m = st.mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=st.h.nKT[0], coordinate=0))
    st.mbs.AddLoad(ei.LoadCoordinate(markerNumber=m, load=torque))
    st.mbs.Assemble()
    st.solver.InitializeSolver(st.mbs, st.ss)
    st.step(t_end)
    return st, st.joint_angles()[6] - phi0


@pytest.mark.parametrize("side, torque", [("min", -0.5), ("max", 0.5)])
def test_static_penetration_of_a_passive_swing_is_load_over_the_parallel_stiffness(side,
                                                                                   torque):
    """Beyond the limit the stop acts in parallel with what the rest of the mechanism
    contributes at phi_1 (K_m, measured with the stops off under 1 % of the load):
    penetration = load / (k_s + K_m) within 1 %; the stop's torque is k_s x the penetration
    and pushes back; the other stops stay inert."""
    st, dphi = _pushed_swing(side, torque, PP, 1.0)
    _, dphi_free = _pushed_swing(side, 0.01 * torque, PP_OFF, 1.5)
    k_s, k_m = PP.stops.stiffness, 0.01 * torque / dphi_free
    print(f"{side}: K_m {k_m:.2f} N m/rad, penetration {np.degrees(dphi):.5f} deg, "
          f"load / (k_s + K_m) {np.degrees(torque / (k_s + k_m)):.5f} deg, stop torque "
          f"{st.stop_torques()[6]:.5f} N m")
    assert 0.0 < k_m < 0.2 * k_s  # the stop, not the mechanism, carries the load
    assert dphi == pytest.approx(torque / (k_s + k_m), rel=0.01)
    assert st.stop_torques()[6] == pytest.approx(-k_s * dphi, rel=1e-6)
    assert np.abs(st.stop_torques()[[0, 1, 2, 3, 4, 5, 7, 8]]).max() == 0.0


def _singular_release(pp, t_end=3.0):
    """Non-redundant, 1 kg payload, gravity, servos holding the singular pose's joints:
    lowest plate-centre and pad height [m], largest excursion beyond a range [rad]."""
    st = PlantStepper(P, pp, redundant=False, pose=singular_pose(P.geometry),
                      payload_mass=1.0)
    z_min, beyond = np.inf, -np.inf
    while st.time < t_end - 1e-9:
        st.step(0.01)
        z_min = min(z_min, st.pose()[2], st.input_points()[:, 2].min())
        beyond = max(beyond, _beyond(st.joint_angles()).max())
    return st, z_min, beyond


def test_nonredundant_plant_released_at_the_singularity_stays_above_the_base():
    """Gravity turns the plate about A2-A3 (uncontrolled there) until phi_1 meets its -85 deg
    stop; it rests on it, above the base, within the ranges by less than 1 deg."""
    st, z_min, beyond = _singular_release(PP)
    print(f"lowest z {z_min * 1e3:.1f} mm, worst excursion {np.degrees(beyond):.3f} deg, "
          f"phi_1 {np.degrees(st.joint_angles()[6]):.2f} deg, stop torques "
          f"{np.round(st.stop_torques(), 3)}")
    assert z_min > 0.0
    assert beyond < np.radians(1.0)
    assert st.stop_torques()[6] > 0.0  # resting on the phi_1 minimum


def test_a_free_swing_rests_on_its_stop_just_past_the_singular_angle():
    """The non-redundant rig with free hinges (plant.toml [stops]
    free_swing_stop_past_singular_deg): released at the Fig 2(a) singular pose (phi_1 = -60
    deg) the plate tips onto the phi_1 stop that far below and rests there, near the
    singular tilt: Fig 13(a)'s start."""
    past = FREE.stops.free_swing_stop_past_singular
    st, z_min, _ = _singular_release(FREE, t_end=0.5)
    phi1 = st.joint_angles()[6]
    stop = -(0.5 * np.pi - P.geometry.singular_eta) - past
    print(f"phi_1 {np.degrees(phi1):.3f} deg, stop {np.degrees(stop):.3f} deg, eta "
          f"{np.degrees(st.pose()[4]):.3f} deg")
    assert st.stop_torques()[6] > 0.0  # on it
    assert abs(phi1 - stop) < np.radians(0.2)  # the stop's penetration under the load
    # near singular: the legs' servos (no gear friction here) give a little (28.4 deg)
    assert abs(st.pose()[4] - P.geometry.singular_eta) < np.radians(2.0)
    assert z_min > 0.0


def test_the_stop_pushes_and_never_pulls_through_the_bounces():
    """The plate's first 0.25 s on the phi_1 stop, every internal step: it bounces (contact
    starts and ends several times) and the stop torque on the link is never negative
    (a damper acting while the link separates would pull it back)."""
    st = PlantStepper(P, PP, redundant=False, pose=singular_pose(P.geometry), payload_mass=1.0)
    tau = []
    while st.time < 0.25 - 1e-9:
        st.step(st.dt)
        tau.append(st.stop_torques()[6])
    tau = np.array(tau)
    contact = tau > 0.0
    print(f"peak {tau.max():.3f} N m, min {tau.min():.2e} N m, contacts started "
          f"{np.count_nonzero(contact[1:] & ~contact[:-1])}")
    assert np.count_nonzero(contact[1:] & ~contact[:-1]) >= 3
    assert tau.max() > 1.0
    assert tau.min() >= 0.0


def test_without_stops_the_same_release_falls_through_the_base():
    """Why the stops exist: the same run without them ends below the base (z < 0)."""
    _, z_min, beyond = _singular_release(PP_OFF, t_end=1.0)
    assert z_min < 0.0
    assert beyond > np.radians(10.0)


def test_stop_parameters_are_refused_out_of_range_or_missing():
    data = tomllib.loads(DEFAULT_PLANT_PARAMS.read_text())
    data["stops"]["stop_stiffness_nm_per_rad"] = -5.0
    with pytest.raises(ParameterError, match=r"\[stops\] stop_stiffness_nm_per_rad = -5.0 is "
                                             r"out of range; allowed \[0, 100000\]"):
        plant_params_from_dict(data)
    data["stops"]["stop_stiffness_nm_per_rad"] = 1000.0
    del data["stops"]["stop_damping_nms_per_rad"]
    with pytest.raises(ParameterError, match=r"missing key \[stops\] stop_damping_nms_per_rad"):
        plant_params_from_dict(data)
