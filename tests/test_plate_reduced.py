"""The committed reduced body (no ngsolve): size, stiffness, Exudyn against the reduced
stiffness, Fig 10 from geometry, a dynamic smoke test."""

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np
import pytest

from models.geometry import input_points, rotation
from models.parameters import load_params
from models.plant import plate_fe as P
from models.plant.plate_fe.body import _static_settings
from models.statics import GRAVITY, leg_forces


@pytest.fixture(scope="module")
def reduced():
    return P.default_reduced()


@pytest.fixture(scope="module")
def design():
    return P.load_design()

POSE = np.array([0.01, -0.02, 0.09, 0.2, -0.3, 0.4])  # an arbitrary tilted pose


def test_committed_body_is_small_and_current(reduced, design):
    assert P.body_path(design).stat().st_size < 200_000
    assert reduced.design_hash == design.hash(0)
    assert reduced.n_modes == 18
    assert reduced.node_positions.shape == (16, 3)
    np.testing.assert_allclose(reduced.pad_points, P.pad_points(design))
    # the marker weights put each pad marker at its bore centre exactly
    for i in range(3):
        c = reduced.pad_weights[i] @ reduced.node_positions[reduced.pad_nodes[i]]
        np.testing.assert_allclose(c, reduced.pad_points[i], atol=1e-12)
    # the hub does not deform in any mode (it is the reference frame)
    hub = reduced.node_modes.reshape(-1, 3, 18)[reduced.hub_nodes]
    assert np.abs(hub).max() < 1e-12 * np.abs(reduced.node_modes).max()


def test_side_stiffness_in_the_working_range(reduced):
    ks = P.side_stiffness(reduced) / 1e3  # N/mm
    print("side stiffness [N/mm]\n", np.round(ks, 1))
    assert np.all((150 < np.diag(ks)) & (np.diag(ks) < 1000))
    np.testing.assert_allclose(ks, ks.T, rtol=0, atol=1e-6 * np.abs(ks).max())
    assert np.ptp(np.diag(ks)) < 0.03 * np.mean(np.diag(ks))  # 3-fold symmetry (mesh)
    off = ks[~np.eye(3, dtype=bool)]
    assert np.all(np.abs(off) < 0.1 * np.mean(np.diag(ks)))


def test_exudyn_static_matches_reduced_stiffness(reduced):
    # 0.01 N / 0.01 N m: small enough for the geometrically exact pad distances below to
    # agree with the linear map (at 1 N m the plate tilts by ~0.1 mm at the pads, and the
    # chords' second-order term is 40 times the moment's tiny linear signal)
    loads = 0.01 * np.column_stack([P.unit_internal_loads(reduced),
                                    P.unit_external_loads(reduced)])
    b = P.bench_signals(reduced, loads)
    q = P.modal_response(reduced, loads)
    err = np.abs(b["q"] - q).max() / np.abs(q).max()
    print(f"Exudyn static vs reduced K: max relative difference {err:.2e}")
    assert err < 1e-9
    np.testing.assert_allclose(b["gauge"], reduced.gauge_matrix @ q, rtol=1e-9,
                               atol=1e-9 * np.abs(b["gauge"]).max())
    # side-length change from the marker positions (geometrically exact) vs the linear map:
    # equal to 1e-3 of the internal-load signal (the moment loads' linear signal is tiny, so
    # the exact chords' second-order term of their tilt shows there)
    np.testing.assert_allclose(b["extension"], reduced.extension_matrix @ q, rtol=0,
                               atol=1e-3 * np.abs(b["extension"]).max())
    # and the calibration of the bench equals the one from the reduced stiffness
    np.testing.assert_allclose(P.calibration_matrix_fe(reduced),
                               P.calibration_from_reduced(reduced), rtol=1e-8)


def _static(mbs):
    ss = _static_settings(1e-12)
    assert mbs.SolveStatic(ss)


def test_gravity_and_payload_on_the_clamped_hub(reduced):
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    h = P.add_fe_plate(mbs, reduced, np.zeros(6), payload_mass=2.0, gravity=True,
                       clamp_hub=True)
    mbs.Assemble()
    _static(mbs)
    fz = mbs.GetObjectOutput(h.oClamps[2], exu.OutputVariableType.Force)
    assert abs(abs(fz) - (reduced.mass + 2.0) * GRAVITY) < 1e-6 * (reduced.mass + 2) * 9.81
    # the plate's own weight deforms it as the reduced model says (payload: no modal load)
    g = np.array([0.0, 0.0, -GRAVITY])
    q = np.linalg.solve(reduced.stiffness, reduced.ffrf["mPhitTPsi"].T @ g)
    np.testing.assert_allclose(h.modal_coordinates(mbs), q, rtol=1e-8,
                               atol=1e-10 * np.abs(q).max())


@pytest.fixture(scope="module")
def calibration(reduced):
    return {s: P.calibration_matrix_fe(reduced, s) for s in P.SIGNALS}


def _bench_at_pose(reduced, pose, pad_forces_world, signal, cal):
    b = P.bench_signals(reduced, pad_forces_world, pose)
    return cal[signal] @ b[signal]


@pytest.mark.parametrize("signal", P.SIGNALS)
def test_fig10_internal_loads_read_on_their_own_channel(reduced, calibration, signal):
    """Fig 10 (a): a pure internal load f = G^-T [0; f_i] on the tilted plate (world axes)."""
    p = load_params()
    a = input_points(p.geometry, POSE)
    out = np.column_stack([
        _bench_at_pose(reduced, POSE, leg_forces(a, POSE[:3], np.zeros(6), e), signal,
                       calibration) for e in np.eye(3)])
    print(f"{signal}: readings of unit internal loads (columns)\n", np.round(out, 5))
    assert np.all(np.abs(np.diag(out) - 1) < 0.02)
    assert np.all(np.abs(out[~np.eye(3, dtype=bool)]) < 0.02)


#: Fig 10's external loads on the internal channels, as a fraction of their size: the
#: gauges (the sensor) below 1 %, the pad distances (a check signal) inside the paper's 2 %
EXTERNAL_LIMIT = {"gauge": 0.01, "extension": 0.02}


@pytest.mark.parametrize("signal", P.SIGNALS)
def test_fig10_external_pad_force_fields_do_not_read(reduced, calibration, signal):
    """Fig 10 (b): pad forces of unit external wrenches with zero internal force
    (models.statics.leg_forces), the clamped hub takes the wrench. Moments M count as the
    force M / r_e (r_e = 90 mm circumradius). The gauges below 1 % in every direction: the
    spokes tuned for them (F_x, F_y), the grids across the slit faces' depth (F_z, M_x,
    M_y: the webs' out-of-plane bending cancels in every gauge)."""
    p = load_params()
    a = input_points(p.geometry, POSE)
    r_e = p.geometry.plate_circumradius
    rel = np.column_stack([
        _bench_at_pose(reduced, POSE, leg_forces(a, POSE[:3], w, np.zeros(3)), signal,
                       calibration) / (1.0 if k < 3 else 1.0 / r_e)
        for k, w in enumerate(np.eye(6))])
    print(f"{signal}: readings / size, columns Fx Fy Fz Mx My Mz (world)\n", np.round(rel, 4))
    assert np.abs(rel).max() < EXTERNAL_LIMIT[signal]


def _pads_held(reduced, wrench, pose):
    """Plate at ``pose``, pads held by spherical joints to ground, ``wrench`` on the hub:
    (mbs, handles, forces (9,) the joints apply to the plate)."""
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    h = P.add_fe_plate(mbs, reduced, pose, payload_mass=0.0, gravity=False)
    joints = []
    for m, a in zip(h.mPads, input_points(load_params().geometry, pose), strict=True):
        oG = mbs.AddObject(ei.ObjectGround(referencePosition=list(map(float, a))))
        mG = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=oG, localPosition=[0.0, 0.0, 0.0]))
        joints.append(mbs.AddObject(ei.ObjectJointSpherical(markerNumbers=[mG, m])))
    mbs.Assemble()
    P.set_external_wrench(mbs, h, wrench)
    _static(mbs)
    # the joint's Force output is the force on its second marker (the pad); checked below
    f = np.concatenate([mbs.GetObjectOutput(j, exu.OutputVariableType.Force) for j in joints])
    return mbs, h, f


@pytest.mark.parametrize("signal", P.SIGNALS)
def test_fig10_external_loads_through_the_hub_with_pads_held(reduced, calibration, signal):
    """Fig 10 (c): a wrench on the hub (1 N, 0.1 N m), the three pads held by spherical
    joints (the legs locked). Held pads react with a load whose internal part N f is not
    zero (~1 % here: the hub-to-pad connections are not exactly isotropic); the sensor
    must read that internal part: |reading - N f| below 1 % of the load's size (gauges; pad
    distances 2 %)."""
    from models.statics import internal_rows

    r_e = load_params().geometry.plate_circumradius
    a = input_points(load_params().geometry, POSE)
    err, true = [], []
    for k, w in enumerate(np.eye(6)):
        size = 1.0 if k < 3 else 0.1
        mbs, h, f = _pads_held(reduced, size * w, POSE)
        np.testing.assert_allclose(f.reshape(3, 3).sum(axis=0), -size * w[:3], atol=1e-9)
        fi = internal_rows(a) @ f
        scale = size if k < 3 else size / r_e
        true.append(fi / scale)
        err.append((calibration[signal] @ h.raw_signal(mbs, signal) - fi) / scale)
    err, true = np.array(err).T, np.array(true).T
    print(f"{signal}, pads held, columns Fx Fy Fz Mx My Mz: internal part of the reactions / "
          f"size\n", np.round(true, 4), "\nreading error / size\n", np.round(err, 4))
    assert np.abs(err).max() < EXTERNAL_LIMIT[signal]


def _sprung_plate(red, pose):
    """The plate at ``pose`` with a 1 kg payload under gravity, each pad on a 1e5 N/m
    ground spring (50 N s/m): (SystemContainer, mbs, handles), assembled."""
    p = load_params()
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    h = P.add_fe_plate(mbs, red, pose, payload_mass=1.0, gravity=True)
    for m, a in zip(h.mPads, input_points(p.geometry, pose), strict=True):
        oG = mbs.AddObject(ei.ObjectGround(referencePosition=list(map(float, a))))
        mG = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=oG, localPosition=[0.0, 0.0, 0.0]))
        mbs.AddObject(ei.CartesianSpringDamper(markerNumbers=[mG, m], stiffness=[1e5] * 3,
                                               damping=[50.0] * 3))
    mbs.Assemble()
    return SC, mbs, h


def test_dynamic_smoke_payload_on_sprung_pads(reduced):
    """The plate with a 1 kg payload on three sprung pads under gravity, 0.2 s at 2 ms:
    it settles to the static sag and the hub stays where the springs put it."""
    pose = np.array([0.0, 0.0, 0.0866, 0.0, 0.1, 0.0])
    SC, mbs, h = _sprung_plate(reduced, pose)
    hub0 = np.asarray(mbs.GetNodeOutput(h.nRef, exu.OutputVariableType.Position))
    _static(mbs)
    z_static = mbs.GetNodeOutput(h.nRef, exu.OutputVariableType.Position)[2]
    n = len(mbs.systemData.GetODE2Coordinates())
    mbs.systemData.SetODE2Coordinates(np.zeros(n), exu.ConfigurationType.Initial)
    mbs.systemData.SetODE2Coordinates_t(np.zeros(n), exu.ConfigurationType.Initial)
    ss = exu.SimulationSettings()
    ss.timeIntegration.endTime, ss.timeIntegration.numberOfSteps = 0.4, 200
    ss.timeIntegration.generalizedAlpha.spectralRadius = 0.6
    ss.timeIntegration.newton.useModifiedNewton = True
    ss.timeIntegration.newton.relativeTolerance = 1e-8
    ss.timeIntegration.verboseMode = 0
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.solution.file.write = False
    assert mbs.SolveDynamic(ss)
    hub = mbs.GetNodeOutput(h.nRef, exu.OutputVariableType.Position)
    sag = hub0[2] - z_static
    # springs plus plate: more than the springs' own sag; released from the undeformed state
    # the hub rings about the static sag and has decayed to < 30 % of it after 0.4 s
    assert sag > (reduced.mass + 1.0) * GRAVITY / (3 * 1e5)
    assert abs(hub[2] - z_static) < 0.3 * sag
    assert np.all(np.isfinite(h.raw_signal(mbs)))
    r = np.asarray(mbs.GetNodeOutput(h.nRef, exu.OutputVariableType.RotationMatrix)).reshape(3, 3)
    assert np.abs(r - rotation(*pose[3:])).max() < 5e-3


def _transient(red, wrench):
    """Coordinates of the plate's reference node and the pad centres after 0.1 s on sprung
    pads (1 kg payload, gravity, a wrench step), 2 ms steps."""
    pose = np.array([0.0, 0.0, 0.0866, 0.1, -0.05, 0.2])
    SC, mbs, h = _sprung_plate(red, pose)
    P.set_external_wrench(mbs, h, wrench)
    ss = exu.SimulationSettings()
    ss.timeIntegration.endTime, ss.timeIntegration.numberOfSteps = 0.1, 50
    ss.timeIntegration.newton.relativeTolerance = 1e-10
    ss.timeIntegration.verboseMode = 0
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.solution.file.write = False
    assert mbs.SolveDynamic(ss)
    out = exu.OutputVariableType
    return (np.asarray(mbs.GetNodeOutput(h.nRef, out.Coordinates)), h.pad_positions(mbs),
            h.raw_signal(mbs, "gauge"))


def test_condensed_body_has_the_statics_and_nearly_the_dynamics(reduced):
    """The plant's body (pad rotations condensed out: 9 modal coordinates instead of 18) has
    the same static stiffness and Fig 10 readings exactly, and moves nearly like the full one:
    in a ringing 0.1 s transient the pads agree to 3e-8 m, the gauges to 1.7 % of their
    largest reading (the pad rotations' own inertia, left out)."""
    c = P.condensed(reduced)
    assert c.n_modes == 9
    np.testing.assert_allclose(c.pad_modes(), np.eye(9), atol=1e-9)
    np.testing.assert_allclose(P.side_stiffness(c), P.side_stiffness(reduced), rtol=1e-9)
    for sig in P.SIGNALS:
        np.testing.assert_allclose(P.fig10_table(c, sig)["external_relative"],
                                   P.fig10_table(reduced, sig)["external_relative"], atol=1e-9)
    np.testing.assert_allclose(P.calibration_matrix_fe(c), P.calibration_matrix_fe(reduced),
                               rtol=1e-7)
    wrench = [3.0, -2.0, 5.0, 0.2, -0.1, 0.3]
    full, cond = _transient(reduced, wrench), _transient(c, wrench)
    dpos = np.abs(full[1] - cond[1]).max()
    dsig = np.abs(full[2] - cond[2]).max() / np.abs(full[2]).max()
    print(f"condensed vs full, 0.1 s transient: pads {dpos:.1e} m, gauges {dsig:.1e} relative")
    assert dpos < 1e-7
    assert dsig < 3e-2
