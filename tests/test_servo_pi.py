"""The servo's integral action on the motor side (prototype.toml [servo] ki_nm_per_rad_s): a
held joint under a constant load keeps a kp-sized error with the PD servo and none with the
integral, and a saturated move does not wind the integral up. One frictionless drive on the
bench (models.plant.drive_bench), the plant's own add_gearhead."""

import dataclasses

import exudyn as exu
import numpy as np
import pytest

from models.parameters import load_params
from models.plant.builder import motor_torque_limit
from models.plant.drive_bench import DriveBench
from models.plant.params import load_plant_params

KP, KD = 20.0, 4.0


def _bench(ki: float) -> DriveBench:
    p0 = load_params()
    p = dataclasses.replace(p0, servo=dataclasses.replace(p0.servo, kp=KP, kd=KD, ki=ki))
    pp = load_plant_params().replace("friction", formulation="bristle", forward_efficiency=1.0,
                                     backward_efficiency=1.0, coulomb=0.0, viscous=0.0)
    return DriveBench(params=p, plant_params=pp)


def _integral(b: DriveBench) -> float:
    return float(b.mbs.GetNodeOutput(b.h.nServoStates[0][1], exu.OutputVariableType.Coordinates))


@pytest.mark.parametrize("ki", [0.0, 200.0])
def test_steady_error_under_load(ki):
    load = 0.5  # [N m] on the link, below the motor's limit
    b = _bench(ki)
    b.set_load(load)
    r = b.run(3.0)
    error = r[-1, 1]  # the rotor's angle from its set-point 0 [rad]
    assert r[-1, 4] == pytest.approx(-load, rel=1e-3)  # the servo carries the load
    if ki == 0.0:
        assert abs(error) == pytest.approx(load / KP, rel=0.01)  # kp-sized
    else:
        assert abs(error) < 1e-3 * load / KP  # the integral removes it
        assert _integral(b) == pytest.approx(load, rel=1e-2)  # it carries the load


def test_saturated_move_does_not_wind_up():
    b = _bench(200.0)
    tmax = motor_torque_limit(b.p, b.pp)
    b.set_target(20.0)  # [rad] at the rotor: seconds at the torque limit
    peak = 0.0
    rows = []
    for _ in range(30):
        rows.append(b.run(0.1))
        peak = max(peak, abs(_integral(b)))
    r = np.vstack(rows)
    assert np.mean(np.abs(r[:, 4]) >= tmax * (1 - 1e-9)) > 0.3  # it did saturate
    assert peak <= 1.01 * tmax  # the integral held at the limit, not wound up
    pd = _bench(0.0)
    pd.set_target(20.0)
    r_pd = pd.run(3.0)
    # no windup overshoot: past the target by at most 10 % of the step more than the PD servo
    assert r[:, 1].max() - 20.0 < r_pd[:, 1].max() - 20.0 + 2.0
    assert abs(r[-1, 1] - 20.0) < 0.05 * 20.0


def test_vanishing_integral_is_the_pd_servo():
    """The PI servo's own coordinates (set-point, integral) change nothing else: with ki -> 0
    the drive follows a moving set-point under a moving load as the PD servo does."""
    rows = []
    for ki in (0.0, 1e-9):
        b = _bench(ki)
        rows.append(b.run(0.5, target=lambda t: 0.05 * np.sin(6 * t),
                          load=lambda t: 0.3 * np.sin(3 * t)))
    assert np.abs(rows[1][:, 1] - rows[0][:, 1]).max() < 1e-5 * 0.05  # rotor [rad]
    assert np.abs(rows[1][:, 4] - rows[0][:, 4]).max() < 1e-4 * 0.3  # motor torque [N m]
