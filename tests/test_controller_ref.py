"""The shipped reference result (controller/Controller_ref.csv): still what the Python
reference gives, and reproduced by both FMUs through fmpy.simulate_fmu."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.util import read_csv, validate_result

from controller.build import ensure_controller_fmus
from controller.reference import (
    INPUT_CSV,
    REF_CSV,
    STOP_TIME,
    reference_input,
    reference_result,
)
from controller.variables import JOINT_OUTPUTS
from models.parameters import load_params

P = load_params()


def test_shipped_reference_is_current():
    sig = reference_input(P)
    shipped_in = read_csv(str(INPUT_CSV))
    for name in sig.dtype.names:
        np.testing.assert_array_equal(shipped_in[name], sig[name], err_msg=name)
    shipped = read_csv(str(REF_CSV))
    fresh = reference_result(P, sig)
    for name in fresh.dtype.names:
        np.testing.assert_allclose(shipped[name], fresh[name], rtol=0, atol=1e-15,
                                   err_msg=f"{name}: run `python -m fmus reference`")
    assert 0.2 < np.mean(shipped["status"] == 1) < 0.8  # the bound bites in part of it


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_fmu_reproduces_reference(version):
    fmu = ensure_controller_fmus()[version]
    ref = read_csv(str(REF_CSV))
    res = simulate_fmu(str(fmu), stop_time=STOP_TIME, step_size=P.controller.sample_period,
                       output_interval=P.controller.sample_period,
                       input=read_csv(str(INPUT_CSV)), output=[*JOINT_OUTPUTS, "status"])
    assert len(res) == len(ref)
    np.testing.assert_allclose(res["time"], ref["time"], atol=1e-12)
    for name in JOINT_OUTPUTS:
        np.testing.assert_allclose(res[name], ref[name], rtol=0, atol=1e-9, err_msg=name)
    np.testing.assert_array_equal(res["status"], ref["status"])
    assert validate_result(res, ref) == 0
