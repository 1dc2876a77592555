"""The paper's control law (Fig 6, eq 22-25) as a pure reference for the C controller.

One sample, from the pose target P_ot (6,) [m, rad] and the measured internal forces
f_i (3,) [N]:

1. p_t = A_i(P_ot), the input-point targets (3, 3) [m];
2. dP_i = K_i^-1 f_i (eq 23) [m], bounded: if max |dP_i| exceeds ``max_correction`` the vector
   is scaled down to it (a safety bound, not in the paper); dp_i = G_i dP_i (eq 22) with G_i of
   the target triangle; p*_t = p_t - dp_i (eq 25);
3. q_t = IK(p*_t), the nine joint targets (9,) [rad] (the non-redundant mechanism uses the
   first six; the swing values are still computed, for information).

With ``feedback`` off step 2 is skipped: the conventional position controller.

>>> from models.parameters import load_params
>>> from models.geometry import nominal_pose
>>> p = load_params()
>>> q0 = joint_targets(p, nominal_pose(p.geometry), [0.0, 0.0, 0.0], 15e3)
>>> q1 = joint_targets(p, nominal_pose(p.geometry), [1.0, 0.0, 0.0], 15e3)
>>> bool(abs(q1 - q0).max() > 0)
True
"""

from __future__ import annotations

import numpy as np

from .geometry import input_points
from .kinematics import _check_pose, joints_from_points
from .parameters import Params
from .statics import internal_displacement, internal_rows


def bounded_internal_displacement(f_internal, k_i, max_correction=np.inf) -> np.ndarray:
    """dP_i = K_i^-1 f_i [m], scaled down uniformly so that max |dP_i| <= max_correction."""
    dpi = internal_displacement(f_internal, k_i)
    peak = float(np.max(np.abs(dpi)))
    if peak > max_correction:
        dpi = dpi * (max_correction / peak)
    return dpi


def corrected_points(p: Params, pose_target, dp_internal) -> np.ndarray:
    """p*_t (3, 3) [m] = A(P_ot) - G_i dP_i for a given internal displacement (3,) [m]."""
    pt = input_points(p.geometry, _check_pose(pose_target))
    return pt - (internal_rows(pt).T @ np.asarray(dp_internal, dtype=float)).reshape(3, 3)


def joint_targets(p: Params, pose_target, f_internal, k_i, feedback: bool = True,
                  max_correction: float = np.inf, check_limits: bool = True) -> np.ndarray:
    """Nine joint targets q_t (9,) [rad] of one sample of the correction law."""
    dpi = (bounded_internal_displacement(f_internal, k_i, max_correction)
           if feedback else np.zeros(3))
    return joints_from_points(p, corrected_points(p, pose_target, dpi), check_limits)
