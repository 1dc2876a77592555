"""The SSP handoff file: standard (schema, fmpy's own SSP simulation) and complete (round trip)."""

import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd

from cosim.engine.master import Component, Connection, Master
from cosim.engine.ssp import cleanup, read_ssp, ssp_parameter_set, write_ssp

K, T, Y0 = 2.0, 0.05, 0.3  # the loop of test_master

H = 0.005


def _system(fmus, ctrl_step=H):
    comps = [Component("ctrl", fmus["sampler"], ctrl_step, {"K": K}),
             Component("plant", fmus["lag"], H, {"T": T, "y0": Y0})]
    cons = [Connection("inputs.r", "ctrl.r"), Connection("plant.y", "ctrl.y"),
            Connection("ctrl.u", "plant.u")]
    return comps, cons


def r(t):
    return 1.0 if t >= 0.04 else 0.2


def test_package_validates_and_round_trips(test_fmus, tmp_path):
    comps, cons = _system(test_fmus, ctrl_step=4 * H)
    path = write_ssp(tmp_path / "loop.ssp", "loop", comps, cons, coupling="gauss-seidel",
                     stop_time=0.4)
    ssd = read_ssd(str(path), validate=True)  # raises on any schema violation
    assert [c.name for c in ssd.system.elements] == ["ctrl", "plant"]
    back = read_ssp(path)
    try:
        assert back.coupling == "gauss-seidel" and back.stop_time == 0.4 and back.inputs == ["r"]
        assert back.connections == cons
        assert [(c.name, c.step, dict(c.parameters)) for c in back.components] == \
            [(c.name, c.step, dict(c.parameters)) for c in comps]
        # and the package runs in our master exactly as the system it was written from
        rec = ["plant.y"]
        direct = Master(comps, cons).run(0.4, {"r": r}, rec)
        packaged = Master(back.components, back.connections, back.coupling).run(0.4, {"r": r}, rec)
        assert np.array_equal(direct["plant.y"], packaged["plant.y"])
    finally:
        cleanup(back)


def test_master_in_jacobi_equals_fmpy_ssp_simulation(test_fmus, tmp_path):
    comps, cons = _system(test_fmus)
    path = write_ssp(tmp_path / "loop.ssp", "loop", comps, cons, coupling="jacobi")
    n = 60
    theirs = simulate_ssp(str(path), stop_time=n * H - H / 2, step_size=H,
                          parameter_set=ssp_parameter_set(path), input={"r": r})
    back = read_ssp(path)
    try:
        ours = Master(back.components, back.connections, "jacobi", initial="zero").run(
            n * H, {"r": r}, ["plant.y", "ctrl.u"])
    finally:
        cleanup(back)
    # fmpy labels a row with the step's start time and stores the values after the step
    assert len(theirs) == n
    assert np.abs(theirs["time"] + H - ours["time"][1:]).max() < 1e-12
    assert np.abs(theirs["plant.y"] - ours["plant.y"][1:]).max() < 1e-9
    assert np.abs(theirs["ctrl.u"] - ours["ctrl.u"][1:]).max() < 1e-9
    assert np.ptp(ours["plant.y"]) > 0.1  # the loop really moved


def test_missing_package_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="SSP package .*nope.ssp does not exist"):
        read_ssp(tmp_path / "nope.ssp")
