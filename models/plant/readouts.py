"""What the plant measures: the one read-out path of the Exudyn plant (SI, world frame).

Positions and angles come straight from the coordinate vector ``x`` (``GetODE2Coordinates``,
read once per call or passed in by a caller that already has it), with the indices the
builder stored in the handles; forces and torques from the connectors' outputs. The stepper,
the FMU, the sensor bench and the tests all read through these functions.
"""

from __future__ import annotations

import exudyn as exu
import numpy as np

from ..geometry import euler_from_rotation, input_points
from ..kinematics import pose_from_points
from ..parameters import Params
from ..statics import GRAVITY
from .builder import PlantHandles, PlateHandles

_OUT = exu.OutputVariableType


def coordinates(mbs) -> np.ndarray:
    """The ODE2 coordinate vector (a copy)."""
    return np.array(mbs.systemData.GetODE2Coordinates())


def link_angles(mbs, h: PlantHandles, x: np.ndarray | None = None) -> np.ndarray:
    """The nine joint angles (9,) [rad] of the legs (true link angles)."""
    x = coordinates(mbs) if x is None else x
    return x[h.i_link]


def encoder_angles(mbs, h: PlantHandles, x: np.ndarray | None = None) -> np.ndarray:
    """What the encoders read (9,) [rad]: rotor angle + zero offset (link angle where the
    joint is not driven)."""
    x = coordinates(mbs) if x is None else x
    out = x[h.i_link]
    drv = list(h.driven)
    out[drv] = x[h.i_rotor[:len(drv)]] + h.offsets[drv]
    return out


def pad_positions(mbs, plate: PlateHandles, x: np.ndarray | None = None) -> np.ndarray:
    """The input points A_1..A_3 (pads) (3, 3) [m]; the FE plate's bore centres."""
    x = coordinates(mbs) if x is None else x
    if plate.kind == "fe":
        return plate.pad_positions_from(x)
    return plate.pad_positions(x)


def raw_signal(mbs, plate, x: np.ndarray | None = None) -> np.ndarray:
    """The sensor's raw signal (3,): the spring plate's flexure extensions [m]
    (:func:`flexure_extensions`), the FE plate's gauge bridges [strain] (one matrix-vector
    product of its modal coordinates). models.plant.sensor calibrates either."""
    x = coordinates(mbs) if x is None else x
    if plate.kind == "fe":
        return plate.signal_from_coordinates(x)
    return flexure_extensions(mbs, plate, x)


def flexure_extensions(mbs, plate: PlateHandles, x: np.ndarray | None = None) -> np.ndarray:
    """Current minus unloaded length of the slit flexures 12, 13, 23 (3,) [m]: the sensor's
    raw signal (models.plant.sensor calibrates it)."""
    a = pad_positions(mbs, plate, x)
    d = a[[1, 2, 2]] - a[[0, 0, 1]]
    return np.sqrt(np.einsum("ij,ij->i", d, d)) - plate.length0


def plate_pose(mbs, h: PlantHandles, p: Params, x: np.ndarray | None = None) -> np.ndarray:
    """End-effector pose (6,): rigid fit of the plate triangle to the input points."""
    return pose_from_points(p, pad_positions(mbs, h.plate, x))


def hub_pose(mbs, plate: PlateHandles) -> np.ndarray:
    """Pose (6,) of the hub (plate centre part carrying the payload)."""
    pos = mbs.GetNodeOutput(plate.nHub, _OUT.Position)
    rot = np.asarray(mbs.GetNodeOutput(plate.nHub, _OUT.RotationMatrix)).reshape(3, 3)
    return np.concatenate([pos, euler_from_rotation(rot)])


def joint_torques(mbs, h: PlantHandles) -> np.ndarray:
    """Gear torque on each link (9,) [N m]; 0 where a hinge has no gearhead."""
    out = np.zeros(9)
    for s, k in enumerate(h.geared):
        out[k] = -mbs.GetObjectOutput(h.oGears[s], _OUT.Force)
    return out


def motor_torques(mbs, h: PlantHandles) -> np.ndarray:
    """Servo torque on each rotor (9,) [N m] (referred to the output); 0 where not driven."""
    out = np.zeros(9)
    for s, k in enumerate(h.driven):
        out[k] = -mbs.GetObjectOutput(h.oServos[s], _OUT.Force)
    return out


def stop_torques(mbs, h: PlantHandles) -> np.ndarray:
    """Joint-stop torque on each link (9,) [N m]; 0 inside the range or with stops off."""
    out = np.zeros(9)
    for k, o in enumerate(h.oStops):
        out[k] = -mbs.GetObjectOutput(o, _OUT.Force)
    return out


def leg_forces(mbs, h: PlantHandles) -> np.ndarray:
    """Forces f (9,) [N] the legs apply to the plate (pads included) at A_1..A_3, the
    measured counterpart of :func:`models.statics.leg_forces`: the spherical joints' forces,
    or where the legs carry the pads, what a joint between leg and pad would carry, by the
    pad's balance: m_pad (a - g) minus the flexures' and the hub mount's forces on the pad."""
    if h.oSpheres:
        return -np.concatenate([mbs.GetObjectOutput(o, _OUT.Force) for o in h.oSpheres])
    plate = h.plate
    sd = mbs.systemData
    x, v, acc = (np.asarray(y) for y in (sd.GetODE2Coordinates(), sd.GetODE2Coordinates_t(),
                                          sd.GetODE2Coordinates_tt()))
    on_pads = np.zeros((3, 3))
    for o, (j, k) in zip(plate.oFlexures, ((0, 1), (0, 2), (1, 2)), strict=True):
        f = np.asarray(mbs.GetObjectOutput(o, _OUT.Force))  # on its marker 0 (pad j)
        on_pads[j] += f
        on_pads[k] -= f
    for i, o in enumerate(plate.oMounts):  # markers (hub point, pad): the force on the pad
        on_pads[i] -= mbs.GetObjectOutput(o, _OUT.Force)
    g = np.array([0.0, 0.0, -GRAVITY]) if plate.pad_gravity else np.zeros(3)
    inertia = plate.pad_mass * (plate.legs.accelerations(x, v, acc) - g)
    return (inertia - on_pads).reshape(9)


def tip_positions(mbs, h: PlantHandles) -> np.ndarray:
    """Tips (3, 2, 3) of both distal links of every leg, from the kinematic trees."""
    return np.array([[mbs.GetMarkerOutput(m, _OUT.Position) for m in pair] for pair in h.mTips])


def assembly_residual(mbs, h: PlantHandles, p: Params) -> float:
    """Max distance [m] between the two distal tips of a leg and the IK input point."""
    a = input_points(p.geometry, h.pose0)
    return float(np.max(np.linalg.norm(tip_positions(mbs, h) - a[:, None, :], axis=2)))
