"""The paper's control law (Fig 6, eq 22-25) as a pure reference for the C controller.

One sample, from the pose target P_ot (6,) [m, rad] and the measured internal forces
f_i (3,) [N]:

1. p_t = A_i(P_ot), the input-point targets (3, 3) [m];
2. the internal displacement dP_i [m] of eq (23) dP_i = K_i^-1 df_i, in one of its two
   readings (:data:`LAWS`, prototype.toml [controller] law):

   - ``proportional`` (:func:`bounded_internal_displacement`): dP_i = K_i^-1 f_i from the
     newest reading, every sample afresh;
   - ``accumulating`` (:func:`accumulated_internal_displacement`): the corrections summed
     every sample, s_n = s_{n-1} + K_i^-1 f_i,n, dP_i = s_n; s = 0 while the feedback is off
     (reset when it goes off), so the sum starts at the first sample with the feedback on;

   either bounded: if max |dP_i| exceeds ``max_correction`` the vector is scaled down
   uniformly to it (a safety bound, not in the paper; for the accumulating law the stored sum
   is the bounded one: anti-windup); dp_i = G_i dP_i (eq 22) with G_i of the target triangle;
   p*_t = p_t - dp_i (eq 25);
3. q_t = IK(p*_t), the nine joint targets (9,) [rad] (the non-redundant mechanism uses the
   first six; the swing values are still computed, for information).

With ``feedback`` off step 2 is skipped: the conventional position controller. Our integral
term (the controller FMU's ``integral``, ``integral_time``) extends the proportional law only:
together with the accumulating law it is refused (:func:`check_law`).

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
from .parameters import LAWS, Params
from .statics import internal_displacement, internal_rows


def check_law(law: str, integral: bool = False) -> str:
    """``law`` if it is one of :data:`LAWS` (and not the accumulating law with the integral
    extension, which extends the proportional law only); else ValueError naming both.

    >>> check_law("accumulating")
    'accumulating'
    >>> try:
    ...     check_law("accumulating", integral=True)
    ... except ValueError as exc:
    ...     print(str(exc)[:60])
    law = 'accumulating' with integral = true: the integral term
    """
    if law not in LAWS:
        raise ValueError(f"law = {law!r} must be one of {list(LAWS)}")
    if integral and law != "proportional":
        raise ValueError(f"law = {law!r} with integral = true: the integral term extends the "
                         f"proportional law only; use law = 'proportional' with the integral "
                         f"term, or integral = false")
    return law


def _bounded(dpi: np.ndarray, max_correction: float) -> np.ndarray:
    peak = float(np.max(np.abs(dpi)))
    return dpi * (max_correction / peak) if peak > max_correction else dpi


def bounded_internal_displacement(f_internal, k_i, max_correction=np.inf) -> np.ndarray:
    """The proportional law: dP_i = K_i^-1 f_i [m] (eq 23), scaled down uniformly so that
    max |dP_i| <= max_correction."""
    return _bounded(internal_displacement(f_internal, k_i), max_correction)


def accumulated_internal_displacement(previous, f_internal, k_i, max_correction=np.inf
                                      ) -> np.ndarray:
    """The accumulating law: s_n = s_{n-1} + K_i^-1 f_i,n [m] (eq 23 with df_i read as the
    increment), scaled down uniformly so that max |s_n| <= max_correction (anti-windup: the
    bounded sum is the next sample's ``previous``). dP_i = s_n.

    >>> s = accumulated_internal_displacement([0.0, 0.0, 0.0], [15.0, 0.0, -30.0], 15e3)
    >>> s.tolist()
    [0.001, 0.0, -0.002]
    >>> accumulated_internal_displacement(s, [15.0, 0.0, -30.0], 15e3, 3e-3).tolist()
    [0.0015, 0.0, -0.003]
    """
    prev = np.asarray(previous, dtype=float)
    return _bounded(prev + internal_displacement(f_internal, k_i), max_correction)


def internal_correction(law: str, previous, f_internal, k_i, max_correction=np.inf,
                        feedback: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(dP_i, the law's state after the sample) (3,), (3,) [m] of one sample of ``law``
    from the state before it (the accumulating law's sum s_{n-1}; the proportional law has
    none: zeros). With ``feedback`` off both are zero (the sum is reset)."""
    check_law(law)
    if not feedback:
        return np.zeros(3), np.zeros(3)
    if law == "proportional":
        return bounded_internal_displacement(f_internal, k_i, max_correction), np.zeros(3)
    s = accumulated_internal_displacement(previous, f_internal, k_i, max_correction)
    return s, s.copy()


def corrected_points(p: Params, pose_target, dp_internal) -> np.ndarray:
    """p*_t (3, 3) [m] = A(P_ot) - G_i dP_i for a given internal displacement (3,) [m]."""
    pt = input_points(p.geometry, _check_pose(pose_target))
    return pt - (internal_rows(pt).T @ np.asarray(dp_internal, dtype=float)).reshape(3, 3)


def targets_from_correction(p: Params, pose_target, dp_internal,
                            check_limits: bool = True) -> np.ndarray:
    """Nine joint targets q_t (9,) [rad] = IK(A(P_ot) - G_i dP_i) for a given dP_i (3,) [m]
    (steps 2-3 once the law has given dP_i)."""
    return joints_from_points(p, corrected_points(p, pose_target, dp_internal), check_limits)


def joint_targets(p: Params, pose_target, f_internal, k_i, feedback: bool = True,
                  max_correction: float = np.inf, check_limits: bool = True) -> np.ndarray:
    """Nine joint targets q_t (9,) [rad] of one sample of the proportional law (stateless;
    the accumulating law: :func:`internal_correction` then :func:`targets_from_correction`)."""
    dpi = (bounded_internal_displacement(f_internal, k_i, max_correction)
           if feedback else np.zeros(3))
    return joints_from_points(p, corrected_points(p, pose_target, dpi), check_limits)
