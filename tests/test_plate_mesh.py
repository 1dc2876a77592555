"""Mesh-based checks (need ngsolve/netgen; skipped without): on a coarse variant of the
default design so that they run in about a minute. The full-size numbers are in docs/plate_fe.md
(bench/plate_convergence.py)."""

import dataclasses
import importlib.util

import numpy as np
import pytest

from models.plant import plate_fe as P
from models.plant.plate_fe.direct import direct_side_stiffness, side_bar_response
from models.plant.plate_fe.reduce import reduce_plate

HAVE_NGSOLVE = (importlib.util.find_spec("ngsolve") is not None
                and importlib.util.find_spec("netgen") is not None)
pytestmark = pytest.mark.skipif(not HAVE_NGSOLVE, reason="ngsolve/netgen not installed "
                                '(pip install -e ".[fe]")')

#: the coarse variant of the plate's mesh: sizes (global, webs, slit ends) [mm]
COARSE = (8.0, 1.6, 0.8)


@pytest.fixture(scope="module")
def design():
    return P.load_design()


@pytest.fixture(scope="module")
def coarse(design):

    d = dataclasses.replace(design, maxh=COARSE[0] * 1e-3, web_maxh=COARSE[1] * 1e-3,
                              corner_maxh=COARSE[2] * 1e-3)
    lines = []
    red, full = reduce_plate(d, None, keep_full=True, n_eigen=0, progress=lines.append)
    full["progress"] = lines
    return d, red, full


def test_the_reduction_shows_its_stages(coarse):
    """Minutes per design at full size: every stage is told as it starts, the last line
    says how long it all took."""
    lines = coarse[2]["progress"]
    starts = [next(i for i, ln in enumerate(lines) if f"{k}/5" in ln) for k in range(1, 6)]
    assert starts == sorted(starts)
    assert "reduced in" in lines[-1] and coarse[1].design_hash in lines[-1]


def test_named_bores_give_the_interfaces(coarse):
    d, red, full = coarse
    mesh, sets = full["mesh"], full["sets"]
    assert {"pad1", "pad2", "pad3", "hub"} <= set(mesh.GetBoundaries())
    pos = full["fem"].GetNodePositionsAsArray()

    for i, a in enumerate(P.pad_points(d)):
        r = np.linalg.norm(pos[sets[f"pad{i + 1}"], :2] - a[:2], axis=1)
        np.testing.assert_allclose(r, d.pad_bore_diameter / 2, atol=1e-6)
    r = np.linalg.norm(pos[sets["hub"], :2], axis=1)
    np.testing.assert_allclose(r, d.hub_bore_diameter / 2, atol=1e-6)
    assert red.n_modes == 18


def test_reduced_body_matches_a_direct_fe_solve(coarse):
    """Same mesh, no reduction and no rigid pad bores (uniform bore traction, mean bore
    displacement): the side stiffness within 0.5 %."""

    d, red, full = coarse
    direct = direct_side_stiffness(d, mesh=full["mesh"])
    nnt = P.internal_coupling_matrix(red)
    ks_direct = np.linalg.solve(nnt, direct["internal"])
    ks_red = P.side_stiffness(red)
    rel = np.abs(ks_red - ks_direct).max() / np.abs(np.diag(ks_direct)).max()
    print(f"reduced vs direct: max |dK| / K = {rel:.2e}; diag reduced "
          f"{np.round(np.diag(ks_red) / 1e3, 2)} direct {np.round(np.diag(ks_direct) / 1e3, 2)}")
    assert rel < 0.005


def test_mesh_convergence_of_the_side_stiffness(design):
    """The chosen mesh sizes (plate.toml [mesh]) on the side-bar sub-model (side 12's bar with
    its meander, plate_fe.direct.side_bar_response): refined once (all sizes halved) its stiffness
    changes by less than 2 %. The whole plate's check (direct solves, 0.5 M -> 1.7 M DOF)
    is bench/plate_convergence.py; its numbers are in docs/plate_fe.md."""

    r0 = side_bar_response(design)
    r1 = side_bar_response(design.refined(1))
    change = r1["stiffness"] / r0["stiffness"] - 1
    gauge = r1["T"]["bridge"] / r0["T"]["bridge"] - 1
    print(f"side bar: {r0['stiffness'] / 1e3:.1f} -> {r1['stiffness'] / 1e3:.1f} N/mm "
          f"({r0['n_tets']} -> {r1['n_tets']} tets): {change:+.2%}; gauge bridge {gauge:+.2%}")
    assert abs(change) < 0.02
    assert abs(gauge) < 0.02


def test_stripped_body_moves_like_the_full_one(coarse):
    """The stored body keeps the mode shapes at 16 nodes only; the FFRF mass terms are of
    the full mesh. A transient of the plate on sprung pads is the same with the full mode
    basis (all nodes)."""
    import exudyn as exu
    import exudyn.itemInterface as ei


    d, red, full = coarse
    basis = full["basis"]
    pos = full["fem"].GetNodePositionsAsArray()

    def run(r):
        SC = exu.SystemContainer()
        mbs = SC.AddSystem()
        pose = np.array([0.0, 0.0, 0.08, 0.1, 0.0, 0.3])
        h = P.add_fe_plate(mbs, r, pose, payload_mass=1.0, gravity=True)
        from models.geometry import rotation

        for m, a in zip(h.mPads, pose[:3] + r.pad_points @ rotation(*pose[3:]).T, strict=True):
            oG = mbs.AddObject(ei.ObjectGround(referencePosition=list(map(float, a))))
            mG = mbs.AddMarker(ei.MarkerBodyPosition(bodyNumber=oG))
            mbs.AddObject(ei.CartesianSpringDamper(markerNumbers=[mG, m], stiffness=[1e5] * 3,
                                                   damping=[20.0] * 3))
        mbs.Assemble()
        P.set_external_wrench(mbs, h, [1.0, 2.0, -3.0, 0.1, 0.0, -0.05])
        ss = exu.SimulationSettings()
        ss.timeIntegration.endTime, ss.timeIntegration.numberOfSteps = 0.05, 25
        ss.timeIntegration.newton.relativeTolerance = 1e-10
        ss.timeIntegration.verboseMode = 0
        ss.solution.file.write = False
        assert mbs.SolveDynamic(ss)
        return np.asarray(mbs.systemData.GetODE2Coordinates())

    full_red = dataclasses.replace(
        red, node_positions=pos, node_modes=basis,
        pad_nodes=np.array([[int(np.argmin(np.linalg.norm(pos - red.node_positions[k], axis=1)))
                             for k in row] for row in red.pad_nodes]),
        hub_nodes=red.hub_nodes)
    x_full, x_str = run(full_red), run(red)
    err = np.abs(x_full - x_str).max() / np.abs(x_full).max()
    print(f"stripped vs full mode basis: max relative difference {err:.1e}")
    assert err < 1e-7
