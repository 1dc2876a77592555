"""The Exudyn multibody plant: three five-bar legs on swing frames, geared servos, and the
end-effector plate as a slit-type internal force sensor.

Built by :func:`build_plant` from the two parameter sets (:mod:`models.parameters`,
:mod:`models.plant.params`), returning ``(SC, mbs, PlantHandles)``. SI units, world frame
and joint order as in :mod:`models.kinematics`. What the plant measures is read by
:mod:`models.plant.readouts`, the only read-out path.

Legs. Each leg's open tree, swing frame (hinged about base edge i) -> proximal link j ->
distal link j, is two ``ObjectKinematicTree``s of 3 joints, one per branch j, the second on
a massless copy of the swing frame whose angle a coordinate constraint holds equal to the
first's (the same system as one tree of 5 joints, ``build_plant(split_legs=False)``, to
round-off; 1.1-1.2x faster, because every marker on a tree evaluates its whole tree and the
closures and joints below use 3 tree markers per leg). Each five-bar loop is closed at A_i
by a generic joint that constrains only the two in-plane translations (the out-of-plane one
is identically satisfied by the planar chain: a full revolute or spherical closure would be
redundant). The tip of distal link 1 carries a spherical joint to the corner pad of the
plate, a point-mass node. The same system without the joints
(``build_plant(carried_pads=True)``, spring plate): a point mass on a spherical joint is
that mass carried rigidly by the link (it has no rotational inertia), so the pad's mass
joins the link's mass properties and the slit flexures and hub mount act on the link's tip
marker: 9 coordinates and 9 constraint equations fewer, the same motion to the Newton
tolerance (tests/test_plant_reformulations.py). It is not the default because it is slower
in Exudyn 1.13: every connector on a kinematic-tree marker evaluates the whole tree (6 x 6
spatial transforms of its links) for its residual and again for its Jacobian, and the
carried pads put 9 such marker evaluations (3 flexures x 2, 3 mounts) where the joints had 3
(bench/bench_friction_speed.py --carried-pads).

Drives. Every geared joint has a rotor coordinate (reflected rotor inertia), a gear between
rotor and link (torsional stiffness with a dead zone of +-backlash/2) and the gear train's
friction between rotor and housing (:mod:`models.plant.friction`: Coulomb, viscous and
static friction whose level grows with the transmitted torque, by a forward and a backward
efficiency; plant.toml [friction] formulation: Exudyn's stick-slip connector, its levels set
between sub-steps, or a bristle whose law is a symbolic user function inside the implicit
step). A driven joint adds a PD
position servo on the rotor (spring-damper to the encoder target, torque saturated at the
motor's limit, which gives the peak torque at the output while driving forward). The
encoder zero offset c makes the servo hold the rotor at target - c. Non-redundant: the
swing motors are off; their gearheads stay on the hinges (plant.toml [friction]
swing_gearheads_unpowered) or the hinges are free. The saturation, the dead zone and the
stops' one-sided damping are symbolic user functions (Exudyn's expression trees, evaluated
in C++ inside the implicit step), and so is the bristle gear friction: every switch
implicit, no Python inside the solver (stick-slip: only its levels are set before each
sub-step from the state).

Joint stops. Each of the nine link angles has the prototype's mechanical range
(prototype.toml [joint_limits]); beyond it a penalty spring-damper to ground pushes the link
back (plant.toml [stops]), its contact resolved by Newton inside the implicit step, so a stiff
stop neither chatters nor lags a step. Its damper acts only in contact and only while the link
moves into the stop: no pull on a separating link. Zero force inside the range.

Plate = sensor. Three corner pads (point masses at A_i, carried by the legs' tips) joined
pairwise by axial
spring-dampers along the sides: the slit flexures (``slit_stiffness``). The hub (plate centre
part + payload) is a rigid body hung on the pads by one isotropic point spring per pad, at
the pad's own point. Why this makes the sensor see internal forces only: a pure external
load (N f = 0, models.statics) is a rigid-motion field of pad forces; isotropic point springs
carry exactly such a field with the pads moving rigidly, so the flexures do not deform, for
any spring values. An internal load deforms the flexures (and, in parallel, the soft mount by
~3 %; the calibration in :mod:`models.plant.sensor` absorbs it). The hub does not touch the
flexures, so the payload neither loads nor stiffens them beyond that.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import exudyn as exu
import exudyn.itemInterface as ei
import numpy as np
from exudyn.rigidBodyUtilities import RigidBodyInertia

from ..geometry import frames, input_points, nominal_pose, rotation
from ..kinematics import elbows, inverse_kinematics, joint_ranges
from ..parameters import Params
from ..statics import GRAVITY, SIDES
from .friction import add_gear_friction, add_stick_slip, add_ties, tie
from .gear import GAP_STIFFNESS_FRACTION, dead_zone_force, symbolic_clip
from .params import PlantParams

_Z = np.array([0.0, 0.0, 1.0])


@dataclass
class PlantHandles:
    """Exudyn handles of one plant and the fixed data read-outs need."""

    redundant: bool
    pose0: np.ndarray  # (6,) assembly pose
    q0: np.ndarray  # (9,) assembly joints (IK)
    offsets: np.ndarray  # (9,) encoder zero offsets [rad] (0 where not driven)
    driven: tuple[int, ...]  # joint indices (0..8) with a servo (motor on)
    #: joints with a gearhead (rotor, gear, friction): the driven ones first, in order, then
    #: the unpowered swings of a non-redundant plant
    geared: tuple[int, ...] = ()
    nKT: list = field(default_factory=list)  # the legs' kinematic trees (_add_legs)
    oKT: list = field(default_factory=list)
    #: (tree, coordinate in it) (9,), (9,) of the joints theta_11, ..., phi_3 in nKT
    kt_joints: tuple = ()
    oSwingCouplings: list = field(default_factory=list)  # split trees: swing angles equal
    nRotors: list = field(default_factory=list)  # per geared joint
    oServos: list = field(default_factory=list)  # per driven joint
    nServoStates: list = field(default_factory=list)  # PI servos: (set-point, integral) nodes
    oIntegralTies: list = field(default_factory=list)  # PI servos: integral 0 (static start)
    oGears: list = field(default_factory=list)  # per geared joint
    oFriction: list = field(default_factory=list)  # per geared joint (models.plant.friction)
    nFrictionData: list = field(default_factory=list)  # stick-slip: the connectors' data nodes
    nBristles: list = field(default_factory=list)  # bristle: per geared joint (1 coord.)
    oTies: list = field(default_factory=list)  # bristle: the static start's ties
    oFreeTies: list = field(default_factory=list)  # and those of a static solve without it
    oClosures: list = field(default_factory=list)
    oSpheres: list = field(default_factory=list)
    oStops: list = field(default_factory=list)  # per joint (0..8); empty if stops are off
    mTips: list = field(default_factory=list)  # (distal 1, distal 2) tip markers per leg
    plate: PlateHandles | None = None
    #: the symbolic user functions: the C++ side holds raw pointers to their expression trees
    symbolic: list = field(default_factory=list)
    # ODE2 indices, filled by index_coordinates() once the system is assembled
    i_link: np.ndarray | None = None  # (9,) the link angles
    i_rotor: np.ndarray | None = None  # (len(geared),) the rotor angles


@dataclass
class PlateHandles:
    """The spring plate (plant.toml [plate] plate = "springs")."""

    nPads: list  # the pads' nodes; empty where the legs carry the pads (PadKinematics)
    mPads: list  # the pads' position markers (the legs' tip markers if they carry them)
    oFlexures: list  # in SIDES order (12, 13, 23)
    length0: np.ndarray  # (3,) unloaded flexure lengths [m]
    oMounts: list
    nHub: int  # -1 if the hub is clamped (sensor bench)
    oHub: int
    mHub: int
    lForce: int
    lTorque: int
    i_pad: np.ndarray | None = None  # (3, 3) ODE2 indices of the pad positions
    pad_ref: np.ndarray | None = None  # (3, 3) their reference positions [m]
    kind: str = "springs"
    #: the legs' tip kinematics where the legs carry the pads (no pad nodes)
    legs: PadKinematics | None = None
    pad_mass: float = 0.0  # [kg] each
    pad_gravity: bool = True  # the pads' weight acts

    def index(self, mbs) -> None:
        """The pads' coordinate indices (after ``mbs.Assemble()``)."""
        if self.legs is not None:
            self.legs.index(mbs)
            return
        self.i_pad = np.array([[mbs.GetNodeODE2Index(n) + c for c in range(3)]
                               for n in self.nPads])
        self.pad_ref = np.array([mbs.GetNode(n)["referenceCoordinates"] for n in self.nPads])

    def pad_positions(self, x: np.ndarray) -> np.ndarray:
        """The pads A_1..A_3 (3, 3) [m] from the coordinate vector ``x``."""
        if self.legs is not None:
            return self.legs.positions(x)
        return self.pad_ref + x[self.i_pad]


class PadKinematics:
    """The tips of the distal links 1 (the pads) from the legs' tree coordinates: the
    kinematic trees' own chain, swing frame -> proximal 1 -> distal 1, in numpy (the
    read-outs take a coordinate vector, not Exudyn's current state).

    Link k's frame: A_k = A_parent R_k Rz(q_k) at p_parent + A_parent o_k (Exudyn's
    ObjectKinematicTree with RevoluteZ joints); the tip at [distal_length, 0, 0] in link 2.
    """

    def __init__(self, nodes: list, rots: list, offsets: list, tip: float):
        self.nodes = list(nodes)  # the legs' tree nodes
        self.rots = np.array(rots, dtype=float)  # (3 legs, 3 links, 3, 3)
        self.offsets = np.array(offsets, dtype=float)  # (3, 3, 3)
        self.tip = float(tip)
        self.i_q: np.ndarray | None = None  # (3, 3) ODE2 indices of links 0..2 per leg

    def index(self, mbs) -> None:
        self.i_q = np.array([[mbs.GetNodeODE2Index(n) + c for c in range(3)]
                             for n in self.nodes])

    def positions(self, x: np.ndarray) -> np.ndarray:
        q = np.asarray(x)[self.i_q]  # (3, 3)
        c, s = np.cos(q), np.sin(q)
        rz = np.zeros(q.shape + (3, 3))
        rz[..., 0, 0], rz[..., 0, 1], rz[..., 1, 0], rz[..., 1, 1] = c, -s, s, c
        rz[..., 2, 2] = 1.0
        a = self.rots @ rz  # (3, 3, 3, 3): R_k Rz(q_k)
        # innermost first: the tip in link 2, then in links 1 and 0, then in the world
        r = self.offsets[:, 2] + a[:, 2, :, 0] * self.tip
        r = self.offsets[:, 1] + np.einsum("lij,lj->li", a[:, 1], r)
        return self.offsets[:, 0] + np.einsum("lij,lj->li", a[:, 0], r)

    def accelerations(self, x: np.ndarray, v: np.ndarray, acc: np.ndarray,
                      s: float = 1e-3) -> np.ndarray:
        """The pads' accelerations (3, 3) [m/s^2]: the second time derivative of
        :meth:`positions` along the motion (central difference over +-``s`` [s], error
        O(s^2))."""
        x, v, acc = (np.asarray(y, dtype=float) for y in (x, v, acc))
        fwd = self.positions(x + s * v + 0.5 * s * s * acc)
        back = self.positions(x - s * v + 0.5 * s * s * acc)
        return (fwd - 2.0 * self.positions(x) + back) / (s * s)


def index_plate(mbs, plate) -> None:
    """The plate's coordinate indices (after ``mbs.Assemble()``): read-outs then come
    straight from the coordinate vector (models.plant.readouts)."""
    plate.index(mbs)


def index_coordinates(mbs, h: PlantHandles) -> None:
    """Coordinate indices of links, rotors and pads (after ``mbs.Assemble()``)."""
    kt0 = [mbs.GetNodeODE2Index(n) for n in h.nKT]
    leg, index = h.kt_joints
    h.i_link = np.array([kt0[leg[k]] + index[k] for k in range(9)], dtype=int)
    h.i_rotor = np.array([mbs.GetNodeODE2Index(n) for n in h.nRotors], dtype=int)
    index_plate(mbs, h.plate)


def calibration_offsets(pp: PlantParams) -> np.ndarray:
    """Encoder zero offsets (9,) [rad], drawn once from N(0, offset_std) with offset_seed."""
    rng = np.random.default_rng(int(pp.calibration.offset_seed))
    return rng.normal(0.0, 1.0, 9) * pp.calibration.offset_std


def _ground_coordinate(mbs) -> int:
    nG = mbs.AddNode(ei.NodePointGround())
    return mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=nG, coordinate=0))


def add_plate(mbs, p: Params, pp: PlantParams, pose, payload_mass: float, gravity: bool,
              clamp_hub: bool = False, legs: tuple | None = None):
    """The plate of ``pp.plate.plate``: the spring plate (pads, slit flexures, hub mount and
    hub) or the FE plate; ``clamp_hub``: the hub clamped (the sensor bench). ``legs`` (the
    spring plate): (tip markers, PadKinematics) of legs that carry the pads (their mass and
    weight in the legs): the flexures and mounts act on those markers, no pad nodes."""
    if pp.plate.plate == "fe":
        from .plate_fe import add_fe_plate, plant_body, slit_stiffness_damping

        h = add_fe_plate(mbs, plant_body(p, pp), np.asarray(pose, dtype=float), payload_mass,
                         gravity, clamp_hub,
                         payload_gyration_radius=pp.plate.payload_gyration_radius,
                         stiffness_damping=slit_stiffness_damping(p.sensor))
        h.signal = pp.plate.fe_signal
        return h
    a_world = input_points(p.geometry, pose)
    pl = pp.plate
    nPads, mPads = [], []
    if legs is not None:
        mPads = list(legs[0])
    for a in a_world if legs is None else ():
        n = mbs.AddNode(ei.NodePoint(referenceCoordinates=list(a)))
        o = mbs.AddObject(ei.MassPoint(mass=pl.pad_mass, nodeNumber=n))
        nPads.append(n)
        mPads.append(mbs.AddMarker(ei.MarkerNodePosition(nodeNumber=n)))
        if gravity:
            mbs.AddLoad(ei.LoadMassProportional(
                markerNumber=mbs.AddMarker(ei.MarkerBodyMass(bodyNumber=o)),
                loadVector=[0.0, 0.0, -GRAVITY]))
    oFlex, length0 = [], np.empty(3)
    for s, (j, k) in enumerate(SIDES):
        length0[s] = np.linalg.norm(a_world[k] - a_world[j])
        oFlex.append(mbs.AddObject(ei.ObjectConnectorSpringDamper(
            markerNumbers=[mPads[j], mPads[k]], referenceLength=float(length0[s]),
            stiffness=p.sensor.slit_stiffness, damping=p.sensor.slit_damping)))
    centre, rot = np.asarray(pose[:3], float), rotation(*pose[3:6])
    if clamp_hub:
        nHub, oHub = -1, mbs.AddObject(ei.ObjectGround())
        mHub, lF, lT = -1, -1, -1
        mHubPts = [mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=oHub, localPosition=list(a)))
                   for a in a_world]
    else:
        nHub, oHub, mHub, lF, lT = _add_hub(mbs, p, pp, centre, rot, payload_mass, gravity)
        mHubPts = [mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=oHub, localPosition=list(a)))
                   for a in frames(p.geometry).plate_local]
    oMounts = [mbs.AddObject(ei.CartesianSpringDamper(
        markerNumbers=[mh, mp], stiffness=[pl.hub_mount_stiffness] * 3,
        damping=[pl.hub_mount_damping] * 3)) for mh, mp in zip(mHubPts, mPads, strict=True)]
    return PlateHandles(nPads, mPads, oFlex, length0, oMounts, nHub, oHub, mHub, lF, lT,
                        legs=None if legs is None else legs[1], pad_mass=pl.pad_mass,
                        pad_gravity=gravity)


def _add_hub(mbs, p: Params, pp: PlantParams, centre, rot, payload_mass, gravity):
    """Hub rigid body: the plate's centre part plus the payload, COM at the plate centre."""
    ine = p.inertia
    m_hub = ine.plate_mass - 3.0 * pp.plate.pad_mass
    j_pay = payload_mass * pp.plate.payload_gyration_radius ** 2
    # a thin plate's zz may exceed xx + yy by rounding; keep the tensor physical
    j_zz = min(ine.plate_inertia_zz, 2.0 * ine.plate_inertia_xx)
    inertia = np.diag([ine.plate_inertia_xx + j_pay, ine.plate_inertia_xx + j_pay, j_zz + j_pay])
    rbi = RigidBodyInertia(mass=m_hub + payload_mass, inertiaTensor=inertia)
    oHub = mbs.CreateRigidBody(referencePosition=list(centre), referenceRotationMatrix=rot,
                               inertia=rbi, nodeType=exu.NodeType.RotationRxyz,
                               gravity=[0.0, 0.0, -GRAVITY] if gravity else [0.0, 0.0, 0.0])
    nHub = mbs.GetObject(oHub)["nodeNumber"]
    mHub = mbs.AddMarker(ei.MarkerBodyRigid(bodyNumber=oHub, localPosition=[0.0, 0.0, 0.0]))
    lF = mbs.AddLoad(ei.LoadForceVector(markerNumber=mHub, loadVector=[0.0, 0.0, 0.0]))
    lT = mbs.AddLoad(ei.LoadTorqueVector(markerNumber=mHub, loadVector=[0.0, 0.0, 0.0]))
    return nHub, oHub, mHub, lF, lT


def _swing_axis_sign(fr, i: int) -> float:
    """+1 if a rotation about +edge_dir tilts the linkage plane outward (phi > 0)."""
    return float(np.sign(np.cross(fr.edge_dir[i], _Z) @ fr.edge_out[i]))


def _with_point_mass(mass: float, com, inertia, m: float, r) -> tuple:
    """A body's mass properties (mass, COM (3,), inertia about the COM (3, 3)) with a point
    mass ``m`` at ``r`` (3,) added (the same frame)."""
    com, r = np.asarray(com, float), np.asarray(r, float)
    total = mass + m
    c = (mass * com + m * r) / total

    def steiner(mm, d):
        return mm * (d @ d * np.eye(3) - np.outer(d, d))

    return total, c, np.asarray(inertia, float) + steiner(mass, com - c) + steiner(m, r - c)


def _leg_tree(p: Params, i: int, pad_mass: float = 0.0):
    """KT description of leg i: parents, rotations, offsets, COMs, inertias, masses;
    ``pad_mass`` [kg] a point mass carried at the tip of distal link 1 (the corner pad)."""
    g, fr, ine = p.geometry, frames(p.geometry), p.inertia
    s = _swing_axis_sign(fr, i)
    a_s = s * fr.edge_dir[i]
    r_s = np.column_stack([_Z, np.cross(a_s, _Z), a_s])  # swing axes in world
    e_l, n_l = r_s.T @ fr.edge_dir[i], r_s.T @ _Z  # edge and plane 'up' in swing axes
    r_m = np.column_stack([e_l, n_l, np.cross(e_l, n_l)])  # motor joint axes in swing axes
    base = 5 * i
    parents = [-1, base, base + 1, base, base + 3]
    rots = [r_s, r_m, np.eye(3), r_m, np.eye(3)]
    d = g.motor_half_spacing
    offsets = [fr.edge_mid[i], -d * e_l, [g.proximal_length, 0, 0], d * e_l,
               [g.proximal_length, 0, 0]]
    i_perp = ine.swing_frame_mass * (2 * d) ** 2 / 12.0
    j_sw = np.diag([i_perp, i_perp, ine.swing_frame_inertia])
    j_pr = np.diag([1e-7, ine.proximal_inertia, ine.proximal_inertia])
    j_di = np.diag([1e-7, ine.distal_inertia, ine.distal_inertia])
    c_pr, c_di = [g.proximal_length / 2, 0, 0], [g.distal_length / 2, 0, 0]
    coms = [[0, 0, 0], c_pr, c_di, c_pr, c_di]
    inertias = [j_sw, j_pr, j_di, j_pr, j_di]
    masses = [ine.swing_frame_mass, ine.proximal_mass, ine.distal_mass, ine.proximal_mass,
              ine.distal_mass]
    if pad_mass > 0.0:
        masses[2], coms[2], inertias[2] = _with_point_mass(
            masses[2], coms[2], inertias[2], pad_mass, [g.distal_length, 0.0, 0.0])
    return parents, rots, offsets, coms, inertias, masses


def _tree_coordinates(p: Params, pose, q: np.ndarray) -> np.ndarray:
    """KT coordinates (15,) from the 9 IK joints: swing, theta_1, psi_1, theta_2, psi_2 per leg,
    psi = in-plane angle of the distal link relative to its proximal link."""
    fr = frames(p.geometry)
    a, c = input_points(p.geometry, pose), elbows(p, q)
    out = np.empty(15)
    for i in range(3):
        phi = q[6 + i]
        n = np.cos(phi) * _Z + np.sin(phi) * fr.edge_out[i]
        out[5 * i] = phi
        for j in range(2):
            dv = a[i] - c[i, j]
            alpha = np.arctan2(dv @ n, dv @ fr.edge_dir[i])
            th = q[2 * i + j]
            out[5 * i + 1 + 2 * j] = th
            out[5 * i + 2 + 2 * j] = np.angle(np.exp(1j * (alpha - th)))
    return out


def _add_tree(mbs, links: list, q: list, gravity: bool) -> tuple[int, int]:
    """An ObjectKinematicTree of RevoluteZ joints over ``links`` [(parent within the tree or
    -1, rotation, offset, COM, inertia about the COM, mass)] at coordinates ``q``."""
    n = len(links)
    nKT = mbs.AddNode(ei.NodeGenericODE2(
        referenceCoordinates=[0.0] * n, initialCoordinates=list(map(float, q)),
        initialCoordinates_t=[0.0] * n, numberOfODE2Coordinates=n))
    parents, rots, offs, coms, inertias, masses = zip(*links, strict=True)
    oKT = mbs.AddObject(ei.ObjectKinematicTree(
        nodeNumber=nKT, jointTypes=[exu.JointType.RevoluteZ] * n, linkParents=list(parents),
        jointTransformations=exu.Matrix3DList([np.asarray(r, float) for r in rots]),
        jointOffsets=exu.Vector3DList([list(map(float, o)) for o in offs]),
        linkCOMs=exu.Vector3DList([list(map(float, c)) for c in coms]),
        linkInertiasCOM=exu.Matrix3DList([np.asarray(j, float) for j in inertias]),
        linkMasses=list(map(float, masses)),
        gravity=[0.0, 0.0, -GRAVITY] if gravity else [0.0, 0.0, 0.0]))
    return nKT, oKT


#: (tree, coordinate) of the 9 joints (theta_11, ..., phi_3) in the trees h.nKT: one 5-link
#: tree per leg, or (split) the legs' trees of branch 1, then those of branch 2
KT_JOINTS = {False: (np.array([0, 0, 1, 1, 2, 2, 0, 1, 2]), np.array([1, 3, 1, 3, 1, 3, 0, 0, 0])),
             True: (np.array([0, 3, 1, 4, 2, 5, 0, 1, 2]), np.array([1, 1, 1, 1, 1, 1, 0, 0, 0]))}


def _add_legs(mbs, p: Params, pose, q0: np.ndarray, gravity: bool, h: PlantHandles,
              pad_mass: float = 0.0, split: bool = True) -> tuple[list, PadKinematics]:
    """The legs' kinematic trees, the loop closures, ``pad_mass`` [kg] carried at the tip of
    distal link 1; returns that tip's markers and the tips' kinematics.

    A marker on a tree evaluates the whole tree, so small trees are cheap: one per leg, not
    one for all, and (``split``) two per leg: swing frame -> proximal 1 -> distal 1, and a
    massless copy of the swing frame -> proximal 2 -> distal 2, the two swing angles held
    equal by a coordinate constraint (the same system: the copy carries no inertia)."""
    coords = _tree_coordinates(p, pose, q0)
    l2 = p.geometry.distal_length
    tips, chain, second = [], ([], []), []
    for i in range(3):
        parents, rots, offs, coms, inertias, masses = _leg_tree(p, i, pad_mass)
        chain[0].append(rots[:3])
        chain[1].append(offs[:3])
        links = list(zip([k - 5 * i if k >= 0 else -1 for k in parents], rots, offs, coms,
                         inertias, masses, strict=True))
        q = coords[5 * i:5 * i + 5]
        if not split:
            nKT, oKT = _add_tree(mbs, links, q, gravity)
            h.nKT.append(nKT)
            h.oKT.append(oKT)
            trees, branch2 = (oKT, oKT), 4
        else:
            nA, oA = _add_tree(mbs, links[:3], q[:3], gravity)
            swing = (-1, rots[0], offs[0], [0.0, 0.0, 0.0], np.zeros((3, 3)), 0.0)
            nB, oB = _add_tree(mbs, [swing, (0,) + links[3][1:], (1,) + links[4][1:]],
                               [q[0], q[3], q[4]], gravity)
            h.nKT.append(nA)
            h.oKT.append(oA)
            second.append((nB, oB))
            h.oSwingCouplings.append(mbs.AddObject(ei.CoordinateConstraint(markerNumbers=[
                mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=n, coordinate=0))
                for n in (nA, nB)])))
            trees, branch2 = (oA, oB), 2
        m1, m2 = (mbs.AddMarker(ei.MarkerKinematicTreeRigid(
            objectNumber=o, linkNumber=k, localPosition=[l2, 0.0, 0.0]))
            for o, k in zip(trees, (2, branch2), strict=True))
        h.oClosures.append(mbs.AddObject(ei.ObjectJointGeneric(
            markerNumbers=[m1, m2], constrainedAxes=[1, 1, 0, 0, 0, 0])))
        h.mTips.append((m1, m2))
        tips.append(m1)
    kinematics = PadKinematics(h.nKT[:3], chain[0], chain[1], l2)
    for n, o in second:
        h.nKT.append(n)
        h.oKT.append(o)
    h.kt_joints = KT_JOINTS[split]
    return tips, kinematics


#: symbolic spring forces by (kind, constants): shared by every plant of the process. Exudyn
#: never frees an expression tree (about 4.6 kB each), and a plant has 27 of them: built anew
#: for every plant, an FMU instantiated again and again would grow by 0.2 MB each time. The
#: trees take the per-object values from the connector's own stiffness, damping and offset.
_FORCES: dict[tuple, object] = {}


def _symbolic_force(mbs, h: PlantHandles, o: int, key: tuple, force) -> None:
    """Make ``force(u, v, k, d, offset)`` (symbolic) the spring force of connector ``o``:
    Exudyn evaluates its expression tree in C++. ``key`` names the tree (its kind and the
    constants baked into it)."""
    from exudyn.advancedUtilities import CreateSymbolicUserFunction

    f = _FORCES.get(key)
    if f is None:
        def springForceUserFunction(mbs, t, itemNumber, u, v, k, d, offset):
            return force(u, v, k, d, offset)

        f = CreateSymbolicUserFunction(mbs, springForceUserFunction,
                                       "springForceUserFunction", o)
        _FORCES[key] = f
    h.symbolic.append(f)
    mbs.SetObjectParameter(o, "springForceUserFunction", f)


def motor_torque_limit(p: Params, pp: PlantParams) -> float:
    """The servo's torque limit at the rotor [N m]: the one that delivers the peak torque at
    the output while driving forward, peak / eta_f + tau_c (the datasheet's peak torque is
    the gearmotor's output)."""
    fr = pp.friction
    return p.actuators.peak_torque / fr.forward_efficiency + fr.coulomb


#: [kg m^2 or its analogue] the inertia of the PI servo's set-point and integral coordinates
#: (their laws are a constraint and a first-order law; the initial accelerations of a
#: constrained system need a regular mass matrix): the integral relaxes to its law in
#: SERVO_STATE_INERTIA / 1 = 1 us, far below the step
SERVO_STATE_INERTIA = 1e-6
#: [N m] per unit of the integral coordinate: the tie that holds it at 0 in the static start
INTEGRAL_TIE_STIFFNESS = 1e6
#: symbolic PI servo functions by their constants (never freed, as _FORCES)
_PI_FUNCTIONS: dict[tuple, object] = {}


def add_pi_servo(mbs, p: Params, pp: PlantParams, h: PlantHandles, mGround: int, nR: int,
                 setpoint: float) -> int:
    """A PID position servo on rotor node ``nR`` with integral action on the motor side (the
    encoder is on the rotor); returns the object the stepper sets the set-point on.

    Set-point: a coordinate s held at ``setpoint`` by a coordinate constraint from ground (its
    ``offset`` is the set-point, as the PD servo's connector's; it carries the servo's
    reaction, so its force is the servo's, as the PD connector's). A new set-point must also
    be put into s's coordinate before the step (models.plant.stepper, drive_bench): a
    constraint's jump within one step fails Newton.
    Integral: a coordinate T [N m], the integral torque, with the first-order law
    T_t = ki e + (ki / kp) (clip(g) - g), g = kp e + T, e = rotor - s (back-calculation
    anti-windup: while g is past the limit the integral relaxes to the limit instead of
    winding up, |T| <= limit), F = clip(g + kd rotor_t, -limit, limit), the torque on the
    rotor -F (the derivative on the rotor's speed, as the PD servo's: a stepped set-point
    kicks nothing). Exudyn's ObjectGenericODE2 over [rotor, s, T] with a symbolic force
    function: all of it inside the implicit step."""
    tmax = motor_torque_limit(p, pp)
    kp, kd, ki = p.servo.kp, p.servo.kd, p.servo.ki
    nS = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0], initialCoordinates=[setpoint]))
    nT = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0]))
    for n in (nS, nT):
        mbs.AddObject(ei.ObjectRotationalMass1D(nodeNumber=n, inertia=SERVO_STATE_INERTIA))
    mS = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=nS, coordinate=0))
    oSet = mbs.AddObject(ei.CoordinateConstraint(markerNumbers=[mGround, mS],
                                                 offset=float(setpoint)))
    o = mbs.AddObject(ei.ObjectGenericODE2(nodeNumbers=[nR, nS, nT]))
    key = ("pi servo", kp, kd, ki, tmax)
    f = _PI_FUNCTIONS.get(key)
    if f is None:
        from exudyn.advancedUtilities import CreateSymbolicUserFunction

        def forceUserFunction(mbs, t, itemNumber, q, q_t):
            q.SetVector([0.0] * 3)
            q_t.SetVector([0.0] * 3)
            e = q[0] - q[1]
            g = kp * e + q[2]  # the proportional and integral part
            f_s = symbolic_clip(g + kd * q_t[0], -tmax, tmax)
            law = ki * e + (ki / kp) * (symbolic_clip(g, -tmax, tmax) - g) - q_t[2]
            return [-f_s, f_s, law]

        f = CreateSymbolicUserFunction(mbs, forceUserFunction, "forceUserFunction", o)
        _PI_FUNCTIONS[key] = f
    h.symbolic.append(f)
    mbs.SetObjectParameter(o, "forceUserFunction", f)
    # the servo is switched on at t = 0 with its integral empty: a tie holds T at 0 in the
    # static start (models.plant.stepper), where the gearheads stick off their set-points by
    # the encoder offsets and the integral's own equilibrium would be the saturated one
    mT = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=nT, coordinate=0))
    h.oIntegralTies.append(mbs.AddObject(ei.CoordinateSpringDamper(
        markerNumbers=[mGround, mT], stiffness=INTEGRAL_TIE_STIFFNESS, damping=0.0, offset=0.0,
        activeConnector=False)))
    h.nServoStates.append((nS, nT))
    return oSet


#: symbolic ramped-servo functions by their constants (never freed, as _FORCES)
_RAMP_FUNCTIONS: dict[tuple, object] = {}


def add_ramped_servo(mbs, p: Params, pp: PlantParams, h: PlantHandles, mGround: int,
                     mR: int, setpoint: float) -> int:
    """The saturating PD servo with its set-point ramped across each communication step
    (prototype.toml [servo] setpoint_ramp: a first-order hold of the 20 ms commands); returns
    the connector the stepper sets the ramp on.

    A CoordinateSpringDamper ground -> rotor whose symbolic force takes the time argument:
    F = clip(kp (u - s(t)) + kd v, -limit, limit), s(t) = offset - slope max(t_end - t, 0),
    kp and kd baked into the expression tree, the connector's own ``offset`` the new
    set-point, its ``damping`` the ramp's slope [rad/s] and its ``stiffness`` the step's end
    time t_end [s] (models.plant.stepper sets the three before each communication step: s is
    the previous set-point at the step's start and the new one at its end, evaluated by
    Exudyn in C++ at every stage of the implicit steps). With slope 0 it is the PD servo."""
    tmax = motor_torque_limit(p, pp)
    kp, kd = p.servo.kp, p.servo.kd
    o = mbs.AddObject(ei.CoordinateSpringDamper(markerNumbers=[mGround, mR], stiffness=0.0,
                                                damping=0.0, offset=float(setpoint)))
    key = ("ramped servo", kp, kd, tmax)
    f = _RAMP_FUNCTIONS.get(key)
    if f is None:
        from exudyn.advancedUtilities import CreateSymbolicUserFunction

        esym = exu.symbolic

        def springForceUserFunction(mbs, t, itemNumber, u, v, k, d, offset):
            s = offset - d * esym.max(k - t, 0.0)
            return symbolic_clip(kp * (u - s) + kd * v, -tmax, tmax)

        f = CreateSymbolicUserFunction(mbs, springForceUserFunction,
                                       "springForceUserFunction", o)
        _RAMP_FUNCTIONS[key] = f
    h.symbolic.append(f)
    mbs.SetObjectParameter(o, "springForceUserFunction", f)
    return o


def add_gearhead(mbs, p: Params, pp: PlantParams, h: PlantHandles, mGround: int,
                 link: tuple[int, int], q_rotor0: float, setpoint: float | None) -> None:
    """Rotor, gear and gear-train friction on coordinate ``link[1]`` of node ``link[0]`` (the
    link angle), and (``setpoint`` not None [rad]) a saturating PD servo holding the rotor at
    it; appended to ``h``.

    Servo (ground -> rotor, u = rotor angle, ``offset`` = the set-point target - c):
    F = clip(kp (u - offset) + kd v, -limit, limit), the torque on the rotor -F.
    Gear (rotor -> link): :func:`~models.plant.gear.gear_force`. Friction (ground -> rotor):
    :mod:`models.plant.friction`, its level from the gear torque, sticking at the start:
    stick-slip, Exudyn's connector (levels set between sub-steps); bristle, inside the
    solver, a tie holding the rotor at its start angle in the static start only.
    """
    fr = pp.friction
    nR = mbs.AddNode(ei.Node1D(referenceCoordinates=[0.0], initialCoordinates=[q_rotor0]))
    mbs.AddObject(ei.ObjectRotationalMass1D(nodeNumber=nR,
                                            inertia=p.actuators.rotor_inertia_at_joint))
    mR = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=nR, coordinate=0))
    mLink = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=link[0], coordinate=int(link[1])))
    h.nRotors.append(nR)
    if setpoint is not None and p.servo.ki > 0.0:
        if p.servo.setpoint_ramp:
            raise ValueError(f"prototype.toml [servo] setpoint_ramp = true is for the PD servo "
                             f"only; ki_nm_per_rad_s = {p.servo.ki:g} (allowed with it: 0)")
        h.oServos.append(add_pi_servo(mbs, p, pp, h, mGround, nR, float(setpoint)))
    elif setpoint is not None and p.servo.setpoint_ramp:
        h.oServos.append(add_ramped_servo(mbs, p, pp, h, mGround, mR, float(setpoint)))
    elif setpoint is not None:
        tmax = motor_torque_limit(p, pp)
        h.oServos.append(mbs.AddObject(ei.CoordinateSpringDamper(
            markerNumbers=[mGround, mR], stiffness=p.servo.kp, damping=p.servo.kd,
            offset=float(setpoint))))
        _symbolic_force(mbs, h, h.oServos[-1], ("servo", tmax),
                        lambda u, v, k, d, off: symbolic_clip(k * (u - off) + d * v,
                                                              -tmax, tmax))
    half = 0.5 * pp.drive.backlash
    h.oGears.append(mbs.AddObject(ei.CoordinateSpringDamper(
        markerNumbers=[mR, mLink], stiffness=pp.drive.gear_stiffness,
        damping=pp.drive.gear_damping, offset=float(half))))
    if half > 0.0:
        _symbolic_force(mbs, h, h.oGears[-1], ("gear", GAP_STIFFNESS_FRACTION),
                        lambda u, v, k, d, off: dead_zone_force(u, v, k, d, off, symbolic_clip))
    else:  # no backlash: the plain spring-damper (offset 0)
        mbs.SetObjectParameter(h.oGears[-1], "offset", 0.0)
    if not fr.active:  # no friction: no friction object (nor an unused data node)
        return
    if not fr.in_solver:
        o, nD = add_stick_slip(mbs, fr, mGround, mR, q_rotor0)
        h.nFrictionData.append(nD)
        h.oFriction.append(o)
        return
    o, nZ = add_gear_friction(mbs, pp, nR, link[0], link[1], h.symbolic)
    h.oFriction.append(o)
    h.nBristles.append(nZ)
    stick, free = add_ties(mbs, pp, mGround, mR, nZ, q_rotor0)
    h.oTies.append(stick)
    h.oFreeTies.append(free)


def _add_drives(mbs, p: Params, pp: PlantParams, h: PlantHandles) -> None:
    """A gearhead on every geared joint, with its servo if the joint is driven."""
    mGround = _ground_coordinate(mbs)
    leg, index = h.kt_joints
    for k in h.geared:
        setpoint = float(h.q0[k] - h.offsets[k]) if k in h.driven else None
        add_gearhead(mbs, p, pp, h, mGround, (h.nKT[leg[k]], int(index[k])),
                     float(h.q0[k]), setpoint)


def _add_stops(mbs, p: Params, pp: PlantParams, h: PlantHandles) -> None:
    """A stop from ground to each link angle (none if the stops are off: stiffness and
    damping 0): beyond a limit F = k_s (q - limit) + d_s q_t while q_t moves into the stop,
    F = k_s (q - limit) while it moves out; 0 inside the range. Torque on the link -F."""
    st = pp.stops
    if st.stiffness == 0.0 and st.damping == 0.0:
        return
    esym = exu.symbolic
    zero = esym.Real(0.0)
    mGround = _ground_coordinate(mbs)
    leg, index = h.kt_joints
    for k, (lo, hi) in enumerate(joint_ranges(p)):
        if k >= 6 and k not in h.geared:  # a free swing hinge: also a stop by the singular angle
            lo = max(lo, -(0.5 * np.pi - p.geometry.singular_eta)
                     - st.free_swing_stop_past_singular)
        mL = mbs.AddMarker(ei.MarkerNodeCoordinate(nodeNumber=h.nKT[leg[k]],
                                                   coordinate=int(index[k])))
        o = mbs.AddObject(ei.CoordinateSpringDamper(markerNumbers=[mGround, mL],
                                                    stiffness=st.stiffness, damping=st.damping))

        def stop(u, v, ks, ds, off, lo=float(lo), hi=float(hi)):
            return (ks * (esym.max(u - hi, 0.0) + esym.min(u - lo, 0.0))
                    + ds * (esym.IfThenElse(u > hi, esym.max(v, 0.0), zero)
                            + esym.IfThenElse(u < lo, esym.min(v, 0.0), zero)))

        _symbolic_force(mbs, h, o, ("stop", float(lo), float(hi)), stop)
        h.oStops.append(o)


def build_plant(p: Params, pp: PlantParams, *, redundant: bool = True, pose=None,
                payload_mass: float | None = None, gravity: bool = True,
                offsets=None, link_gravity: bool | None = None,
                carried_pads: bool = False, split_legs: bool = True) -> tuple:
    """Build the plant assembled at ``pose`` (default nominal) from its IK solution.

    ``payload_mass`` [kg] defaults to the parameter set's; ``offsets`` (9,) [rad] the encoder
    zero offsets, default :func:`calibration_offsets`. ``link_gravity`` (default: ``gravity``)
    switches the legs' own weight separately, for comparisons with the plate statics.
    ``carried_pads`` (spring plate): the legs carry the pads, no pad nodes and no spherical
    joints (the same system, see the module docstring). ``split_legs``: two kinematic trees
    per leg (the default), else one (the same system, for comparison: :func:`_add_legs`).
    Servo targets start at the IK joints, the gearheads sticking.
    Returns ``(SC, mbs, PlantHandles)``; the system is assembled (``mbs.Assemble()``).
    Raises ValueError for a payload outside [0, payload_max_kg] or a bad offsets shape.
    """
    pose = nominal_pose(p.geometry) if pose is None else np.asarray(pose, dtype=float)
    m_pay = p.payload.mass if payload_mass is None else float(payload_mass)
    if not 0.0 <= m_pay <= p.payload.max_mass:
        raise ValueError(f"payload_mass = {m_pay:g} kg is outside [0, "
                         f"{p.payload.max_mass:g}] kg (payload_max_kg)")
    offs = calibration_offsets(pp) if offsets is None else np.asarray(offsets, dtype=float)
    if offs.shape != (9,) or not np.all(np.isfinite(offs)):
        raise ValueError(f"offsets must be 9 finite angles [rad], got {offs!r}")
    driven = tuple(range(9)) if redundant else tuple(range(6))
    geared = tuple(range(9)) if redundant or pp.friction.swing_gearheads_unpowered else driven
    offs = np.where(np.isin(np.arange(9), driven), offs, 0.0)
    q0 = inverse_kinematics(p, pose)
    h = PlantHandles(bool(redundant), pose.copy(), q0, offs, driven, geared)
    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    g_links = gravity if link_gravity is None else link_gravity
    carried = pp.plate.plate == "springs" and carried_pads
    m_pad = pp.plate.pad_mass if carried else 0.0
    tips, kinematics = _add_legs(mbs, p, pose, q0, g_links, h, m_pad, split_legs)
    h.plate = add_plate(mbs, p, pp, pose, m_pay, gravity,
                        legs=(tips, kinematics) if carried else None)
    if carried and gravity != g_links:  # the pads' weight is the plate's, not the legs'
        dg = GRAVITY * (float(g_links) - float(gravity))
        for m in tips:
            mbs.AddLoad(ei.LoadForceVector(markerNumber=m, loadVector=[0.0, 0.0, m_pad * dg]))
    if not carried:
        h.oSpheres = [mbs.AddObject(ei.ObjectJointSpherical(markerNumbers=[tips[i],
                                                                           h.plate.mPads[i]]))
                      for i in range(3)]
    _add_drives(mbs, p, pp, h)
    _add_stops(mbs, p, pp, h)
    mbs.Assemble()
    index_coordinates(mbs, h)
    return SC, mbs, h


def set_servo_targets(mbs, h: PlantHandles, q_target) -> None:
    """Servo set-points for the joint targets (9,) [rad]: rotor held at target - offset."""
    for s, k in enumerate(h.driven):
        mbs.SetObjectParameter(h.oServos[s], "offset", float(q_target[k] - h.offsets[k]))


def set_external_wrench(mbs, h: PlantHandles, wrench) -> None:
    """Force [N] and torque [N m] (6,) on the hub centre, world axes."""
    w = np.asarray(wrench, dtype=float)
    mbs.SetLoadParameter(h.plate.lForce, "loadVector", list(map(float, w[:3])))
    mbs.SetLoadParameter(h.plate.lTorque, "loadVector", list(map(float, w[3:])))


def solve_static(mbs, h: PlantHandles, tolerance: float = 1e-10) -> None:
    """Static equilibrium of the current set-points and loads, without the gear friction
    (at rest it carries nothing; the servo-gear chain's own statics; use with zero
    backlash). Raises RuntimeError if
    Exudyn's static solver fails."""
    ss = exu.SimulationSettings()
    ss.staticSolver.newton.relativeTolerance = tolerance
    ss.staticSolver.verboseMode = 0
    ss.staticSolver.numberOfLoadSteps = 1
    ss.staticSolver.adaptiveStep = False  # fail fast: an unstable pose does not converge
    ss.staticSolver.newton.maxIterations = 25
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    ss.solution.file.write = False
    # stick-slip: its connectors off; bristle: the bristles held straight
    off = [] if h.oFreeTies else h.oFriction
    tie(mbs, h.oFreeTies, True)
    tie(mbs, off, False)
    try:
        ok = mbs.SolveStatic(ss)
    finally:
        tie(mbs, h.oFreeTies, False)
        tie(mbs, off, True)
    if not ok:
        raise RuntimeError(f"static solve failed (redundant={h.redundant}, pose0 "
                           f"{h.pose0.tolist()})")
