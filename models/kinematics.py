"""Inverse and forward kinematics, loop equations and their Jacobians (eq 1-4).

Joints, always in this order (shape (9,), rad):
``q = [theta_11, theta_12, theta_21, theta_22, theta_31, theta_32, phi_1, phi_2, phi_3]``:
the six five-bar motors (leg-major, motor 1 at u = -d first) and the three swing angles. The
non-redundant mechanism drives the first six only (:data:`MOTORS`).

Loop equations f(P_o, q) = 0, shape (9,), in m, one row per joint:

* rows 2i+j: ``(|A_i - C_ij|^2 - l2^2) / (2 l2)``, the distal link j of leg i has its length
  (C_ij is the elbow, moved by theta_ij and phi_i);
* rows 6+i: ``t_i . (A_i - M_i)``, the input point lies in the linkage plane of leg i
  (t_i its unit normal).

At a solution J_theta = df/dq is diagonal: the lever arms of the motors and minus the
distance of A_i from its swing axis. The rows of the twist form of J_p are the Plücker
coordinates of the unit force lines at A_i: along the distal links and normal to the
linkage planes. That is why the same matrices give the statics (:mod:`models.wrench`).

>>> from models.parameters import load_params
>>> from models.geometry import nominal_pose
>>> p = load_params()
>>> q = inverse_kinematics(p, nominal_pose(p.geometry))
>>> np.round(np.degrees(q[:2]), 2)
array([147.45,  32.55])
>>> float(np.max(np.abs(loop_residual(p, nominal_pose(p.geometry), q)))) < 1e-15
True
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .errors import ForwardKinematicsError, JointLimitError, UnreachablePoseError
from .geometry import (
    N_LEGS,
    euler_from_rotation,
    euler_rate_matrix,
    frames,
    input_points,
    nominal_pose,
    rotation,
    rotation_derivatives,
)
from .parameters import Params
from .signals import JOINTS

MOTORS = slice(0, 6)
SWINGS = slice(6, 9)
JOINT_NAMES = JOINTS
_SIDE = np.array([-1.0, 1.0])  # motor j of a leg sits at u = _SIDE[j] * d
_Z = np.array([0.0, 0.0, 1.0])


def _check_pose(pose) -> np.ndarray:
    pose = np.asarray(pose, dtype=float)
    if pose.shape != (6,):
        raise ValueError(f"pose must have shape (6,) [x, y, z, xi, eta, zeta], got {pose.shape}")
    if not np.all(np.isfinite(pose)):
        raise ValueError(f"pose must be finite, got {pose.tolist()}")
    return pose


def _plane_axes(p: Params, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """In-plane 'up' n_i(phi_i) and plane normal t_i = dn_i/dphi_i, each (3, 3)."""
    out = frames(p.geometry).edge_out
    c, s = np.cos(phi)[:, None], np.sin(phi)[:, None]
    return c * _Z + s * out, -s * _Z + c * out


def leg_coordinates(p: Params, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cylindrical coordinates (u, v, phi) of each A_i about its swing axis, each (3,).

    Raises UnreachablePoseError when an input point lies on its swing axis (phi undefined).
    """
    fr = frames(p.geometry)
    rel = points - fr.edge_mid
    u = np.einsum("ij,ij->i", rel, fr.edge_dir)
    w = rel - u[:, None] * fr.edge_dir
    v = np.linalg.norm(w, axis=1)
    for i in range(N_LEGS):
        if v[i] < 1e-9:
            raise UnreachablePoseError(
                f"input point A_{i + 1} lies on the swing axis of leg {i + 1} "
                f"(distance {v[i]:.3g} m); its linkage plane is undefined")
    phi = np.arctan2(np.einsum("ij,ij->i", w, fr.edge_out), w[:, 2])
    return u, v, phi


def five_bar_ik(p: Params, leg: int, u: float, v: float) -> tuple[float, float]:
    """Motor angles (theta_1, theta_2) [rad] that put the five-bar's tip at (u, v) [m].

    Working mode elbows out: motor 1 (u = -d) bends towards -u, motor 2 towards +u.
    """
    g = p.geometry
    l1, l2 = g.proximal_length, g.distal_length
    out = []
    for j in range(2):
        du, dv = u - _SIDE[j] * g.motor_half_spacing, v
        dist = np.hypot(du, dv)
        cos_b = (l1 * l1 + dist * dist - l2 * l2) / (2.0 * l1 * max(dist, 1e-300))
        if not -1.0 <= cos_b <= 1.0:
            raise UnreachablePoseError(
                f"leg {leg + 1}, motor {j + 1}: input point at {dist * 1e3:.2f} mm from the "
                f"motor; reachable {abs(l2 - l1) * 1e3:.2f} .. {(l1 + l2) * 1e3:.2f} mm")
        alpha, beta = np.arctan2(dv, du), np.arccos(cos_b)
        out.append(alpha + beta if j == 0 else alpha - beta)
    return out[0], out[1]


def joint_ranges(p: Params) -> np.ndarray:
    """Mechanical range (9, 2) [rad] (min, max) of each joint, in JOINT_NAMES order."""
    lim = p.joint_limits
    return np.array([(lim.motor1_min, lim.motor1_max), (lim.motor2_min, lim.motor2_max)] * 3
                    + [(lim.swing_min, lim.swing_max)] * 3)


def check_joint_limits(p: Params, q: np.ndarray) -> None:
    """Raise JointLimitError naming the first joint outside its range."""
    for name, val, (lo, hi) in zip(JOINT_NAMES, q, joint_ranges(p), strict=True):
        if not lo <= val <= hi:
            raise JointLimitError(
                f"joint {name} = {np.degrees(val):.3f} deg is outside its range "
                f"[{np.degrees(lo):g}, {np.degrees(hi):g}] deg")


def inverse_kinematics(p: Params, pose, check_limits: bool = True) -> np.ndarray:
    """All nine joint angles q (9,) [rad] for pose P_o, in closed form.

    Raises UnreachablePoseError if a leg cannot reach its input point and JointLimitError if
    a joint leaves its range (unless ``check_limits`` is False).
    """
    pose = _check_pose(pose)
    return joints_from_points(p, input_points(p.geometry, pose), check_limits)


def joints_from_points(p: Params, points, check_limits: bool = True) -> np.ndarray:
    """All nine joint angles q (9,) [rad] that put the legs' tips at ``points`` (3, 3) [m].

    The points need not form the plate's triangle: this is step 3 of the paper's control
    law, applied to the corrected targets p*_t. Errors as :func:`inverse_kinematics`.
    """
    points = np.asarray(points, dtype=float)
    if points.shape != (3, 3) or not np.all(np.isfinite(points)):
        raise ValueError(f"points must be a finite (3, 3) array [A_1; A_2; A_3], got {points!r}")
    u, v, phi = leg_coordinates(p, points)
    q = np.empty(9)
    for i in range(N_LEGS):
        q[2 * i], q[2 * i + 1] = five_bar_ik(p, i, u[i], v[i])
    q[SWINGS] = phi
    if check_limits:
        check_joint_limits(p, q)
    return q


def elbows(p: Params, q: np.ndarray) -> np.ndarray:
    """Elbow points C_ij, shape (3, 2, 3) [leg, motor, xyz]."""
    g, fr = p.geometry, frames(p.geometry)
    n, _ = _plane_axes(p, q[SWINGS])
    th = q[MOTORS].reshape(N_LEGS, 2)
    along = _SIDE * g.motor_half_spacing + g.proximal_length * np.cos(th)
    up = g.proximal_length * np.sin(th)
    return (fr.edge_mid[:, None, :] + along[..., None] * fr.edge_dir[:, None, :]
            + up[..., None] * n[:, None, :])


def leg_points(p: Params, q) -> np.ndarray:
    """Input points A_i (3, 3) from all nine joints, each leg in closed form (upper branch).

    Raises ForwardKinematicsError when the elbows of a leg are further apart than 2 l2.
    """
    q = np.asarray(q, dtype=float)
    g, fr = p.geometry, frames(p.geometry)
    n, _ = _plane_axes(p, q[SWINGS])
    c = elbows(p, q)
    pts = np.empty((N_LEGS, 3))
    for i in range(N_LEGS):
        # In-plane coordinates of the two elbows, then the upper intersection of the circles.
        cu = (c[i] - fr.edge_mid[i]) @ fr.edge_dir[i]
        cv = (c[i] - fr.edge_mid[i]) @ n[i]
        du, dv = cu[1] - cu[0], cv[1] - cv[0]
        half = 0.5 * np.hypot(du, dv)
        if half > g.distal_length:
            raise ForwardKinematicsError(
                f"leg {i + 1}: elbows {2 * half * 1e3:.2f} mm apart, distal links reach "
                f"{2 * g.distal_length * 1e3:.2f} mm; the joints do not close the loop")
        h = np.sqrt(g.distal_length ** 2 - half ** 2)
        mu, mv = 0.5 * (cu[0] + cu[1]), 0.5 * (cv[0] + cv[1])
        au, av = mu - h * dv / (2 * half), mv + h * du / (2 * half)
        pts[i] = fr.edge_mid[i] + au * fr.edge_dir[i] + av * n[i]
    return pts


def pose_from_points(p: Params, points: np.ndarray) -> np.ndarray:
    """Least-squares rigid fit (Kabsch) of the plate to three input points: pose (6,).
    (The plant's read-out of every communication step: written for small arrays.)"""
    ca, a0 = _plate_centred(p.geometry)
    cp = (points[0] + points[1] + points[2]) / 3.0
    uu, _, vt = np.linalg.svd(a0.T @ (points - cp))
    v = vt.T
    if _det3(v) * _det3(uu) < 0.0:  # a reflection: flip the weakest axis
        v = v * _FLIP
    r = v @ uu.T
    return np.concatenate([cp - r @ ca, euler_from_rotation(r)])


_FLIP = np.array([1.0, 1.0, -1.0])


@lru_cache(maxsize=16)
def _plate_centred(g) -> tuple[np.ndarray, np.ndarray]:
    """The plate's input points' centroid (3,) and the points about it (3, 3), plate frame."""
    a = frames(g).plate_local
    ca = a.mean(axis=0)
    return ca, a - ca


def _det3(m: np.ndarray) -> float:
    return float(m[0, 0] * (m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1])
                 - m[0, 1] * (m[1, 0] * m[2, 2] - m[1, 2] * m[2, 0])
                 + m[0, 2] * (m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]))


def loop_residual(p: Params, pose, q) -> np.ndarray:
    """f(P_o, q) of eq (1), shape (9,) [m]; zero when pose and joints are consistent."""
    pose, q = np.asarray(pose, dtype=float), np.asarray(q, dtype=float)
    g, fr = p.geometry, frames(p.geometry)
    a = input_points(g, pose)
    c = elbows(p, q)
    _, t = _plane_axes(p, q[SWINGS])
    d = a[:, None, :] - c
    f = np.empty(9)
    f[MOTORS] = ((np.einsum("ijk,ijk->ij", d, d) - g.distal_length ** 2)
                 / (2.0 * g.distal_length)).ravel()
    f[SWINGS] = np.einsum("ij,ij->i", t, a - fr.edge_mid)
    return f


def _row_vectors(p: Params, pose: np.ndarray, q: np.ndarray):
    """Unit-ish force directions g_k (9, 3) at A_i such that df_k/dA_i = g_k, and leg index."""
    g = p.geometry
    a = input_points(g, pose)
    c = elbows(p, q)
    _, t = _plane_axes(p, q[SWINGS])
    dirs = np.empty((9, 3))
    dirs[MOTORS] = ((a[:, None, :] - c) / g.distal_length).reshape(6, 3)
    dirs[SWINGS] = t
    leg = np.array([0, 0, 1, 1, 2, 2, 0, 1, 2])
    return dirs, leg, a


def constraint_jacobians(p: Params, pose, q) -> tuple[np.ndarray, np.ndarray]:
    """J_p = df/dP_o (9, 6) w.r.t. [x, y, z, xi, eta, zeta] and J_theta = df/dq (9, 9), eq (3-4).

    Units: J_p [m/m | m/rad], J_theta [m/rad].
    """
    pose, q = _check_pose(pose), np.asarray(q, dtype=float)
    g, fr = p.geometry, frames(p.geometry)
    dirs, leg, a = _row_vectors(p, pose, q)
    jp = np.zeros((9, 6))
    jp[:, :3] = dirs
    for col, dr in enumerate(rotation_derivatives(*pose[3:6])):
        da = fr.plate_local @ dr.T  # (3, 3) dA_i/dangle
        jp[:, 3 + col] = np.einsum("kj,kj->k", dirs, da[leg])
    n, t = _plane_axes(p, q[SWINGS])
    th = q[MOTORS].reshape(N_LEGS, 2)
    jt = np.zeros((9, 9))
    l1 = g.proximal_length
    for i in range(N_LEGS):
        for j in range(2):
            r = 2 * i + j
            dc_dth = l1 * (-np.sin(th[i, j]) * fr.edge_dir[i] + np.cos(th[i, j]) * n[i])
            dc_dphi = l1 * np.sin(th[i, j]) * t[i]
            jt[r, r] = -dirs[r] @ dc_dth
            jt[r, 6 + i] = -dirs[r] @ dc_dphi
        jt[6 + i, 6 + i] = -n[i] @ (a[i] - fr.edge_mid[i])
    return jp, jt


def twist_jacobian(p: Params, pose, q) -> np.ndarray:
    """J_p in twist form (9, 6): df/d[v, omega] at the plate centre, omega in world axes.

    Row k is the Plücker line [g_k, r_i x g_k] of the unit force direction g_k at A_i.
    """
    pose, q = _check_pose(pose), np.asarray(q, dtype=float)
    dirs, leg, a = _row_vectors(p, pose, q)
    r = a[leg] - pose[:3]
    return np.hstack([dirs, np.cross(r, dirs)])


def euler_to_twist(pose) -> np.ndarray:
    """T (6, 6) with [v, omega] = T @ dP_o/dt; J_p = twist_jacobian @ T."""
    t = np.eye(6)
    t[3:, 3:] = euler_rate_matrix(*np.asarray(pose, dtype=float)[3:6])
    return t


_MAX_STEP = 0.05  # [m | rad] largest Newton step of forward_kinematics


def _line_search(p: Params, pose, q, f, dx, redundant: bool):
    norm0 = float(f @ f)
    for _ in range(30):
        new_pose = pose + dx[:6]
        new_q = q.copy()
        if not redundant:
            new_q[SWINGS] += dx[6:]
        new_f = loop_residual(p, new_pose, new_q)
        if float(new_f @ new_f) <= norm0 or float(np.max(np.abs(dx))) < 1e-15:
            return new_pose, new_q, new_f, dx
        dx = 0.5 * dx
    return new_pose, new_q, new_f, dx


@dataclass(frozen=True)
class FKResult:
    pose: np.ndarray  # (6,)
    joints: np.ndarray  # (9,), passive swings solved for in the non-redundant case
    iterations: int
    residual: float  # max |f| [m] at the solution


def forward_kinematics(p: Params, joints, guess=None, tol: float = 1e-13,
                       max_iter: int = 50, max_residual: float = 1e-9,
                       path_step: float = 0.05) -> FKResult:
    """Pose from joint angles by Newton's method on f(P_o, q) = 0 with analytic Jacobians.

    ``joints`` has 9 entries (redundant: all driven; Gauss-Newton on 9 equations, 6 unknowns)
    or 6 (non-redundant: the motors; the passive swings become unknowns, square Newton).

    Which assembly mode comes back. The non-redundant FK has several solutions (assembly
    modes); near a type-2 singularity two of them lie close together, and near a cusp of the
    singular surface a mode can be left without crossing it, so "the" pose of six motor
    angles does not exist. What this function promises:

    * with a ``guess`` (a pose (6,)): Newton from the guess, i.e. the assembly mode whose
      basin holds the guess (from the pose itself or a pose near it: that pose);
    * without one: the mode connected to the nominal pose along the straight motor path
      ``q_nom + s (joints - q_nom)``, s = 0 .. 1, tracked by predictor-corrector steps of at
      most ``path_step`` [rad] that shrink where the branch bends, so that the result does
      not depend on the step. If that path meets a type-2 singularity (a fold: the branch
      turns back before s = 1) ForwardKinematicsError says so and names s; give a guess.

    Either way the result is a valid assembly: the loops close (residual at most
    ``max_residual`` [m]) with exactly the given motor angles. Raises ForwardKinematicsError
    if Newton does not converge or the joints do not close the loops.
    """
    joints = np.asarray(joints, dtype=float)
    if joints.shape not in ((9,), (6,)) or not np.all(np.isfinite(joints)):
        raise ValueError(f"joints must be 9 (redundant) or 6 (motors) finite angles, "
                         f"got {joints!r}")
    if joints.shape == (9,):
        start = pose_from_points(p, leg_points(p, joints)) if guess is None else guess
        return _newton(p, joints, _check_pose(start).copy(), joints.copy(), True, tol,
                       max_iter, max_residual)
    if guess is not None:
        pose = _check_pose(guess).copy()
        q = np.concatenate([joints, inverse_kinematics(p, pose, check_limits=False)[SWINGS]])
        return _newton(p, joints, pose, q, False, tol, max_iter, max_residual)
    return _track_branch(p, joints, tol, max_iter, max_residual, path_step)


#: smallest path increment of the continuation before it declares a fold
_MIN_PATH_STEP = 1e-7


def _track_branch(p: Params, joints, tol, max_iter, max_residual, path_step):
    """Continuation of the nominal assembly mode along the straight motor path (see
    :func:`forward_kinematics`): tangent predictor, Newton corrector; a step is accepted
    when the corrector stays within a tenth of the predicted move (so it did not jump to
    another branch) and the square Jacobian keeps its sign (no singularity crossed)."""
    pose = nominal_pose(p.geometry)
    q = inverse_kinematics(p, pose, check_limits=False)
    q_nom = q[MOTORS].copy()
    dq = joints - q_nom
    span = float(np.max(np.abs(dq)))
    if span == 0.0:
        return _newton(p, joints, pose, q, False, tol, max_iter, max_residual)
    s, ds = 0.0, min(1.0, path_step / span)
    sign = np.sign(np.linalg.det(_square_jacobian(p, pose, q)))
    while s < 1.0:
        s_new = min(1.0, s + ds)
        jp, jt = constraint_jacobians(p, pose, q)
        jac = np.hstack([jp, jt[:, SWINGS]])
        tangent = np.linalg.solve(jac, -jt[:, MOTORS] @ dq) * (s_new - s)
        pred_pose, pred_q = pose + tangent[:6], q.copy()
        pred_q[SWINGS] += tangent[6:]
        res = _try_newton(p, q_nom + s_new * dq, pred_pose, pred_q,
                          tol if s_new == 1.0 else 1e-11, max_iter, max_residual)
        ok = res is not None
        if ok:
            moved = np.concatenate([res.pose - pred_pose, (res.joints - pred_q)[SWINGS]])
            ok = (float(np.max(np.abs(moved))) <= 0.1 * float(np.max(np.abs(tangent))) + 1e-10
                  and np.sign(np.linalg.det(_square_jacobian(p, res.pose, res.joints))) == sign)
        if ok:
            s, pose, q = s_new, res.pose, res.joints
            ds = min(2.0 * ds, path_step / span)
            continue
        ds *= 0.5
        if ds * span < _MIN_PATH_STEP:
            raise ForwardKinematicsError(
                f"the straight motor path from the nominal configuration meets a type-2 "
                f"singularity at s = {s:.6f} (pose {np.round(pose, 6).tolist()}): the "
                f"assembly mode is not defined beyond it; give a guess for joints "
                f"{joints.tolist()}")
    return res


def _square_jacobian(p: Params, pose, q) -> np.ndarray:
    """d f / d(pose, swings) (9, 9) of the non-redundant mechanism."""
    jp, jt = constraint_jacobians(p, pose, q)
    return np.hstack([jp, jt[:, SWINGS]])


def _try_newton(p: Params, joints, pose, q, tol, max_iter, max_residual):
    try:
        return _newton(p, joints, pose.copy(), q.copy(), False, tol, max_iter, max_residual)
    except ForwardKinematicsError:
        return None


def _newton(p: Params, joints, pose, q, redundant: bool, tol, max_iter, max_residual):
    """Damped Newton from (pose, q); q's swings are unknowns unless ``redundant``."""
    q[MOTORS] = joints[MOTORS]
    step = np.inf
    f = loop_residual(p, pose, q)
    for it in range(1, max_iter + 1):
        jp, jt = constraint_jacobians(p, pose, q)
        jac = jp if redundant else np.hstack([jp, jt[:, SWINGS]])
        dx = np.linalg.lstsq(jac, -f, rcond=None)[0]
        # Damped Newton: bound the step, then halve it until the residual decreases, so a
        # far guess cannot throw the iteration out of the workspace.
        dx *= min(1.0, _MAX_STEP / max(float(np.max(np.abs(dx))), 1e-300))
        pose, q, f, dx = _line_search(p, pose, q, f, dx, redundant)
        step = float(np.max(np.abs(dx)))
        if not np.all(np.isfinite(pose)) or abs(pose[4]) >= np.pi / 2:
            break
        if step < tol:
            res = float(np.max(np.abs(loop_residual(p, pose, q))))
            if res > max_residual:
                raise ForwardKinematicsError(
                    f"joints do not close the loops: residual {res:.3g} m after {it} "
                    f"iterations exceeds {max_residual:.3g} m (joints {joints.tolist()})")
            return FKResult(pose, q, it, res)
    raise ForwardKinematicsError(
        f"Newton on the loop equations did not converge in {max_iter} iterations "
        f"(last step {step:.3g}, pose {pose.tolist()}) for joints {joints.tolist()}; "
        f"give a guess closer to the solution")


__all__ = [
    "JOINT_NAMES", "MOTORS", "SWINGS", "FKResult", "check_joint_limits", "constraint_jacobians",
    "elbows", "euler_to_twist", "five_bar_ik", "forward_kinematics", "inverse_kinematics",
    "joint_ranges",
    "joints_from_points", "leg_coordinates", "leg_points", "loop_residual", "pose_from_points",
    "rotation",
    "twist_jacobian",
]
