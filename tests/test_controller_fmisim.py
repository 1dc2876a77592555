"""An independent importer: the Rust fmi-sim (crates.io) runs both controller FMUs on the same
input CSV as fmpy.simulate_fmu; the outputs must agree to 1e-12.

Skipped only when fmi-sim is not installed (``cargo install fmi-sim``, needs libclang-dev)."""

from __future__ import annotations

import csv
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.util import write_csv

from controller.build import ensure_controller_fmus
from controller.variables import FORCE_INPUTS, JOINT_OUTPUTS, POSE_INPUTS
from fmus.hosts import fmi_sim
from models.parameters import load_params

P = load_params()
H = 0.005  # communication step: four per controller sample
STOP = 1.0


FMI_SIM = fmi_sim()
pytestmark = pytest.mark.skipif(
    FMI_SIM is None, reason="fmi-sim is not installed (apt-get install -y libclang-dev; "
                            "cargo install fmi-sim)")


def input_signal() -> np.ndarray:
    """A row at every communication point, so that linear interpolation changes nothing."""
    t = np.round(np.arange(0.0, STOP + H / 2, H), 12)
    rng = np.random.default_rng(11)
    n = len(t)
    cols = {"time": t,
            "x_target": 0.02 * np.sin(2 * np.pi * t), "y_target": 0.015 * np.cos(3 * t),
            "z_target": P.geometry.nominal_height + 0.01 * np.sin(5 * t),
            "xi_target": np.radians(8) * np.sin(4 * t), "eta_target": np.radians(10) * t,
            "zeta_target": np.radians(-6) * np.sin(7 * t)}
    for name in FORCE_INPUTS:
        cols[name] = rng.uniform(-20.0, 20.0, n)
    dtype = [(k, float) for k in ("time", *POSE_INPUTS, *FORCE_INPUTS)]
    sig = np.zeros(n, dtype=dtype)
    for k, v in cols.items():
        sig[k] = v
    return sig


def read_fmi_sim_csv(path: Path) -> dict[str, np.ndarray]:
    """Columns of fmi-sim's result (its Booleans are 'true'/'false', which read_csv refuses)."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    names = [n.strip('"') for n in rows[0]]
    cols = list(zip(*rows[1:], strict=True))
    return {n: np.array([{"true": 1.0, "false": 0.0}.get(x, None) if x in ("true", "false")
                         else float(x) for x in c]) for n, c in zip(names, cols, strict=True)}


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_fmi_sim_matches_fmpy(tmp_path, version):
    fmu = ensure_controller_fmus()[version]
    sig = input_signal()
    csv = tmp_path / "input.csv"
    write_csv(str(csv), sig)
    out = tmp_path / "fmi_sim.csv"
    cmd = [FMI_SIM, "--model", str(fmu), "-i", str(csv), "-o", str(out), "co-simulation",
           "--step", repr(H), "--output-interval", repr(H), "-s", "0", "-f", repr(STOP)]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    theirs = read_fmi_sim_csv(out)
    ours = simulate_fmu(str(fmu), start_time=0.0, stop_time=STOP, step_size=H,
                        output_interval=H, input=sig, output=list(JOINT_OUTPUTS))
    n = min(len(theirs["time"]), len(ours))
    assert n >= int(STOP / H)  # both ran the whole interval
    np.testing.assert_allclose(theirs["time"][:n], ours["time"][:n], atol=1e-12)
    for name in JOINT_OUTPUTS:
        np.testing.assert_allclose(theirs[name][:n], ours[name][:n], rtol=0, atol=1e-12,
                                   err_msg=name)
    # The run is not trivial: the targets move and are held between samples.
    q = ours["theta_11_target"][:n]
    assert np.ptp(q) > 0.05
    steps = np.flatnonzero(np.diff(q))
    assert np.all(np.isin(steps % 4, [3]))  # changes only where a 20 ms instant is crossed
