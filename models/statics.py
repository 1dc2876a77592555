"""Statics of internal forces: G^T of eq (12) and the correction law of eq (22)-(25).

Frames and units: world axes; ``points`` (3, 3) are the input points A_1..A_3 [m] (row i =
A_i), ``centre`` the plate centre [m]; r_i = A_i - centre, e_jk = (A_k - A_j) / |A_k - A_j|.
f = [f_1; f_2; f_3] (9,) [N]: forces the legs apply to the plate at A_1..A_3.

    F = G^T f,  F = [f_o (3) N; t_o (3) N m; f_i (3) N]                        (11)-(12)

with rows 7-9 the internal forces f_i1 = e_12.(f_1 - f_2), f_i2 = e_13.(f_1 - f_3),
f_i3 = e_23.(f_2 - f_3): compression of sides 12, 13, 23 positive (docs/conventions.md).
By virtual work dp = G dP with dP = [dP_o (6): dx [m], d_omega [rad]; dP_i (3) [m]]
and dp (9) [m] the input-point displacements, G = [G_o (9x6) | G_i (9x3)]        (17)-(19).

The correction of one sample (eq 23, 22, 25), K_i = diag(k_i1, k_i2, k_i3) [N/m]:
    dP_i = K_i^-1 f_i,   dp_i = G_i dP_i,   p*_t = p_t - dp_i.

>>> import numpy as np
>>> a = np.array([[1.0, 0, 0], [-0.5, np.sqrt(3) / 2, 0], [-0.5, -np.sqrt(3) / 2, 0]])
>>> gt = grasp_matrix_t(a, np.zeros(3))
>>> gt.shape
(9, 9)
>>> np.round(internal_coupling(a), 12)   # N N^T: how a correction on one side loads the others
array([[2. , 0.5, 0.5],
       [0.5, 2. , 0.5],
       [0.5, 0.5, 2. ]])
"""

from __future__ import annotations

import numpy as np

from .errors import SingularConfigurationError
from .geometry import skew

SIDES = ((0, 1), (0, 2), (1, 2))  # (j, k) of f_i1, f_i2, f_i3
GRAVITY = 9.81  # [m/s^2], the one value (plant, statics, capability)


def side_units(points: np.ndarray) -> np.ndarray:
    """e_12, e_13, e_23 (3, 3); raises SingularConfigurationError for coincident points."""
    points = np.asarray(points, dtype=float)
    out = np.empty((3, 3))
    for row, (j, k) in enumerate(SIDES):
        d = points[k] - points[j]
        n = np.linalg.norm(d)
        if not n > 1e-12:
            raise SingularConfigurationError(
                f"input points A_{j + 1} and A_{k + 1} coincide (distance {n:.3g} m): "
                f"side {j + 1}{k + 1} has no direction")
        out[row] = d / n
    return out


def internal_rows(points: np.ndarray) -> np.ndarray:
    """N (3, 9): rows 7-9 of G^T, f_i = N f. Equals G_i^T."""
    e = side_units(points)
    n = np.zeros((3, 9))
    for row, (j, k) in enumerate(SIDES):
        n[row, 3 * j:3 * j + 3] = e[row]
        n[row, 3 * k:3 * k + 3] = -e[row]
    return n


def grasp_matrix_t(points: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """G^T (9, 9) of eq (12): F = G^T f."""
    points = np.asarray(points, dtype=float)
    r = points - np.asarray(centre, dtype=float)
    gt = np.zeros((9, 9))
    for i in range(3):
        gt[0:3, 3 * i:3 * i + 3] = np.eye(3)
        gt[3:6, 3 * i:3 * i + 3] = skew(r[i])
    gt[6:9] = internal_rows(points)
    return gt


def grasp_matrix(points: np.ndarray, centre: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(G_o (9, 6), G_i (9, 3)) of eq (19): dp = G_o dP_o + G_i dP_i."""
    g = grasp_matrix_t(points, centre).T
    return g[:, :6], g[:, 6:]


def leg_forces(points: np.ndarray, centre: np.ndarray, wrench, internal) -> np.ndarray:
    """f (9,) [N] from the plate wrench (6,) and internal forces (3,): f = G^-T F.

    Raises SingularConfigurationError for a degenerate (collinear) triangle.
    """
    gt = grasp_matrix_t(points, centre)
    if np.linalg.cond(gt) > 1e12:
        raise SingularConfigurationError(
            f"G^T is singular (cond {np.linalg.cond(gt):.3g}): the input points are collinear")
    return np.linalg.solve(gt, np.concatenate([wrench, internal]))


def internal_coupling(points: np.ndarray) -> np.ndarray:
    """N N^T (3, 3) = G_i^T G_i: internal force per unit correction, per unit side stiffness.

    A side stiffness k_s turns a correction dP_i into a change of reading
    -k_s N N^T dP_i; its eigenvalues (3, 1.5, 1.5 for an equilateral plate), not k alone,
    decide the stability of the correction loop (docs/conventions.md).
    """
    n = internal_rows(points)
    return n @ n.T


def side_length_jacobian(points: np.ndarray) -> np.ndarray:
    """L (3, 9): d|A_k - A_j| = L dp for sides 12, 13, 23. Equals -N."""
    return -internal_rows(points)


def internal_displacement(f_internal, k_i) -> np.ndarray:
    """dP_i = K_i^-1 f_i (eq 23) [m] from internal forces [N] and the law's gains k_i [N/m]
    (scalar or (3,))."""
    f = np.asarray(f_internal, dtype=float)
    gains = np.broadcast_to(np.asarray(k_i, dtype=float), (3,))
    if not np.all(gains > 0) or not np.all(np.isfinite(gains)):
        raise ValueError(f"gain k_i must be positive and finite [N/m], got {gains}")
    return f / gains


def corrected_targets(points_target: np.ndarray, f_internal, k_i) -> np.ndarray:
    """p*_t (3, 3) [m] = p_t - G_i K_i^-1 f_i (eq 22-25), the corrected input-point targets.

    G_i is evaluated on the target triangle, as the controller knows nothing better.
    """
    pt = np.asarray(points_target, dtype=float)
    dp = internal_rows(pt).T @ internal_displacement(f_internal, k_i)
    return pt - dp.reshape(3, 3)
