"""The controller's shipped reference results: ``Controller_in.csv`` (a scripted input)
and, beside this module, per law (:data:`REFS`) the joint targets the Python reference
models.control gives for it under the FMU's sample-and-hold timing: ``Controller_ref.csv``
with ``law = 0`` (proportional), ``Controller_accumulating_ref.csv`` with ``law = 1`` (the
sum carried from sample to sample); the other start values the FMU's. Each names its law,
so a change of prototype.toml's default law leaves both valid.

Timing, with a communication step of one sample period T_s (the FMU's default experiment):
the output at t_0 is the sample of the initial input; the output at t_k (k >= 1) is the sample
taken in the step [t_{k-1}, t_k] from the input at t_{k-1}. The sample at t_0 sums nothing (the
FMU's initialization: its outputs are the initial unknowns), so the accumulating sum starts
with the first step's sample, which takes the same input. Regenerate both files after a
deliberate change of the law with ``python -m fmus reference``; tests/test_controller_ref.py
checks that they are current and that both FMUs reproduce them.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from fmpy.util import write_csv

from models.control import internal_correction, targets_from_correction
from models.parameters import Params, load_params

from .variables import FORCE_INPUTS, JOINT_OUTPUTS, POSE_INPUTS, STATUS_CODES

CONTROLLER = Path(__file__).resolve().parent
INPUT_CSV = CONTROLLER / "Controller_in.csv"
REF_CSV = CONTROLLER / "Controller_ref.csv"
#: the reference result of each law (the FMU's ``law`` set to it)
REFS = {"proportional": REF_CSV, "accumulating": CONTROLLER / "Controller_accumulating_ref.csv"}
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


def reference_result(p: Params, sig: np.ndarray, law: str = "proportional") -> np.ndarray:
    """Joint targets and status under ``law`` at each row time of ``sig`` (module doc)."""
    k_i = p.controller.k_i
    state = np.zeros(3)
    out = np.zeros(len(sig), dtype=[("time", float), *((n, float) for n in JOINT_OUTPUTS),
                                    ("status", float)])
    out["time"] = sig["time"]
    for i in range(len(sig)):
        row = sig[max(i - 1, 0)]
        pose = [row[n] for n in POSE_INPUTS]
        # rows 0 and 1 both sample the input at t_0: in initialization (which sums nothing)
        # and in the first step
        f = np.array([row[n] for n in FORCE_INPUTS])
        before = state
        dpi, state = internal_correction(law, state, f, k_i, MAX_CORRECTION)
        if i == 0:
            state = np.zeros(3)
        q = targets_from_correction(p, pose, dpi)
        for n, v in zip(JOINT_OUTPUTS, q, strict=True):
            out[n][i] = v
        unbounded = (before + f / k_i if law == "accumulating" else f / k_i)
        bounded = np.max(np.abs(unbounded)) > MAX_CORRECTION
        out["status"][i] = STATUS_CODES["BOUNDED" if bounded else "OK"][0]
    return out


def write_reference(params_path=None) -> tuple[Path, ...]:
    p = load_params(params_path)
    sig = reference_input(p)
    write_csv(str(INPUT_CSV), sig)
    for law, path in REFS.items():
        write_csv(str(path), reference_result(p, sig, law))
    return (INPUT_CSV, *REFS.values())
