"""The reduced body's static response (numpy only): raw signals per load, calibration, Fig 10."""

from __future__ import annotations

import numpy as np

from ...statics import grasp_matrix_t
from .reduced import ReducedPlate

SIGNALS = ("gauge", "extension")


def _signal_matrix(red: ReducedPlate, signal: str) -> np.ndarray:
    if signal == "gauge":
        return red.gauge_matrix
    if signal == "extension":
        return red.extension_matrix
    raise ValueError(f"signal = {signal!r}; allowed {SIGNALS}")


def unit_internal_loads(red: ReducedPlate) -> np.ndarray:
    """(9, 3): pad forces of the three unit internal loads f = G^-T [0; e_k] (plate frame)."""
    gt = grasp_matrix_t(red.pad_points, np.zeros(3))
    return np.linalg.solve(gt, np.vstack([np.zeros((6, 3)), np.eye(3)]))


def unit_external_loads(red: ReducedPlate) -> np.ndarray:
    """(9, 6): pad forces f = G^-T [e_k; 0] of the unit wrenches (1 N, 1 N m) about the centre
    with zero internal force; on the bench the clamped hub takes the opposite wrench."""
    gt = grasp_matrix_t(red.pad_points, np.zeros(3))
    return np.linalg.solve(gt, np.vstack([np.eye(6), np.zeros((3, 6))]))


def modal_response(red: ReducedPlate, pad_forces: np.ndarray) -> np.ndarray:
    """Modal coordinates (m, n) under pad forces (9, n), hub clamped: K q = Phi_pad^T f."""
    return np.linalg.solve(red.stiffness, red.pad_modes().T @ pad_forces)


def raw_response(red: ReducedPlate, signal: str = "gauge") -> np.ndarray:
    """(3, 3): raw signal per unit internal load (columns), hub clamped (the bench)."""
    return _signal_matrix(red, signal) @ modal_response(red, unit_internal_loads(red))


def calibration_from_reduced(red: ReducedPlate, signal: str = "gauge") -> np.ndarray:
    """C (3, 3): internal forces [N] = C @ raw signal (computed from K, no Exudyn)."""
    return np.linalg.inv(raw_response(red, signal))


def external_readings(red: ReducedPlate, signal: str = "gauge", calibration=None) -> np.ndarray:
    """(3, 6): calibrated internal-channel readings [N] of unit external wrenches (F_x, F_y,
    F_z [N], M_x, M_y, M_z [N m]) applied as pad-force fields with zero internal force,
    hub clamped. Divide the moment columns by the circumradius' force scale as needed."""
    c = calibration_from_reduced(red, signal) if calibration is None else calibration
    return c @ _signal_matrix(red, signal) @ modal_response(red, unit_external_loads(red))


def fig10_table(red: ReducedPlate, signal: str = "gauge") -> dict:
    """Fig 10 numbers: internal loads (3 x 3 readings per unit load), external loads as a
    fraction of their size (moments M as the pad-force scale M / r_e)."""
    c = calibration_from_reduced(red, signal)
    internal = c @ raw_response(red, signal)
    ext = external_readings(red, signal, c)
    scale = np.array([1, 1, 1, 1 / red.pad_points[0, 0], 1 / red.pad_points[0, 0],
                      1 / red.pad_points[0, 0]])
    return {"internal": internal, "external_relative": ext / scale[None, :]}


