"""Gear-train friction: one drive on its bench (models.plant.drive_bench), the plant's own
gearhead. Efficiencies, self-locking and stick-slip as numbers, for both formulations
(plant.toml [friction] formulation: the stick-slip connector, the default, and the bristle
inside the solver): every criterion here is the law's, so both must meet it."""

import math

import numpy as np
import pytest

from models.plant.drive_bench import DriveBench
from models.plant.params import FORMULATIONS, load_plant_params

PP = load_plant_params()


@pytest.fixture(params=FORMULATIONS)
def pp(request):
    """The plant parameters with each friction formulation."""
    return PP.replace("friction", formulation=request.param)


def _smooth(level, t_ramp=0.5):
    """A load rising without a jerk (no ringing of the link on the gear) to ``level``."""
    return lambda t: level * (0.5 - 0.5 * math.cos(math.pi * min(t / t_ramp, 1.0)))


def _held_motion_deg(bench, load, hold=1.0):
    """Rotor motion [deg] during ``hold`` s after the load has been ramped on."""
    bench.run(0.6, load=_smooth(load))
    start = bench.rotor_angle()
    bench.run(hold)
    return math.degrees(abs(bench.rotor_angle() - start))


def test_breakaway_torque_follows_from_the_efficiency_and_stiction(pp):
    """The stiction r_s scales each stage's mesh friction: per stage the backward loss
    1 - eta_b^(1/n) grows r_s times, the static efficiency compounds over the n stages
    (bristle: n = gear_stages; stick-slip: its connector scales the whole train's level,
    n = 1, eta_s = 1 - r_s (1 - eta_b))."""
    fr = pp.friction
    n = fr.gear_stages if fr.formulation == "bristle" else 1
    eta_s = (1.0 - fr.static_ratio * (1.0 - fr.backward_efficiency ** (1.0 / n))) ** n
    assert fr.static_backward_efficiency() == pytest.approx(eta_s)
    assert 0.0 < eta_s < fr.backward_efficiency
    assert fr.static_efficiencies()[0] < fr.forward_efficiency
    one = pp.replace("friction", static_ratio=1.0).friction  # no stiction: the running values
    assert one.static_efficiencies() == pytest.approx((fr.forward_efficiency,
                                                       fr.backward_efficiency))
    assert fr.breakaway_backdrive_torque() == pytest.approx(fr.static_ratio * fr.coulomb / eta_s)
    locked = pp.replace("friction", backward_efficiency=-0.2).friction
    assert locked.breakaway_backdrive_torque() == math.inf


def test_an_unpowered_gearhead_holds_below_its_breakaway_torque_and_not_above(pp):
    lock = pp.friction.breakaway_backdrive_torque()
    assert _held_motion_deg(DriveBench(plant_params=pp, servo=False), 0.9 * lock) < 0.01
    assert _held_motion_deg(DriveBench(plant_params=pp, servo=False), 1.1 * lock) > 1.0


def test_a_self_locking_gearhead_holds_any_load(pp):
    pp = pp.replace("friction", backward_efficiency=-0.2)
    for load in (0.5, 2.6, -2.6):  # up to twice the peak torque, either way
        assert _held_motion_deg(DriveBench(plant_params=pp, servo=False), load) < 0.01


@pytest.mark.parametrize("step", [2e-3, 1e-3])
def test_forward_the_output_is_the_motor_torque_times_the_forward_efficiency(pp, step):
    """Lifting 0.6 N m at 1 rad/s (the stiction decayed): tau_out = eta_f (tau_m - tau_c -
    c_v w), within 2 %."""
    fr = pp.friction
    b = DriveBench(plant_params=pp, step=step)
    r = b.run(2.0, target=lambda t: 1.0 * t, load=lambda t: -0.6 * min(t / 0.1, 1.0))
    steady = r[:, 0] > 1.0
    out, motor = r[steady, 3].mean(), r[steady, 4].mean()
    assert out == pytest.approx(0.6, rel=1e-3)
    assert out == pytest.approx(fr.forward_efficiency * (motor - fr.coulomb - fr.viscous),
                                rel=0.02)
    assert out / motor == pytest.approx(fr.forward_efficiency, rel=0.1)


@pytest.mark.parametrize("step", [2e-3, 1e-3])
def test_backward_the_motor_holds_back_the_backward_efficiency_share(pp, step):
    """Lowering 0.6 N m at 1 rad/s: tau_m = eta_b tau_out - tau_c - c_v w, within 2 %."""
    fr = pp.friction
    b = DriveBench(plant_params=pp, step=step)
    r = b.run(2.0, target=lambda t: -1.0 * t, load=lambda t: -0.6 * min(t / 0.1, 1.0))
    steady = r[:, 0] > 1.0
    out, motor = r[steady, 3].mean(), r[steady, 4].mean()
    assert motor == pytest.approx(fr.backward_efficiency * out - fr.coulomb - fr.viscous,
                                  rel=0.02)


def test_friction_reverses_with_the_motion_without_chatter_and_independent_of_the_step(pp):
    """A 1 Hz sinusoid against 0.3 N m (on in 0.1 s): once the load is on, the friction
    torque changes sign once per reversal of the motion (4 in 2 s), never back and forth, and
    halving the 2 ms step changes neither it nor the motion."""
    runs = {}
    for step in (2e-3, 1e-3):
        b = DriveBench(plant_params=pp, step=step)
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


def test_one_switch_selects_the_formulation_and_the_plant_fmu_binds_it():
    """plant.toml [friction] formulation (default stick-slip) and the plant FMU's Boolean
    friction_in_solver; the stepper solves a communication step per sub-step only for
    stick-slip; a misspelt formulation or a non-Boolean is refused, naming the value."""
    from fmus.plant.variables import check_parameter, stepper_from_values, study_fields
    from models.errors import ParameterError
    from models.plant.friction import BristleFriction, StickSlipFriction
    from models.plant.params import plant_params_from_dict
    from models.schema import read_toml

    assert PP.friction.formulation == "stick-slip"
    default, bristle = stepper_from_values({}), stepper_from_values({"friction_in_solver": True})
    assert isinstance(default.friction, StickSlipFriction) and default.friction.between_sub_steps
    assert isinstance(bristle.friction, BristleFriction)
    assert not bristle.friction.between_sub_steps
    with pytest.raises(ValueError, match="friction_in_solver = 1 must be true or false"):
        check_parameter("friction_in_solver", 1)
    assert "friction_in_solver" in {f.key for f in study_fields()}  # a study may vary it
    data = read_toml(PP.source, what="plant parameter file")
    data["friction"]["formulation"] = "lugre"
    with pytest.raises(ParameterError, match="lugre"):
        plant_params_from_dict(data)


def test_the_bristle_parameters_do_not_touch_the_stick_slip_formulation():
    """gear_stages and the bristle's stiffness and damping apply to the bristle formulation
    only: the stick-slip drive runs bit for bit the same with other values."""
    other = PP.replace("friction", gear_stages=2, bristle_stiffness=1e4, bristle_damping=50.0)
    assert other.friction.breakaway_backdrive_torque() == PP.friction.breakaway_backdrive_torque()
    runs = [DriveBench(plant_params=pp).run(0.3, target=lambda t: 0.5 * t,
                                            load=lambda t: -0.3 * min(t / 0.1, 1.0))
            for pp in (PP, other)]
    assert np.array_equal(runs[0], runs[1])


def test_each_formulation_runs_at_its_own_newton_tolerance():
    """plant.toml [solver]: the bristle formulation's Newton tolerance
    (bristle_newton_relative_tolerance, chosen by bench/bench_friction_speed.py --settings)
    is the bristle plant's; the stick-slip drive runs bit for bit the same with another."""
    from models.plant.stepper import implicit_settings

    sv = PP.solver
    bristle = PP.replace("friction", formulation="bristle")
    assert implicit_settings(bristle, sv.internal_step).timeIntegration.newton \
        .relativeTolerance == sv.bristle_newton_relative_tolerance
    assert implicit_settings(PP.replace("friction", formulation="stick-slip"), sv.internal_step) \
        .timeIntegration.newton.relativeTolerance == sv.newton_relative_tolerance
    other = PP.replace("friction", formulation="stick-slip").replace(
        "solver", bristle_newton_relative_tolerance=1e-3)
    runs = [DriveBench(plant_params=pp).run(0.3, target=lambda t: 0.5 * t,
                                            load=lambda t: -0.3 * min(t / 0.1, 1.0))
            for pp in (PP.replace("friction", formulation="stick-slip"), other)]
    assert np.array_equal(runs[0], runs[1])
