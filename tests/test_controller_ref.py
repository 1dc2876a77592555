"""The shipped reference results (controller/Controller_ref.csv for the proportional law,
Controller_accumulating_ref.csv for the accumulating law): still what the Python reference
gives, and reproduced by both FMUs through fmpy.simulate_fmu."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.util import read_csv, validate_result

from controller.build import ensure_controller_fmus
from controller.reference import (
    INPUT_CSV,
    REFS,
    STOP_TIME,
    reference_input,
    reference_result,
)
from controller.variables import JOINT_OUTPUTS, LAW_CODES
from models.parameters import load_params

P = load_params()


@pytest.mark.parametrize("law", list(REFS))
def test_shipped_reference_is_current(law):
    sig = reference_input(P)
    shipped_in = read_csv(str(INPUT_CSV))
    for name in sig.dtype.names:
        np.testing.assert_array_equal(shipped_in[name], sig[name], err_msg=name)
    shipped = read_csv(str(REFS[law]))
    fresh = reference_result(P, sig, law)
    for name in fresh.dtype.names:
        np.testing.assert_allclose(shipped[name], fresh[name], rtol=0, atol=1e-15,
                                   err_msg=f"{name}: run `python -m fmus reference`")
    # the bound bites in part of it (the accumulating law's sum of the 60 N swing nearly
    # all the time once it has summed a few samples)
    lo, hi = (0.2, 0.8) if law == "proportional" else (0.5, 0.99)
    assert lo < np.mean(shipped["status"] == 1) < hi


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
@pytest.mark.parametrize("law", list(REFS))
def test_fmu_reproduces_reference(version, law):
    fmu = ensure_controller_fmus()[version]
    ref = read_csv(str(REFS[law]))
    res = simulate_fmu(str(fmu), stop_time=STOP_TIME, step_size=P.controller.sample_period,
                       output_interval=P.controller.sample_period,
                       start_values={"law": LAW_CODES[law]},
                       input=read_csv(str(INPUT_CSV)), output=[*JOINT_OUTPUTS, "status"])
    assert len(res) == len(ref)
    np.testing.assert_allclose(res["time"], ref["time"], atol=1e-12)
    for name in JOINT_OUTPUTS:
        np.testing.assert_allclose(res[name], ref[name], rtol=0, atol=1e-9, err_msg=name)
    np.testing.assert_array_equal(res["status"], ref["status"])
    assert validate_result(res, ref) == 0
