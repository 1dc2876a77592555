"""Frames and fixed points of the mechanism: base triangle, swing axes, plate, rotations.

World frame: origin at the base centroid, z up, the base triangle in z = 0. Leg i (0-based
here, 1-based in the paper) stands on the base edge opposite base vertex B_i. All lengths in
m, angles in rad.

Pose P_o = [x, y, z, xi, eta, zeta]: plate centre in world coordinates and the rotation
R = Rz(zeta) Ry(eta) Rx(xi) (rotations about the fixed x, then y, then z axes).

>>> import numpy as np
>>> np.round(rotation(0.0, np.pi / 2, 0.0) @ [1.0, 0.0, 0.0], 12)
array([ 0.,  0., -1.])
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .parameters import Geometry

N_LEGS = 3
TWO_PI_3 = 2.0 * np.pi / 3.0


def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def skew(v: np.ndarray) -> np.ndarray:
    """[v]x such that skew(v) @ w = v x w."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def rotation(xi: float, eta: float, zeta: float) -> np.ndarray:
    """R = Rz(zeta) Ry(eta) Rx(xi), shape (3, 3)."""
    return rot_z(zeta) @ rot_y(eta) @ rot_x(xi)


def rotation_derivatives(xi: float, eta: float, zeta: float) -> tuple[np.ndarray, ...]:
    """dR/dxi, dR/deta, dR/dzeta, each (3, 3)."""
    ex, ey, ez = np.eye(3)
    rx, ry, rz = rot_x(xi), rot_y(eta), rot_z(zeta)
    return (rz @ ry @ rx @ skew(ex), rz @ ry @ skew(ey) @ rx, skew(ez) @ rz @ ry @ rx)


def euler_rate_matrix(xi: float, eta: float, zeta: float) -> np.ndarray:
    """E (3, 3) with omega_world = E @ [xi_dot, eta_dot, zeta_dot]."""
    ex, ey, ez = np.eye(3)
    return np.column_stack([rot_z(zeta) @ rot_y(eta) @ ex, rot_z(zeta) @ ey, ez])


def euler_from_rotation(r: np.ndarray) -> np.ndarray:
    """[xi, eta, zeta] of R = Rz Ry Rx, with |eta| < pi/2."""
    eta = -math.asin(min(max(float(r[2, 0]), -1.0), 1.0))
    xi = math.atan2(r[2, 1], r[2, 2])
    zeta = math.atan2(r[1, 0], r[0, 0])
    return np.array([xi, eta, zeta])


@dataclass(frozen=True)
class Frames:
    """Fixed geometry derived once from :class:`Geometry`, arrays indexed by leg."""

    base_vertices: np.ndarray  # (3, 3) B_i
    edge_mid: np.ndarray  # (3, 3) M_i, midpoint of the edge of leg i (swing axis point)
    edge_dir: np.ndarray  # (3, 3) e_i, unit along the swing axis (B_{i+1} -> B_{i+2})
    edge_out: np.ndarray  # (3, 3) o_i, horizontal unit normal of the edge, outward
    plate_local: np.ndarray  # (3, 3) a_i, input points in the plate frame


@lru_cache(maxsize=64)
def frames(g: Geometry) -> Frames:
    """Base and plate points of the octahedral arrangement (see prototype.toml).

    Cached per geometry (a frozen, hashable dataclass); the arrays are read-only.
    """
    ang_b = np.pi + TWO_PI_3 * np.arange(N_LEGS)
    rb = 2.0 * g.base_inradius
    b = np.column_stack([rb * np.cos(ang_b), rb * np.sin(ang_b), np.zeros(N_LEGS)])
    j, k = (np.arange(N_LEGS) + 1) % N_LEGS, (np.arange(N_LEGS) + 2) % N_LEGS
    mid = 0.5 * (b[j] + b[k])
    e = (b[k] - b[j]) / np.linalg.norm(b[k] - b[j], axis=1)[:, None]
    out = mid / np.linalg.norm(mid, axis=1)[:, None]
    ang_a = TWO_PI_3 * np.arange(N_LEGS)
    a = np.column_stack([g.plate_circumradius * np.cos(ang_a),
                         g.plate_circumradius * np.sin(ang_a), np.zeros(N_LEGS)])
    arrays = (b, mid, e, out, a)
    for arr in arrays:
        arr.setflags(write=False)
    return Frames(*arrays)


def input_points(g: Geometry, pose: np.ndarray) -> np.ndarray:
    """World coordinates of A_1..A_3 for pose P_o, shape (3, 3) (row i = A_i)."""
    pose = np.asarray(pose, dtype=float)
    r = rotation(*pose[3:6])
    return pose[:3] + frames(g).plate_local @ r.T


def nominal_pose(g: Geometry) -> np.ndarray:
    """Plate horizontal and centred at the nominal height."""
    return np.array([0.0, 0.0, g.nominal_height, 0.0, 0.0, 0.0])


def singular_pose(g: Geometry) -> np.ndarray:
    """The Fig 2(a) pose: nominal height, tilted by eta* about y (plate plane contains edge 1)."""
    return np.array([0.0, 0.0, g.nominal_height, 0.0, g.singular_eta, 0.0])
