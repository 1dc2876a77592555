"""Outputs in Initialization Mode (FMI lets a host read the initial unknowns there): the C
FMUs give the values ExitInitializationMode will give, from the parameters and inputs set so
far, not 0.0; the plant's are its start (the plant built from the parameters set so far; both
forms, FMI 2 and 3: also tests/test_plant_standalone.py)."""

from __future__ import annotations

import numpy as np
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


@pytest.mark.parametrize("form", ["slim", "standalone"])
def test_the_plants_outputs_in_initialization_mode_are_its_start_measurement(form, tmp_path):
    """fmpy's low-level API, as a host that passes initial unknowns on (ecos, our master):
    read in Initialization Mode, the plant's internal forces are the sensor's reading at
    the start pose (the plant built from the parameters set so far), not 0.0."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    from fmus.plant import variables as table
    from fmus.plant.build import ensure_plant_fmu
    from fmus.plant.standalone.build import ensure_standalone_plant_fmu

    fmu = ensure_plant_fmu() if form == "slim" else ensure_standalone_plant_fmu()
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    forces = [vr[n] for n in ("f_i1", "f_i2", "f_i3")]
    expected = table.stepper_from_values({"z0_m": 0.09}).internal_forces()
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu), str(tmp_path / "fmu")),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="init")
    s.instantiate()
    try:
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.setReal([vr["z0_m"]], [0.09])
        during = s.getReal(forces)
        s.exitInitializationMode()
        after = s.getReal(forces)
        s.terminate()
    finally:
        s.freeInstance()
    assert min(abs(f) for f in during) > 1.0, during  # not the 0.0 of a plant not built
    assert during == after
    assert np.abs(np.array(during) - expected).max() < 1e-12
