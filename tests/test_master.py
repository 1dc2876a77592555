"""The co-simulation master against the exact discrete solution of a sampled loop."""

import math

import numpy as np
import pytest

from cosim.engine.master import Component, Connection, CosimError, Master

K, T, Y0, H_PLANT, M = 2.0, 0.05, 0.3, 0.005, 4  # controller period 20 ms = 4 plant steps


def reference(r, n, coupling):
    a = math.exp(-H_PLANT / T)
    y, u_held, out = Y0, 0.0, [Y0]
    for k in range(n):
        t = k * H_PLANT
        if coupling == "gauss-seidel":
            if k % M == 0:
                u_held = K * (r(t) - y)
            u = u_held
        else:  # everything, the input signal too, is seen one grid step late
            u = u_held
            if k % M == 0:
                u_held = K * (r(max(t - H_PLANT, 0.0)) - y)
        y = a * y + (1 - a) * u
        out.append(y)
    return np.array(out)


def system(fmus, coupling, **kw):
    comps = [Component("ctrl", fmus["sampler"], M * H_PLANT, {"K": K}),
             Component("plant", fmus["lag"], H_PLANT, {"T": T, "y0": Y0, **kw})]
    cons = [Connection("inputs.r", "ctrl.r"), Connection("plant.y", "ctrl.y"),
            Connection("ctrl.u", "plant.u")]
    return Master(comps, cons, coupling=coupling)


@pytest.mark.parametrize("coupling", ["gauss-seidel", "jacobi"])
def test_multirate_loop_matches_the_exact_discrete_solution(test_fmus, coupling):
    r = lambda t: 1.0 if t >= 0.04 else 0.0  # noqa: E731
    res = system(test_fmus, coupling).run(0.4, inputs={"r": r}, record=["plant.y", "ctrl.u"])
    assert res["time"][-1] == pytest.approx(0.4)
    assert np.abs(res["plant.y"] - reference(r, 80, coupling)).max() < 1e-12


def test_jacobi_is_one_sample_behind_gauss_seidel(test_fmus):
    r = lambda t: 1.0  # noqa: E731
    gs = system(test_fmus, "gauss-seidel").run(0.2, {"r": r}, ["ctrl.u", "plant.u"])
    ja = system(test_fmus, "jacobi").run(0.2, {"r": r}, ["ctrl.u", "plant.u"])
    # the plant's first sample period sees the controller's output in GS, its start value in J
    assert gs["plant.u"][1] == pytest.approx(K * (1 - Y0)) and ja["plant.u"][1] == 0.0
    assert ja["plant.u"][M + 1] == pytest.approx(K * (1 - Y0))


def test_a_failing_component_keeps_what_was_recorded(test_fmus):
    master = system(test_fmus, "gauss-seidel", fail_above=0.6)
    with pytest.raises(CosimError, match=r"component 'plant' at t = 0\.\d+ s: doStep failed") as e:
        master.run(1.0, {"r": lambda t: 1.0}, ["plant.y"])
    part = e.value.partial
    assert 1 < len(part) < 200 and part["plant.y"].max() <= 0.6
    assert part["time"][-1] == pytest.approx(len(part) * H_PLANT - H_PLANT)


def test_bad_systems_are_refused_before_running(test_fmus, tmp_path):
    with pytest.raises(CosimError, match="FMU file .*missing.fmu does not exist"):
        Master([Component("x", tmp_path / "missing.fmu", 0.01)], []).run(0.1)
    with pytest.raises(ValueError, match=r"step 0.003 s is not a multiple of the grid step"):
        Master([Component("a", test_fmus["lag"], 0.002),
                Component("b", test_fmus["lag"], 0.003)], []).run(0.012)
    with pytest.raises(ValueError, match="unknown component in 'ghost.y'"):
        Master([Component("a", test_fmus["lag"], 0.01)], [Connection("ghost.y", "a.u")])
    with pytest.raises(CosimError, match="component 'plant' has no variable 'nope'"):
        system(test_fmus, "jacobi").run(0.02, {"r": lambda t: 0.0}, record=["plant.nope"])
    with pytest.raises(ValueError, match="inputs.r -> ctrl.r: no input function 'r' given"):
        system(test_fmus, "jacobi").run(0.02)
    with pytest.raises(ValueError, match="coupling 'magic' must be one of"):
        Master([], [], coupling="magic")


@pytest.mark.parametrize("what,function,variable", [
    ("fail_set_at", "fmi2SetReal", "u"),   # the master sets fault.u from plant.y
    ("fail_get_at", "fmi2GetReal", "y"),   # the master reads fault.y for the record
])
def test_a_failing_get_or_set_mid_run_names_everything_and_keeps_the_record(
        test_fmus, what, function, variable):
    comps = [Component("ctrl", test_fmus["sampler"], M * H_PLANT, {"K": K}),
             Component("plant", test_fmus["lag"], H_PLANT, {"T": T, "y0": Y0}),
             Component("fault", test_fmus["faulty"], H_PLANT, {what: 0.1})]
    cons = [Connection("inputs.r", "ctrl.r"), Connection("plant.y", "ctrl.y"),
            Connection("ctrl.u", "plant.u"), Connection("plant.y", "fault.u")]
    master = Master(comps, cons)
    with pytest.raises(CosimError) as e:
        master.run(0.4, {"r": lambda t: 1.0}, ["plant.y", "fault.y"])
    msg = str(e.value)
    assert f"component 'fault' at t = 0.1 s: {function} of {variable} failed" in msg, msg
    assert e.value.time == pytest.approx(0.1)
    part = e.value.partial  # every row recorded before the failing call, none made up
    assert part["time"][-1] == pytest.approx(0.1 if what == "fail_set_at" else 0.095)
    assert np.all(np.diff(part["plant.y"]) > 0)  # real values, not zeros
