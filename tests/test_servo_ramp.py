"""The servo's set-point ramped across each communication step (prototype.toml [servo]
setpoint_ramp, a first-order hold of the 20 ms commands): evaluated inside the solver, halfway
at mid-step, and the rotor tracking a ramp half a sample behind the held set-point's response.
The whole plant (models.plant.stepper), frictionless gearheads."""

import dataclasses

import exudyn as exu
import numpy as np
import pytest

from models.parameters import load_params
from models.plant.params import load_plant_params
from models.plant.stepper import PlantStepper

DT = 0.02  # [s] the paper's servo period
RATE = 0.05  # [rad/s] the ramp of joint 0's target


def _stepper(ramp: bool) -> PlantStepper:
    p0 = load_params()
    p = dataclasses.replace(p0, servo=dataclasses.replace(p0.servo, setpoint_ramp=ramp))
    pp = load_plant_params().replace("friction", formulation="bristle", forward_efficiency=1.0,
                                     backward_efficiency=1.0, coulomb=0.0, viscous=0.0)
    return PlantStepper(params=p, plant_params=pp)


def _track(s: PlantStepper, n: int) -> np.ndarray:
    q = s.targets.copy()
    out = []
    for _ in range(n):
        q[0] += RATE * DT
        s.set_targets(q)
        s.step(DT)
        out.append(s.encoder_angles()[0])
    return np.array(out)


def test_setpoint_halfway_at_mid_step():
    s = _stepper(True)
    o, sd = s.h.oServos[0], s.mbs.systemData
    jump = 0.01  # [rad]
    s.set_targets(s.targets + np.r_[jump, np.zeros(8)])
    s._ramp_restart(0.0, DT)  # what step() sets before its solver call
    force = []
    for frac in (0.0, 0.5, 1.0):
        sd.SetTime(frac * DT)  # the connector's symbolic force takes the solver's time
        force.append(s.mbs.GetObjectOutput(o, exu.OutputVariableType.Force))
    kp = s.p.servo.kp
    assert force[2] - force[0] == pytest.approx(-kp * jump, rel=1e-9)  # the whole jump
    assert force[1] - force[0] == pytest.approx(-0.5 * kp * jump, rel=1e-9)  # halfway
    s.step(DT)  # and the solver ends the step on the new set-point
    assert s._applied[0] == pytest.approx(s.h.q0[0] - s.h.offsets[0] + jump)


def test_ramp_tracks_half_a_sample_behind_the_held_setpoint():
    n = 24
    held, ramped = _track(_stepper(False), n), _track(_stepper(True), n)
    tail = slice(12, n)
    per_step = np.mean(np.diff(ramped)[tail.start - 1:])  # the rotor's steady advance
    assert per_step > 0.3 * RATE * DT  # it tracks
    # a staircase held over each sample leads the ramp by half a sample on average
    lead = np.mean(held[tail] - ramped[tail])
    assert lead == pytest.approx(0.5 * per_step, rel=0.05)


def test_ramp_with_the_pi_servo_is_refused():
    p0 = load_params()
    p = dataclasses.replace(p0, servo=dataclasses.replace(p0.servo, setpoint_ramp=True,
                                                          ki=5.0))
    with pytest.raises(ValueError, match="setpoint_ramp"):
        PlantStepper(params=p, plant_params=load_plant_params())


def test_a_step_after_a_restore_equals_the_original():
    """get_state / set_state with ramped servos: after the servos moved elsewhere and held
    there, a restored state steps as it did the first time (the model's ramps are set anew,
    not left at the later steps')."""
    s = _stepper(True)
    _track(s, 2)
    start = s.get_state()

    def hold(n: int) -> np.ndarray:
        out = []
        for _ in range(n):
            s.set_targets(s.targets)
            s.step(DT)
            out.append(s.encoder_angles())
        return np.array(out)

    first = hold(3)
    q = s.targets.copy()
    q[0] += 0.02  # elsewhere, then held there (the last step's ramp is flat)
    s.set_targets(q)
    s.step(DT)
    hold(2)
    s.set_state(start)
    assert np.abs(hold(3) - first).max() < 1e-9
