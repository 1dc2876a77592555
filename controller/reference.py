"""The controller's shipped reference result: ``Controller_in.csv`` (a scripted input)
and ``Controller_ref.csv`` beside this module (the joint targets the Python reference
models.control.joint_targets gives for it, under the FMU's sample-and-hold timing).

Timing, with a communication step of one sample period T_s (the FMU's default experiment):
the output at t_0 is the sample of the initial input; the output at t_k (k >= 1) is the sample
taken in the step [t_{k-1}, t_k] from the input at t_{k-1}. Regenerate both files after a
deliberate change of the law with ``python -m fmus reference``; tests/test_controller_ref.py
checks that they are current and that both FMUs reproduce them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from fmpy.util import write_csv

from models.control import joint_targets
from models.parameters import Params, load_params

from .variables import FORCE_INPUTS, JOINT_OUTPUTS, POSE_INPUTS, STATUS_CODES

CONTROLLER = Path(__file__).resolve().parent
INPUT_CSV = CONTROLLER / "Controller_in.csv"
REF_CSV = CONTROLLER / "Controller_ref.csv"
STOP_TIME = 2.0
MAX_CORRECTION = 3e-3  # the FMU's start value of max_correction [m]


def reference_input(p: Params) -> np.ndarray:
    """A smooth tour of the workspace with internal forces up to 60 N (the bound bites)."""
    ts = p.controller.sample_period
    t = np.round(np.arange(0.0, STOP_TIME + ts / 2, ts), 12)
    cols = {"time": t,
            "x_target": 0.025 * np.sin(np.pi * t), "y_target": 0.02 * np.sin(2.3 * t),
            "z_target": p.geometry.nominal_height + 0.015 * np.sin(1.7 * t),
            "xi_target": np.radians(10) * np.sin(2.9 * t),
            "eta_target": np.radians(12) * np.sin(1.3 * t),
            "zeta_target": np.radians(-8) * np.sin(3.7 * t),
            "f_i1": 60.0 * np.sin(4.1 * t), "f_i2": -25.0 * np.cos(2.2 * t),
            "f_i3": 12.0 * np.sin(7.3 * t)}
    sig = np.zeros(len(t), dtype=[(k, float) for k in ("time", *POSE_INPUTS, *FORCE_INPUTS)])
    for k, v in cols.items():
        sig[k] = v
    return sig


def reference_result(p: Params, sig: np.ndarray) -> np.ndarray:
    """Joint targets, status and applied dP_i at each row time of ``sig`` (see module doc)."""
    k_i = p.controller.k_i
    out = np.zeros(len(sig), dtype=[("time", float), *((n, float) for n in JOINT_OUTPUTS),
                                    ("status", float)])
    out["time"] = sig["time"]
    for i in range(len(sig)):
        row = sig[max(i - 1, 0)]
        pose = [row[n] for n in POSE_INPUTS]
        f = np.array([row[n] for n in FORCE_INPUTS])
        q = joint_targets(p, pose, f, k_i, max_correction=MAX_CORRECTION)
        for n, v in zip(JOINT_OUTPUTS, q, strict=True):
            out[n][i] = v
        bounded = np.max(np.abs(f / k_i)) > MAX_CORRECTION
        out["status"][i] = STATUS_CODES["BOUNDED" if bounded else "OK"][0]
    return out


def write_reference(params_path=None) -> tuple[Path, Path]:
    p = load_params(params_path)
    sig = reference_input(p)
    write_csv(str(INPUT_CSV), sig)
    write_csv(str(REF_CSV), reference_result(p, sig))
    return INPUT_CSV, REF_CSV
