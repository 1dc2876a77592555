"""Force transmission: joint-rate Jacobian, wrench matrices, singularity measures, torques.

Wrench w = [f_o; t_o] (6,) [N, N m]: the force and moment the legs exert on the plate,
moments about the plate centre, world axes. It is what the end effector can exert on its
surroundings in statics. With J = -J_theta^-1 J_p (twist form), q_dot = J [v; omega] and by
virtual work w = J^T tau: the wrench matrix is W = J^T, (6, 9) for the redundant mechanism,
its first six columns (6, 6) for the non-redundant one (swings passive, tau_swing = 0).

Singularities (Gosselin & Angeles, eq 5-6), measured in a dimensionally homogeneous form
with the characteristic length L = plate circumradius:

* type 1: sigma_min(J_theta / L) -> 0 (a leg stretched or folded, A_i on its swing axis);
* type 2: sigma_min(H) -> 0 with H the rows of the twist-form J_p whose forces the mechanism
  can make (9 rows redundant, the 6 distal-link rows non-redundant), rotational columns / L.
  Each row is a unit force line, so sigma_min and cond(H) are dimensionless.

>>> from models.parameters import load_params
>>> from models.geometry import singular_pose
>>> p = load_params()
>>> m = singularity_measures(p, singular_pose(p.geometry))
>>> m.type2_sigma_min_nonredundant < 1e-12 < 0.1 < m.type2_sigma_min_redundant
True
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import SingularConfigurationError
from .kinematics import (
    MOTORS,
    _check_pose,
    constraint_jacobians,
    inverse_kinematics,
    twist_jacobian,
)
from .parameters import Params

#: sigma_min of a homogeneous matrix below which it is treated as singular
SINGULAR_TOL = 1e-8


def _homogeneous_scale(p: Params) -> np.ndarray:
    lc = p.geometry.plate_circumradius
    return np.array([1.0, 1.0, 1.0, 1.0 / lc, 1.0 / lc, 1.0 / lc])


def _joints(p: Params, pose, q):
    pose = _check_pose(pose)
    return pose, (inverse_kinematics(p, pose) if q is None else np.asarray(q, dtype=float))


def joint_rate_jacobian(p: Params, pose, q=None) -> np.ndarray:
    """J (9, 6): q_dot = J @ [v; omega] (plate-centre twist, world axes) [rad/m | rad/rad].

    Raises SingularConfigurationError at a type-1 singularity (J_theta not invertible).
    """
    pose, q = _joints(p, pose, q)
    _, jt = constraint_jacobians(p, pose, q)
    smin = np.linalg.svd(jt / p.geometry.plate_circumradius, compute_uv=False)[-1]
    if smin < SINGULAR_TOL:
        raise SingularConfigurationError(
            f"type-1 singular at pose {pose.tolist()}: sigma_min(J_theta / L) = {smin:.3g} "
            f"< {SINGULAR_TOL:g} (a leg is stretched, folded or on its swing axis)")
    return -np.linalg.solve(jt, twist_jacobian(p, pose, q))


def wrench_matrix(p: Params, pose, redundant: bool = True, q=None) -> np.ndarray:
    """W with w = W @ tau: (6, 9) redundant, (6, 6) non-redundant [N/(N m) | m/m]."""
    w = joint_rate_jacobian(p, pose, q).T
    return w if redundant else w[:, MOTORS]


@dataclass(frozen=True)
class SingularityMeasures:
    type1_sigma_min_redundant: float  # sigma_min(J_theta / L), 9 joints
    type1_sigma_min_nonredundant: float  # the 6 motors' part
    type2_sigma_min_redundant: float  # sigma_min(H_9x6)
    type2_condition_redundant: float
    type2_sigma_min_nonredundant: float  # sigma_min(H_6x6), distal-link lines only
    type2_condition_nonredundant: float

    def kind(self, redundant: bool, tol: float = 1e-3) -> str:
        """'type 1', 'type 2', 'both' or 'regular' at threshold ``tol`` on sigma_min."""
        s1 = self.type1_sigma_min_redundant if redundant else self.type1_sigma_min_nonredundant
        s2 = self.type2_sigma_min_redundant if redundant else self.type2_sigma_min_nonredundant
        return {(True, True): "both", (True, False): "type 1", (False, True): "type 2",
                (False, False): "regular"}[(s1 < tol, s2 < tol)]


def singularity_measures(p: Params, pose, q=None) -> SingularityMeasures:
    """Type-1 and type-2 measures of both mechanisms at a pose (see module doc)."""
    pose, q = _joints(p, pose, q)
    _, jt = constraint_jacobians(p, pose, q)
    h = twist_jacobian(p, pose, q) * _homogeneous_scale(p)
    lc = p.geometry.plate_circumradius
    s1r = np.linalg.svd(jt / lc, compute_uv=False)
    s1n = np.linalg.svd(jt[MOTORS, MOTORS] / lc, compute_uv=False)
    s2r = np.linalg.svd(h, compute_uv=False)
    s2n = np.linalg.svd(h[MOTORS], compute_uv=False)

    def cond(s):
        return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")

    return SingularityMeasures(float(s1r[-1]), float(s1n[-1]), float(s2r[-1]), cond(s2r),
                               float(s2n[-1]), cond(s2n))


def joint_torques(p: Params, pose, wrench, redundant: bool = True, q=None) -> np.ndarray:
    """Joint torques tau [N m] that make the legs exert ``wrench`` (6,) on the plate.

    Redundant: the minimum-norm solution (9,) (it carries no internal force component
    beyond what the geometry forces); non-redundant: the unique solution (6,). Raises
    SingularConfigurationError at a type-2 singularity of the chosen mechanism.
    """
    pose, q = _joints(p, pose, q)
    wrench = np.asarray(wrench, dtype=float)
    if wrench.shape != (6,) or not np.all(np.isfinite(wrench)):
        raise ValueError(f"wrench must be 6 finite numbers [fx fy fz tx ty tz], got {wrench!r}")
    m = singularity_measures(p, pose, q)
    smin = m.type2_sigma_min_redundant if redundant else m.type2_sigma_min_nonredundant
    if smin < SINGULAR_TOL:
        kind = "redundant" if redundant else "non-redundant"
        raise SingularConfigurationError(
            f"the {kind} mechanism is type-2 singular at pose {pose.tolist()} "
            f"(sigma_min = {smin:.3g} < {SINGULAR_TOL:g}): it cannot balance every wrench")
    w = wrench_matrix(p, pose, redundant, q)
    return np.linalg.pinv(w) @ wrench if redundant else np.linalg.solve(w, wrench)
