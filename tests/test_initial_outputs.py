"""Outputs in Initialization Mode (FMI lets a host read the initial unknowns there): the C
FMUs give the values ExitInitializationMode will give, from the parameters and inputs set so
far, not 0.0. (The plant's outputs there are still 0.0: made right, they change what ecos,
which passes outputs on in initialization mode, computes for the controller's first sample,
against our master and the FMU container, which do not: fmus/plant/README.md.)"""

from __future__ import annotations

import pytest

from fmus.build import ensure_fmus
from fmus.slave import OK, FMUSlave


@pytest.mark.parametrize("key", ["fmi2", "fmi3", "trajectory_fmi2", "trajectory_fmi3"])
def test_outputs_in_initialization_mode_are_those_after_it(key):
    fmu = ensure_fmus(plant=())[key]
    with FMUSlave(fmu, "init") as s:
        outputs = [v.name for v in s.md.modelVariables if v.causality == "output"]
        assert s.enter_initialization() == OK
        if "f_i1" in s.vr:  # the controller: the plant's first sample at the start pose
            assert s.set(f_i1=-3.768, f_i2=-3.9, f_i3=-3.6) == OK
        else:  # the trajectory source: its start pose
            assert s.set(z_start=0.09, z_end=0.09, eta_start=0.1, eta_end=0.1) == OK
        during = dict(zip(outputs, s.get(*outputs), strict=True))
        assert s.exit_initialization() == OK
        after = dict(zip(outputs, s.get(*outputs), strict=True))
    assert during == after
    if "theta_11_target" in during:
        assert abs(during["theta_11_target"] - 2.57) < 0.05  # the start pose's joint
    else:
        assert during["z_target"] == 0.09 and during["eta_target"] == 0.1
