"""Gear-train friction: one drive on its bench (models.plant.drive_bench), the plant's own
gearhead. Efficiencies, self-locking and stick-slip as numbers."""

import math

import numpy as np
import pytest

from models.plant.drive_bench import DriveBench
from models.plant.params import load_plant_params

PP = load_plant_params()
FR = PP.friction


def _smooth(level, t_ramp=0.5):
    """A load rising without a jerk (no ringing of the link on the gear) to ``level``."""
    return lambda t: level * (0.5 - 0.5 * math.cos(math.pi * min(t / t_ramp, 1.0)))


def _held_motion_deg(bench, load, hold=1.0):
    """Rotor motion [deg] during ``hold`` s after the load has been ramped on."""
    bench.run(0.6, load=_smooth(load))
    start = bench.rotor_angle()
    bench.run(hold)
    return math.degrees(abs(bench.rotor_angle() - start))


def test_breakaway_torque_follows_from_the_efficiency_and_stiction():
    """The stiction r_s scales each stage's mesh friction: per stage the backward loss
    1 - eta_b^(1/n) grows r_s times, the static efficiency compounds over the n stages."""
    n = FR.gear_stages
    eta_s = (1.0 - FR.static_ratio * (1.0 - FR.backward_efficiency ** (1.0 / n))) ** n
    assert FR.static_backward_efficiency() == pytest.approx(eta_s)
    assert 0.0 < eta_s < FR.backward_efficiency
    assert FR.static_efficiencies()[0] < FR.forward_efficiency
    one = PP.replace("friction", static_ratio=1.0).friction  # no stiction: the running values
    assert one.static_efficiencies() == pytest.approx((FR.forward_efficiency,
                                                       FR.backward_efficiency))
    assert FR.breakaway_backdrive_torque() == pytest.approx(FR.static_ratio * FR.coulomb / eta_s)
    locked = PP.replace("friction", backward_efficiency=-0.2).friction
    assert locked.breakaway_backdrive_torque() == math.inf


def test_an_unpowered_gearhead_holds_below_its_breakaway_torque_and_not_above():
    lock = FR.breakaway_backdrive_torque()
    assert _held_motion_deg(DriveBench(servo=False), 0.9 * lock) < 0.01
    assert _held_motion_deg(DriveBench(servo=False), 1.1 * lock) > 1.0


def test_a_self_locking_gearhead_holds_any_load():
    pp = PP.replace("friction", backward_efficiency=-0.2)
    for load in (0.5, 2.6, -2.6):  # up to twice the peak torque, either way
        assert _held_motion_deg(DriveBench(plant_params=pp, servo=False), load) < 0.01


@pytest.mark.parametrize("step", [2e-3, 1e-3])
def test_forward_the_output_is_the_motor_torque_times_the_forward_efficiency(step):
    """Lifting 0.6 N m at 1 rad/s (the stiction decayed): tau_out = eta_f (tau_m - tau_c -
    c_v w), within 2 %."""
    b = DriveBench(step=step)
    r = b.run(2.0, target=lambda t: 1.0 * t, load=lambda t: -0.6 * min(t / 0.1, 1.0))
    steady = r[:, 0] > 1.0
    out, motor = r[steady, 3].mean(), r[steady, 4].mean()
    assert out == pytest.approx(0.6, rel=1e-3)
    assert out == pytest.approx(FR.forward_efficiency * (motor - FR.coulomb - FR.viscous),
                                rel=0.02)
    assert out / motor == pytest.approx(FR.forward_efficiency, rel=0.1)


@pytest.mark.parametrize("step", [2e-3, 1e-3])
def test_backward_the_motor_holds_back_the_backward_efficiency_share(step):
    """Lowering 0.6 N m at 1 rad/s: tau_m = eta_b tau_out - tau_c - c_v w, within 2 %."""
    b = DriveBench(step=step)
    r = b.run(2.0, target=lambda t: -1.0 * t, load=lambda t: -0.6 * min(t / 0.1, 1.0))
    steady = r[:, 0] > 1.0
    out, motor = r[steady, 3].mean(), r[steady, 4].mean()
    assert motor == pytest.approx(FR.backward_efficiency * out - FR.coulomb - FR.viscous,
                                  rel=0.02)


def test_friction_reverses_with_the_motion_without_chatter_and_independent_of_the_step():
    """A 1 Hz sinusoid against 0.3 N m (on in 0.1 s): once the load is on, the friction
    torque changes sign once per reversal of the motion (4 in 2 s), never back and forth, and
    halving the 2 ms step changes neither it nor the motion."""
    runs = {}
    for step in (2e-3, 1e-3):
        b = DriveBench(step=step)
        runs[step] = b.run(2.0, target=lambda t: 0.05 * math.sin(2 * math.pi * t),
                           load=lambda t: -0.3 * min(t / 0.1, 1.0))
    for r in runs.values():
        f = r[r[:, 0] > 0.15, 5]
        big = f[np.abs(f) > 0.02]
        assert np.count_nonzero(np.diff(np.sign(big))) == 4
    coarse, fine = runs[2e-3], runs[1e-3][1::2]
    assert np.abs(coarse[:, 1] - fine[:, 1]).max() < 0.005 * 0.05  # 0.5 % of the amplitude
    rms = np.sqrt(np.mean((coarse[:, 5] - fine[:, 5]) ** 2))
    assert rms < 0.05 * np.abs(coarse[:, 5]).max()
