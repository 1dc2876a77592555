"""Exact reformulations of the plant (models.plant.builder.build_plant): the legs as two
kinematic trees each (the default) or one, and the spring plate's pads carried by the legs
(carried_pads=True) or on spherical joints (the default).

The pads carried by the legs are the same system as pads on spherical joints: a point mass on a
spherical joint has no rotational inertia, so the joint's rotations move nothing and the mass
rides rigidly on the link's tip. Checked at rest (the static start, against models.statics'
weight balance, and with the legs' weight off) and in motion (tight Newton tolerance: the two
formulations differ only by their convergence)."""

from __future__ import annotations

import numpy as np
import pytest

from models.parameters import load_params
from models.plant import readouts as ro
from models.plant.builder import build_plant, solve_static
from models.plant.params import load_plant_params
from models.plant.stepper import PlantStepper
from models.statics import GRAVITY

P = load_params()
#: frictionless, Newton to 1e-10: what is left of a difference is the formulation's
TIGHT = load_plant_params().without_friction().replace("solver", newton_relative_tolerance=1e-10)


def _pair(**kw):
    return [PlantStepper(plant_params=TIGHT, carried_pads=c, **kw) for c in (False, True)]


def test_carried_pads_have_no_pad_coordinates_nor_joints():
    jointed, carried = _pair(payload_mass=1.0)
    n = [len(ro.coordinates(st.mbs)) for st in (jointed, carried)]
    assert n[0] - n[1] == 9 and not carried.h.oSpheres and not carried.h.plate.nPads
    # the read-out's pads are the trees' tips (numpy kinematics against Exudyn's marker)
    tips = ro.tip_positions(carried.mbs, carried.h)[:, 0]
    assert np.abs(carried.input_points() - tips).max() < 1e-12


def test_carried_pads_stand_in_the_same_static_start():
    """The static start's pose, sensor reading and leg forces agree; the leg forces carry
    plate and payload (models.statics: their sum is the weight)."""
    jointed, carried = _pair(payload_mass=1.0)
    assert jointed.settled and carried.settled
    assert np.abs(carried.input_points() - jointed.input_points()).max() < 1e-9
    f_j, f_c = jointed.internal_forces(False), carried.internal_forces(False)
    assert np.abs(f_c - f_j).max() < 1e-6 * max(1.0, np.abs(f_j).max()), (f_j, f_c)
    legs = carried.leg_forces()
    assert np.abs(legs - jointed.leg_forces()).max() < 1e-6, (legs, jointed.leg_forces())
    total = legs.reshape(3, 3).sum(axis=0)
    assert total[2] == pytest.approx((P.inertia.plate_mass + 1.0) * GRAVITY, rel=1e-9)


@pytest.mark.parametrize("link_gravity", [False, True])
def test_the_pads_weight_is_the_plates_whatever_the_legs_weight(link_gravity):
    """build_plant's link_gravity switches the legs' weight only: carried, the pads keep
    theirs (a load at the tip corrects the tree's gravity)."""
    pp = TIGHT.replace("drive", backlash=0.0)
    poses = []
    for carried in (False, True):
        _, mbs, h = build_plant(P, pp, payload_mass=0.5, gravity=not link_gravity,
                                link_gravity=link_gravity, offsets=np.zeros(9),
                                carried_pads=carried)
        solve_static(mbs, h)
        poses.append(ro.pad_positions(mbs, h.plate))
    assert np.abs(poses[1] - poses[0]).max() < 1e-9


def test_carried_pads_move_like_jointed_pads():
    """A 0.6 s motion (servo targets ramped for 0.3 s, then held), gravity and payload:
    pose and sensor reading agree to the Newton tolerance, the leg forces (the pads'
    inertia included) too."""
    runs = []
    for st in _pair(payload_mass=1.0):
        q, rows = st.h.q0.copy(), []
        for k in range(60):
            if k < 30:
                q = q + np.radians(0.05) * np.array([1, -1, 0.5, 0, 0, 0.3, 0, 0.2, -0.1])
            st.set_targets(q)
            st.step(0.01)
            rows.append(np.concatenate([st.pose(), st.internal_forces(False)]))
            if k == 15:  # mid-motion: the pads accelerate
                rows[-1] = np.concatenate([rows[-1], st.leg_forces()])
        runs.append(rows)
    a, b = (np.array([r[:9] for r in rows]) for rows in runs)
    assert np.abs(a[:, :3] - b[:, :3]).max() < 1e-9  # [m]
    assert np.abs(a[:, 3:6] - b[:, 3:6]).max() < 1e-8  # [rad]
    assert np.abs(a[:, 6:] - b[:, 6:]).max() < 1e-4  # [N]
    assert np.abs(np.abs(a[:, 6:]).max()) > 1.0  # the motion does load the sensor
    legs = runs[0][15][9:], runs[1][15][9:]
    assert np.abs(legs[1] - legs[0]).max() < 1e-4 * np.abs(legs[0]).max(), legs


def test_two_trees_per_leg_move_like_one():
    """Each leg as two 3-joint trees, the second on a massless swing frame held to the
    first's angle (the default), against one 5-joint tree: the same motion to round-off."""
    runs = []
    for split in (False, True):
        st = PlantStepper(plant_params=TIGHT, payload_mass=1.0, split_legs=split)
        assert st.settled
        q, rows = st.h.q0.copy(), []
        for _ in range(30):
            q = q + np.radians(0.05) * np.array([1, -1, 0.5, 0, 0, 0.3, 0, 0.2, -0.1])
            st.set_targets(q)
            st.step(0.01)
            rows.append(np.concatenate([st.pose(), st.internal_forces(False),
                                        st.joint_angles(), st.joint_torques()]))
        runs.append(np.array(rows))
    assert len(st.h.nKT) == 6 and len(st.h.oSwingCouplings) == 3
    d = np.abs(runs[1] - runs[0])
    assert d[:, :3].max() < 1e-12 and d[:, 3:6].max() < 1e-11, d.max(axis=0)  # m, rad
    assert d[:, 6:9].max() < 1e-8 and d[:, 9:18].max() < 1e-11, d.max(axis=0)  # N, rad
    assert d[:, 18:].max() < 1e-8, d.max(axis=0)  # N m
