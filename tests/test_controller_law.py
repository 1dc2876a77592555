"""The C control law, through the FMU, against the Python reference models.control.

Each FMU instance is stepped with fmpy's low-level API over one sample period per pose, so
every doStep applies exactly one sample; the joint targets must match
models.control.joint_targets to 1e-9 rad."""

from __future__ import annotations

import numpy as np
import pytest

from controller.build import ensure_controller_fmus
from controller.variables import FORCE_INPUTS, JOINT_OUTPUTS, LAW_CODES, POSE_INPUTS
from fmus.slave import OK, FMUSlave
from models.control import joint_targets
from models.geometry import nominal_pose
from models.kinematics import leg_points
from models.parameters import load_params
from models.statics import SIDES, internal_coupling, internal_rows

P = load_params()
TS = P.controller.sample_period
#: these tests are of the proportional law (and the FMU's mechanics): pinned, whatever the
#: default of prototype.toml [controller] law (the accumulating law: test_controller_laws.py)
PROPORTIONAL = LAW_CODES["proportional"]
N_RANDOM = 1000


@pytest.fixture(scope="module")
def fmus():
    return ensure_controller_fmus()


def random_cases(n: int, seed: int):
    """Poses in the moderate box around the nominal pose, forces +-20 N."""
    rng = np.random.default_rng(seed)
    poses = np.column_stack([
        rng.uniform(-0.03, 0.03, n), rng.uniform(-0.03, 0.03, n), rng.uniform(0.06, 0.11, n),
        np.radians(rng.uniform(-15.0, 15.0, (n, 3)))])
    forces = rng.uniform(-20.0, 20.0, (n, 3))
    return poses, forces


def run_samples(c: FMUSlave, poses, forces):
    """One doStep of one sample period per row: (joint targets (n, 9), status (n,))."""
    q = np.empty((len(poses), 9))
    status = np.empty(len(poses), dtype=int)
    for i, (pose, f) in enumerate(zip(poses, forces, strict=True)):
        c.set(**dict(zip(POSE_INPUTS, pose, strict=True)),
              **dict(zip(FORCE_INPUTS, f, strict=True)))
        assert c.step(h=TS) == OK, c.messages[-1:]
        q[i] = c.get_reals(JOINT_OUTPUTS)
        status[i] = c.get("status")[0]
    return q, status


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_random_poses_match_python_reference(fmus, version):
    poses, forces = random_cases(N_RANDOM, seed=4)
    rng = np.random.default_rng(5)
    k_i_n_per_mm = rng.uniform(5.0, 30.0, 3)  # unequal channels catch a swapped k
    ref = np.array([joint_targets(P, pose, f, k_i_n_per_mm * 1e3)
                    for pose, f in zip(poses, forces, strict=True)])  # raises if out of range
    with FMUSlave(fmus[version]) as c:
        assert c.initialize(law=PROPORTIONAL,
                            **{f"k_i{i + 1}_n_per_mm": k for i, k in enumerate(k_i_n_per_mm)},
                            max_correction=np.inf) == OK
        q, status = run_samples(c, poses, forces)
    assert np.all(status == 0)
    assert np.max(np.abs(q - ref)) < 1e-9
    # The correction is not negligible: the test would see a wrong sign or gain.
    rigid = np.array([joint_targets(P, pose, f, 1.0, feedback=False)
                      for pose, f in zip(poses, forces, strict=True)])
    assert np.median(np.max(np.abs(rigid - ref), axis=1)) > 1e-3


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_correction_bound_scales_like_reference(fmus, version):
    poses, forces = random_cases(200, seed=6)
    bound = 0.4e-3  # 20 N / 15 N/mm = 1.33 mm: most samples are scaled down
    ref = np.array([joint_targets(P, pose, f, P.controller.k_i, max_correction=bound)
                    for pose, f in zip(poses, forces, strict=True)])
    with FMUSlave(fmus[version]) as c:
        assert c.initialize(law=PROPORTIONAL, max_correction=bound) == OK
        q, status = run_samples(c, poses, forces)
        dpi = c.get_reals(["dP_i1", "dP_i2", "dP_i3"])
    assert np.max(np.abs(q - ref)) < 1e-9
    assert np.mean(status == 1) > 0.5  # status BOUNDED reported
    assert max(abs(d) for d in dpi) == pytest.approx(bound, rel=1e-12)


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_feedback_off_and_non_redundant(fmus, version):
    poses, forces = random_cases(50, seed=7)
    off = np.array([joint_targets(P, pose, f, 1.0, feedback=False)
                    for pose, f in zip(poses, forces, strict=True)])
    with FMUSlave(fmus[version]) as c:
        assert c.initialize(law=PROPORTIONAL, feedback=False) == OK
        q, _ = run_samples(c, poses, forces)
        assert c.get("swings_driven")[0]  # redundant by default
    assert np.max(np.abs(q - off)) < 1e-9
    on = np.array([joint_targets(P, pose, f, P.controller.k_i)
                   for pose, f in zip(poses, forces, strict=True)])
    with FMUSlave(fmus[version]) as c:
        assert c.initialize(law=PROPORTIONAL, redundant=False) == OK
        q, _ = run_samples(c, poses, forces)
        assert not c.get("swings_driven")[0]
    # Same law; the plant leaves the swings free (the six motor targets are what counts).
    assert np.max(np.abs(q - on)) < 1e-9


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_integral_term_law(fmus, version):
    """dP_n = u_n + z_n, z_n = z_{n-1} + T_s u_n / T_I; no integration while bounded."""
    t_i, bound = 0.1, 1.2e-3
    k = P.controller.k_i
    pose = nominal_pose(P.geometry)
    f = np.array([6.0, -3.0, 1.0])
    z, expected = np.zeros(3), []
    for _ in range(12):
        u = f / k
        zc = z + TS * u / t_i
        d = u + zc
        peak = np.max(np.abs(d))
        if peak > bound:
            d = d * (bound / peak)
        else:
            z = zc
        expected.append(d)
    with FMUSlave(fmus[version]) as c:
        assert c.initialize(law=PROPORTIONAL, integral=True, integral_time=t_i,
                            max_correction=bound,
                            **dict(zip(POSE_INPUTS, pose, strict=True))) == OK
        c.set(**dict(zip(FORCE_INPUTS, f, strict=True)))
        got = []
        for _ in range(12):
            c.step(h=TS)
            got.append(c.get_reals(["dP_i1", "dP_i2", "dP_i3"]))
        q = c.get_reals(JOINT_OUTPUTS)
    np.testing.assert_allclose(got, expected, rtol=0, atol=1e-15)
    assert np.max(np.abs(expected[-1])) == pytest.approx(bound)  # reached the bound
    # The integrator acted: the first sample already exceeds the proportional part.
    assert got[0][0] == pytest.approx(f[0] / k * (1 + TS / t_i), rel=1e-12)
    # The joint targets are those of the correction actually applied.
    ref = joint_targets(P, pose, np.asarray(expected[-1]) * k, k)
    assert np.max(np.abs(np.asarray(q) - ref)) < 1e-9


def side_lengths(points):
    return np.array([np.linalg.norm(points[k] - points[j]) for j, k in SIDES])


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_correction_is_negative_feedback(fmus, version):
    """A reading on one channel alone lengthens that side of the target triangle.

    Plant model: the reading is k_s times the compression of each side, compression of side
    jk = -(change of |A_k - A_j|) of the corrected vs the rigid targets (the legs hold the
    plate at their targets). The change is measured from the FMU's joint targets through
    the legs' forward kinematics, so it checks the C sign conventions end to end.
    """
    k = P.controller.k_i
    pose = nominal_pose(P.geometry) + [0.01, -0.005, 0.0, 0.05, -0.08, 0.1]
    with FMUSlave(fmus[version]) as c:
        assert c.initialize(law=PROPORTIONAL, **dict(zip(POSE_INPUTS, pose, strict=True))) == OK

        def targets(f):
            c.set(**dict(zip(FORCE_INPUTS, f, strict=True)))
            c.step(h=TS)
            return leg_points(P, np.array(c.get_reals(JOINT_OUTPUTS)))

        rigid = side_lengths(targets([0.0, 0.0, 0.0]))
        m_fmu = np.empty((3, 3))
        for ch in range(3):
            for f_old in (2.0, -2.0):
                f = np.zeros(3)
                f[ch] = f_old
                dlen = side_lengths(targets(f)) - rigid
                assert np.sign(dlen[ch]) == np.sign(f_old)  # compressed side is relieved
                for ks_over_k in (0.1, 0.5, 0.9):
                    f_new = f - ks_over_k * k * dlen
                    assert abs(f_new[ch]) < abs(f_old)
            m_fmu[:, ch] = dlen / (f_old / k)  # d length / dP_i, per unit correction
    # The loop gain is N N^T (models.statics.internal_coupling), positive definite.
    pts = leg_points(P, joint_targets(P, pose, [0, 0, 0], k))
    np.testing.assert_allclose(m_fmu, internal_coupling(pts), atol=2e-3)
    n = internal_rows(pts)
    assert np.all(np.linalg.eigvalsh(n @ n.T) > 0)


def test_closed_loop_eigenvalues():
    """Eigenvalues of the sampled loop for a plant of side stiffness k_s.

    One correction step from the rigid targets maps a reading f to (I - k_s N N^T / k) f.
    N N^T has eigenvalues 3, 1.5, 1.5 for the equilateral plate, so that map is inside the
    unit circle for 0 < k_s / k < 2/3 and NOT at k_s = k (eigenvalue -2). The paper's law
    recomputes the correction from fresh targets every sample: f_{n+1} = f_d - (k_s/k)
    N N^T f_n, stable for k_s / k < 1/3. Both bounds are asserted, so a change of the
    coupling (or of the gain convention) shows up here.
    """
    pts = leg_points(P, joint_targets(P, nominal_pose(P.geometry), [0, 0, 0], 1.0))
    m = internal_coupling(pts)
    lam = np.linalg.eigvalsh(m)
    np.testing.assert_allclose(lam, [1.5, 1.5, 3.0], atol=1e-9)
    for ratio, inside in ((0.3, True), (0.6, True), (0.7, False), (1.0, False)):
        rho = np.max(np.abs(np.linalg.eigvals(np.eye(3) - ratio * m)))
        assert (rho < 1.0) == inside, (ratio, rho)
    for ratio, inside in ((0.3, True), (0.34, False)):
        rho = np.max(np.abs(np.linalg.eigvals(-ratio * m)))
        assert (rho < 1.0) == inside, (ratio, rho)
