"""The reduced plate in Exudyn: an ObjectFFRFreducedOrder with the plant's read-outs, and the
sensor bench (hub clamped) that calibrates it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...geometry import rotation
from ...statics import GRAVITY
from .reduced import _FFRF_KEYS, ReducedPlate
from .response import _signal_matrix, unit_internal_loads


def slit_stiffness_damping(sensor) -> float:
    """Stiffness-proportional damping [s] of the modal coordinates: the slit flexures' damping
    over their stiffness (``Params.sensor``; prototype.toml: 0.05 N s/mm / 200 N/mm =
    2.5e-4 s), so that the FE plate's internal modes decay as the spring plate's do."""
    return sensor.slit_damping / sensor.slit_stiffness


@dataclass
class FEPlateHandles:
    """Exudyn handles of the FE plate and what the read-outs need. The names the plant's
    read-outs share with the spring plate's handles (models.plant.builder.PlateHandles):
    ``mPads``, ``nHub``, ``oHub``, ``mHub``, ``lForce``, ``lTorque``."""

    reduced: ReducedPlate
    nRef: int  # rigid reference node: the hub frame (plate centre)
    nModal: int  # NodeGenericODE2 of the modal coordinates
    oPlate: int  # ObjectFFRFreducedOrder
    mPads: list  # MarkerSuperElementPosition per pad: attach the legs' spherical joints here
    mHub: int  # MarkerNodeRigid on the reference node: hub frame (payload, external wrench)
    lForce: int  # external force on the hub [N], world (-1 if clamped)
    lTorque: int  # external torque on the hub [N m], world (-1 if clamped)
    lGravity: int  # -1 without gravity
    oClamps: list  # coordinate constraints of the clamped hub (bench), else []
    payload_mass: float
    kind: str = "fe"
    signal: str = "gauge"  # the plant's raw signal: "gauge" bridges or pad "extension"
    i_ref: np.ndarray | None = None  # (6,) ODE2 indices of the reference node (after Assemble)
    i_modal: np.ndarray | None = None  # (m,) ODE2 indices of the modal coordinates
    ref0: np.ndarray | None = None  # (6,) reference coordinates of the reference node
    pad_modes_: np.ndarray | None = None  # (9, m) cached pad mode shapes

    @property
    def nHub(self) -> int:
        return self.nRef

    @property
    def oHub(self) -> int:
        return self.oPlate

    def index(self, mbs) -> None:
        """Coordinate indices (after ``mbs.Assemble()``): read-outs then come straight from
        the coordinate vector."""
        self.i_ref = np.asarray(mbs.systemData.GetNodeLTGODE2(self.nRef), dtype=int)
        self.i_modal = np.asarray(mbs.systemData.GetNodeLTGODE2(self.nModal), dtype=int)
        self.ref0 = np.asarray(mbs.GetNode(self.nRef)["referenceCoordinates"], dtype=float)
        self.pad_modes_ = self.reduced.pad_modes()

    def modal_coordinates(self, mbs) -> np.ndarray:
        return np.asarray(mbs.GetNodeOutput(self.nModal, _exu().OutputVariableType.Coordinates))

    def modal_indices(self, mbs) -> np.ndarray:
        """Global ODE2 indices of the modal coordinates (after Assemble), for readings from a
        coordinate vector without Exudyn calls."""
        return np.asarray(mbs.systemData.GetNodeLTGODE2(self.nModal), dtype=int)

    def raw_signal(self, mbs, signal: str = "gauge") -> np.ndarray:
        """Raw sensor signal (3,): gauge bridges [strain] or side-length changes [m]."""
        return _signal_matrix(self.reduced, signal) @ self.modal_coordinates(mbs)

    def signal_matrix(self) -> np.ndarray:
        """(3, m): the plant's raw signal per modal coordinate (:attr:`signal`)."""
        return _signal_matrix(self.reduced, self.signal)

    def signal_from_coordinates(self, x: np.ndarray, indices: np.ndarray | None = None,
                                signal: str | None = None) -> np.ndarray:
        """Raw signal (default :attr:`signal`) from an ODE2 coordinate vector x (indices
        default :attr:`i_modal`)."""
        idx = self.i_modal if indices is None else indices
        return _signal_matrix(self.reduced, signal or self.signal) @ np.asarray(x)[idx]

    def pad_positions(self, mbs) -> np.ndarray:
        """Pad centres (3, 3) [m], world."""
        pos = _exu().OutputVariableType.Position
        return np.array([mbs.GetMarkerOutput(m, pos) for m in self.mPads])

    def pad_positions_from(self, x: np.ndarray) -> np.ndarray:
        """Pad centres (3, 3) [m], world, from an ODE2 coordinate vector (Rxyz reference
        node; :meth:`index` first): c + R (a_i + Phi_i q)."""
        from exudyn.rigidBodyUtilities import RotXYZ2RotationMatrix

        x = np.asarray(x)
        r = self.ref0 + x[self.i_ref]
        rot = np.asarray(RotXYZ2RotationMatrix(r[3:6]))
        local = self.reduced.pad_points + (self.pad_modes_ @ x[self.i_modal]).reshape(3, 3)
        return r[:3] + local @ rot.T


def _exu():
    import exudyn

    return exudyn


def add_fe_plate(mbs, reduced: ReducedPlate, pose, payload_mass: float = 0.0,
                 gravity: bool = True, clamp_hub: bool = False, *,
                 payload_gyration_radius: float | None = None,
                 stiffness_damping: float | None = None,
                 node_type: str = "Rxyz") -> FEPlateHandles:
    """Add the reduced plate at ``pose`` (6,) [x, y, z, xi, eta, zeta], R = Rz Ry Rx.

    The payload (COM at the plate centre, as the spring plate's hub) is rigidly fixed to the
    hub, which does not deform in any mode, so it is added to the body's rigid-body mass
    terms: no extra body, no constraint. ``clamp_hub`` fixes the reference node (the sensor
    bench). ``node_type`` 'Rxyz' (as the project's hub) or 'EP' (Euler parameters).
    ``payload_gyration_radius`` [m] and ``stiffness_damping`` [s]
    (:func:`slit_stiffness_damping`) default to the package's parameter files (plant.toml
    [plate], prototype.toml [sensor]).
    """
    if payload_gyration_radius is None:
        from ..params import load_plant_params

        payload_gyration_radius = load_plant_params().plate.payload_gyration_radius
    if stiffness_damping is None:
        from ...parameters import load_params

        stiffness_damping = slit_stiffness_damping(load_params().sensor)
    exu = _exu()
    import exudyn.itemInterface as ei

    pose = np.asarray(pose, dtype=float)
    if pose.shape != (6,) or not np.all(np.isfinite(pose)):
        raise ValueError(f"pose must be 6 finite numbers [x y z xi eta zeta], got {pose!r}")
    if not payload_mass >= 0.0:
        raise ValueError(f"payload_mass = {payload_mass!r} kg must be >= 0")
    red = reduced
    rot = rotation(*pose[3:6])
    m = red.n_modes
    if node_type == "Rxyz":
        from exudyn.rigidBodyUtilities import RotationMatrix2RotXYZ

        nRef = mbs.AddNode(ei.NodeRigidBodyRxyz(
            referenceCoordinates=[*map(float, pose[:3]), *map(float, RotationMatrix2RotXYZ(rot))],
            initialVelocities=[0.0] * 6))
    elif node_type == "EP":
        from exudyn.rigidBodyUtilities import RotationMatrix2EulerParameters

        nRef = mbs.AddNode(ei.NodeRigidBodyEP(
            referenceCoordinates=[*map(float, pose[:3]),
                                  *map(float, RotationMatrix2EulerParameters(rot))],
            initialVelocities=[0.0] * 7))
    else:
        raise ValueError(f"node_type = {node_type!r}; allowed 'Rxyz', 'EP'")
    nModal = mbs.AddNode(ei.NodeGenericODE2(numberOfODE2Coordinates=m,
                                            referenceCoordinates=[0.0] * m,
                                            initialCoordinates=[0.0] * m,
                                            initialCoordinates_t=[0.0] * m))
    m_tot = red.mass + payload_mass
    com = red.center_of_mass * red.mass / m_tot
    inertia = red.inertia + payload_mass * payload_gyration_radius ** 2 * np.eye(3)

    def mc(a):
        c = exu.MatrixContainer()
        c.SetWithDenseMatrix(np.asarray(a, float), useDenseMatrix=True)
        return c

    kw = {k: red.ffrf[k] for k in _FFRF_KEYS}
    oPlate = mbs.AddObject(ei.ObjectFFRFreducedOrder(
        nodeNumbers=[nRef, nModal], massMatrixReduced=mc(red.mass_modal),
        stiffnessMatrixReduced=mc(red.stiffness),
        dampingMatrixReduced=mc(stiffness_damping * red.stiffness),
        modeBasis=red.node_modes, referencePositions=red.node_positions.reshape(-1),
        mass=float(m_tot), inertia=inertia, centerOfMass=com, computeFFRFterms=True,
        visualization=ei.VObjectFFRFreducedOrder(show=False), **kw))
    mPads = [mbs.AddMarker(ei.MarkerSuperElementPosition(
        bodyNumber=oPlate, meshNodeNumbers=[int(k) for k in red.pad_nodes[i]],
        weightingFactors=[float(w) for w in red.pad_weights[i]])) for i in range(3)]
    mHub = mbs.AddMarker(ei.MarkerNodeRigid(nodeNumber=nRef))
    lG = -1
    if gravity:
        lG = mbs.AddLoad(ei.LoadMassProportional(
            markerNumber=mbs.AddMarker(ei.MarkerBodyMass(bodyNumber=oPlate)),
            loadVector=[0.0, 0.0, -GRAVITY]))
    clamps, lF, lT = [], -1, -1
    if clamp_hub:
        nG = mbs.AddNode(ei.NodePointGround())
        mG = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=nG, coordinate=0))
        n_rigid = 6 if node_type == "Rxyz" else 7
        for k in range(n_rigid):
            mk = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=nRef, coordinate=k))
            clamps.append(mbs.AddObject(ei.CoordinateConstraint(markerNumbers=[mG, mk])))
    else:
        lF = mbs.AddLoad(ei.LoadForceVector(markerNumber=mHub, loadVector=[0.0, 0.0, 0.0]))
        lT = mbs.AddLoad(ei.LoadTorqueVector(markerNumber=mHub, loadVector=[0.0, 0.0, 0.0]))
    return FEPlateHandles(red, int(nRef), int(nModal), int(oPlate), [int(m) for m in mPads],
                          int(mHub), int(lF), int(lT), int(lG), [int(c) for c in clamps],
                          float(payload_mass))


def set_external_wrench(mbs, h: FEPlateHandles, wrench) -> None:
    """Force [N] and torque [N m] (6,) on the hub centre, world axes."""
    w = np.asarray(wrench, dtype=float)
    if h.lForce < 0:
        raise ValueError("the hub is clamped: no external wrench on it")
    mbs.SetLoadParameter(h.lForce, "loadVector", list(map(float, w[:3])))
    mbs.SetLoadParameter(h.lTorque, "loadVector", list(map(float, w[3:])))


def _static_settings(tolerance: float = 1e-12):
    exu = _exu()
    ss = exu.SimulationSettings()
    ss.staticSolver.newton.relativeTolerance = tolerance
    ss.staticSolver.newton.absoluteTolerance = 1e-14
    ss.staticSolver.verboseMode = 0
    ss.staticSolver.numberOfLoadSteps = 1
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.solution.file.write = False
    return ss


def build_bench(reduced: ReducedPlate, pose=None):
    """The plate alone, hub clamped, a force load on every pad: (SC, mbs, handles, loads)."""
    exu = _exu()
    import exudyn.itemInterface as ei

    pose = np.zeros(6) if pose is None else np.asarray(pose, float)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    h = add_fe_plate(mbs, reduced, pose, payload_mass=0.0, gravity=False, clamp_hub=True)
    loads = [mbs.AddLoad(ei.LoadForceVector(markerNumber=m, loadVector=[0.0, 0.0, 0.0]))
             for m in h.mPads]
    mbs.Assemble()
    return SC, mbs, h, loads


def bench_signals(reduced: ReducedPlate, pad_forces, pose=None) -> dict[str, np.ndarray]:
    """Exudyn static solve on the bench: raw signals {'gauge', 'extension'} (3, n) and the
    modal coordinates 'q' (m, n) for pad forces (9, n) [N] in world axes."""
    SC, mbs, h, loads = build_bench(reduced, pose)
    pf = np.asarray(pad_forces, dtype=float).reshape(9, -1)
    out = {"gauge": [], "extension": [], "q": []}
    ss = _static_settings()
    for col in pf.T:
        for lo, f in zip(loads, col.reshape(3, 3), strict=True):
            mbs.SetLoadParameter(lo, "loadVector", list(map(float, f)))
        if not mbs.SolveStatic(ss):
            raise RuntimeError(f"static solve of the FE sensor bench failed for pad forces "
                               f"{col.tolist()}")
        q = h.modal_coordinates(mbs)
        out["q"].append(q)
        out["gauge"].append(reduced.gauge_matrix @ q)
        pads = h.pad_positions(mbs)
        lengths = np.linalg.norm(pads[[1, 2, 2]] - pads[[0, 0, 1]], axis=1)
        a0 = reduced.pad_points
        out["extension"].append(lengths - np.linalg.norm(a0[[1, 2, 2]] - a0[[0, 0, 1]], axis=1))
    return {k: np.array(v).T for k, v in out.items()}


def calibration_matrix_fe(reduced: ReducedPlate, signal: str = "gauge") -> np.ndarray:
    """C (3, 3) the way the sensor is calibrated: on the Exudyn bench (hub clamped), the three
    unit internal loads f = G^-T [0; e_k] at the pads; C = F D^-1 = D^-1 (F = I)."""
    d = bench_signals(reduced, unit_internal_loads(reduced))[signal]
    return np.linalg.inv(d)


