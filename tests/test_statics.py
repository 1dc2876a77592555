"""Statics of internal forces: eq (12) against mechanics, the G_o / G_i split, the correction."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from models import SingularConfigurationError, input_points, load_params, nominal_pose
from models.control import bounded_internal_displacement, corrected_points, joint_targets
from models.statics import (
    corrected_targets,
    grasp_matrix,
    grasp_matrix_t,
    internal_coupling,
    internal_rows,
    leg_forces,
    side_length_jacobian,
)

coords = st.floats(-0.2, 0.2, allow_nan=False)
triangles = st.lists(st.tuples(coords, coords, coords), min_size=3, max_size=3).map(np.array)


def well_shaped(a) -> bool:
    """Not degenerate: no side shorter than 1 mm and a shape quality above 1e-3."""
    sides = [np.linalg.norm(a[k] - a[j]) for j, k in ((0, 1), (0, 2), (1, 2))]
    return min(sides) > 1e-3 and quality(a) > 1e-3


def quality(a):
    """Area over the square of the longest side: 0 for degenerate triangles, 0.43 equilateral."""
    sides = [np.linalg.norm(a[k] - a[j]) for j, k in ((0, 1), (0, 2), (1, 2))]
    area = 0.5 * np.linalg.norm(np.cross(a[1] - a[0], a[2] - a[0]))
    return area / max(max(sides) ** 2, 1e-300)


@settings(max_examples=300, deadline=None)
@given(triangles, st.tuples(coords, coords, coords).map(np.array))
def test_gt_is_invertible_for_every_non_degenerate_triangle(a, centre):
    if not well_shaped(a):
        return
    gt = grasp_matrix_t(a, centre)
    assert np.linalg.matrix_rank(gt) == 9
    f = np.linspace(-1, 1, 9)
    assert np.abs(leg_forces(a, centre, (gt @ f)[:6], (gt @ f)[6:]) - f).max() < 1e-6


def test_collinear_points_are_refused():
    a = np.array([[0.0, 0, 0], [0.1, 0, 0], [0.2, 0, 0]])
    with pytest.raises(SingularConfigurationError, match="collinear"):
        leg_forces(a, np.zeros(3), np.zeros(6), np.zeros(3))
    with pytest.raises(SingularConfigurationError, match="A_1 and A_2 coincide"):
        internal_rows(np.array([[0.0, 0, 0], [0.0, 0, 0], [0.2, 0, 0]]))


@settings(max_examples=200, deadline=None)
@given(triangles, st.lists(st.floats(-50, 50), min_size=9, max_size=9).map(np.array))
def test_rows_1_to_6_are_net_force_and_moment(a, f):
    if not well_shaped(a):
        return
    centre = a.mean(axis=0) + [0.01, -0.02, 0.03]
    forces = f.reshape(3, 3)
    net_f = forces.sum(axis=0)
    net_m = sum(np.cross(a[i] - centre, forces[i]) for i in range(3))
    gtf = grasp_matrix_t(a, centre) @ f
    assert np.abs(gtf[:3] - net_f).max() < 1e-9
    assert np.abs(gtf[3:6] - net_m).max() < 1e-9


def test_internal_forces_compression_positive():
    a = input_points(load_params().geometry, nominal_pose(load_params().geometry))
    e12 = (a[1] - a[0]) / np.linalg.norm(a[1] - a[0])
    squeeze = np.concatenate([e12, -e12, np.zeros(3)])  # A1 pushed to A2, A2 to A1
    fi = internal_rows(a) @ squeeze
    assert fi[0] == pytest.approx(2.0) and fi[0] > 0


def _plate():
    g = load_params().geometry
    pose = np.array([0.01, -0.02, 0.09, 0.1, -0.2, 0.3])
    return input_points(g, pose), pose[:3]


def test_internal_displacement_changes_no_external_coordinate():
    a, c = _plate()
    go, gi = grasp_matrix(a, c)
    assert np.abs(go.T @ gi).max() < 1e-12  # no net force or moment: orthogonal to rigid motion
    rng = np.random.default_rng(0)
    dp = gi @ rng.normal(size=3) * 1e-3
    rigid = np.linalg.lstsq(go, dp, rcond=None)[0]  # best rigid motion explaining dp
    assert np.abs(rigid).max() < 1e-12
    # and the decomposition dP = G^-1 dp puts it all in the internal part
    dpo = np.linalg.solve(np.hstack([go, gi]), dp)
    assert np.abs(dpo[:6]).max() < 1e-12


def test_internal_displacement_changes_the_sides_as_it_should():
    """Side lengths after a finite internal displacement, against L G_i = -N N^T."""
    a, c = _plate()
    _, gi = grasp_matrix(a, c)
    sides = lambda pts: np.array([np.linalg.norm(pts[k] - pts[j])  # noqa: E731
                                  for j, k in ((0, 1), (0, 2), (1, 2))])
    for k in range(3):
        d_pi = np.eye(3)[k] * 1e-7
        moved = a + (gi @ d_pi).reshape(3, 3)
        change = sides(moved) - sides(a)
        predicted = side_length_jacobian(a) @ gi @ d_pi
        assert np.abs(change - predicted).max() < 1e-6 * 1e-7
    # side jk shortens by 2 dP_jk, the others by the cosine coupling of the triangle
    assert np.allclose(side_length_jacobian(a) @ gi, -internal_coupling(a), atol=1e-15)
    assert np.allclose(np.diag(internal_coupling(a)), 2.0)


def test_virtual_work_f_dp_equals_F_dP():
    a, c = _plate()
    rng = np.random.default_rng(1)
    f, dP = rng.normal(size=9), rng.normal(size=9)
    gt = grasp_matrix_t(a, c)
    assert (gt @ f) @ dP == pytest.approx(f @ (gt.T @ dP), rel=1e-12)


def test_correction_is_negative_feedback():
    """Reading f = k_s * side compression of the commanded points (no lag). One corrected
    sample reduces a reading on each channel alone for k_s < k; the sampled loop
    f <- (I - k_s/k N N^T) f converges iff k_s/k * max eig(N N^T) < 2, i.e. k_s < 2k/3
    for the equilateral plate (eigenvalues 3, 1.5, 1.5): the coupling matrix, not k alone,
    sets the stability boundary (docs/conventions.md)."""
    a, _ = _plate()
    k = 15e3
    lam = np.linalg.eigvalsh(internal_coupling(a))
    assert np.allclose(lam, [1.5, 1.5, 3.0])
    for k_s in (2e3, 6e3, 9.9e3, 14e3):
        for ch in range(3):
            f = np.eye(3)[ch] * 10.0
            p_star = corrected_targets(a, f, k)
            compression = -side_length_jacobian(a) @ (p_star - a).ravel()
            f_new = f + k_s * compression
            assert abs(f_new[ch]) < abs(f[ch])
            assert np.allclose(f_new, (np.eye(3) - k_s / k * internal_coupling(a)) @ f)
    for k_s, stable in ((9.9e3, True), (10.1e3, False)):
        rho = max(abs(np.linalg.eigvals(np.eye(3) - k_s / k * internal_coupling(a))))
        assert (rho < 1.0) == stable


def test_control_law_reference():
    p = load_params()
    pose = nominal_pose(p.geometry)
    assert np.abs(joint_targets(p, pose, [0, 0, 0], 15e3) - joint_targets(
        p, pose, [5.0, -3.0, 2.0], 15e3, feedback=False)).max() == 0.0
    dpi = bounded_internal_displacement([30.0, -15.0, 0.0], 15e3, max_correction=1e-3)
    assert np.allclose(dpi, [1e-3, -0.5e-3, 0.0])  # scaled down uniformly to the bound
    a = input_points(p.geometry, pose)
    assert np.allclose(corrected_points(p, pose, [1e-3, 0, 0]),
                       corrected_targets(a, [15.0, 0, 0], 15e3), atol=1e-15)
    with pytest.raises(ValueError, match="gain k_i must be positive"):
        joint_targets(p, pose, [1, 0, 0], -1.0)
