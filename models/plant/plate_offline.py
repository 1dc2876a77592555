"""The FE plate's offline pipeline: netgen OCC mesh, Exudyn FEM Hurty-Craig-Bampton reduction,
cache by design hash, the direct (unreduced) FE solve and a side-bar sub-model for checks, the
mesh drawing and the command line ``python -m models plate``.

Needs netgen/ngsolve (``pip install -e ".[fe]"``), imported only inside the functions that
mesh or solve. What the plant needs of a design (the stripped reduced body, numpy only) is in
:mod:`models.plant.plate_fe`; the bodies of the default design and of its web-thickness
variants are committed (models/params/plates/), so the plant and its FMU need no mesher.

    python -m models plate [--web-thickness-mm W] [--refine [n]] [--no-draw] [--commit-body]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from ..errors import ModelError, ParameterError
from ..statics import SIDES, side_length_jacobian
from .plate_fe import (
    _FFRF_KEYS,
    BODIES,
    EIGEN_ITERATIONS,
    INTERFACES,
    N_EIGEN_REPORTED,
    PlateDesign,
    ReducedPlate,
    _derived,
    _fillet_tangent_lengths,
    _side_frame,
    body_path,
    design_to_dict,
    gauge_layout,
    load_design,
    load_reduced,
    pad_points,
    report,
    slits,
    unit_internal_loads,
    web_geometry,
    window_polygons,
)

# ---------------------------------------------------------------------------------------
# meshing (netgen OCC)
# ---------------------------------------------------------------------------------------


def _prism(wp_face, t: float):
    """A 2-D face drawn in the plane z = -t (cutters) extruded to z = +t."""
    return wp_face.Extrude(2 * t)


def _wp(z: float):
    from netgen.occ import Axes, WorkPlane, X, Z

    return WorkPlane(Axes((0, 0, z), n=Z, h=X))


def _polygon_face(points, z: float):
    """A planar polygon face in the plane z, always counter-clockwise (a clockwise face
    extrudes to an inverted solid, and subtracting that keeps only the intersection)."""
    points = np.asarray(points, float)
    x, y = points[:, 0], points[:, 1]
    if x @ np.roll(y, -1) - y @ np.roll(x, -1) < 0:
        points = points[::-1]
    w = _wp(z).MoveTo(*points[0])
    for q in points[1:]:
        w.LineTo(*q)
    return w.Close().Face()



def _rounded_polygon_face(poly: np.ndarray, r: float, z: float):
    """A convex polygon with every corner rounded by radius r (turtle-drawn, CCW)."""
    if r <= 0:
        return _polygon_face(poly, z)
    poly = np.asarray(poly, float)
    x, y = poly[:, 0], poly[:, 1]
    if x @ np.roll(y, -1) - y @ np.roll(x, -1) < 0:
        poly = poly[::-1]
    tl = _fillet_tangent_lengths(poly, r)
    nv = len(poly)
    d_out = np.roll(poly, -1, axis=0) - poly
    lengths = np.linalg.norm(d_out, axis=1)
    d_out /= lengths[:, None]
    d_in = poly - np.roll(poly, 1, axis=0)
    d_in /= np.linalg.norm(d_in, axis=1)[:, None]
    phi = np.degrees(np.arccos(np.clip(np.sum(d_in * d_out, axis=1), -1.0, 1.0)))
    wp = _wp(z).MoveTo(*(poly[0] + tl[0] * d_out[0])).Direction(*d_out[0])
    for k in range(nv):
        k1 = (k + 1) % nv
        wp.Line(float(lengths[k] - tl[k] - tl[k1])).Arc(r, float(phi[k1]))
    return wp.Face()


def _occ_plate(d: PlateDesign):
    """The OCC solid with named bore faces ('pad1'..'pad3', 'hub') and local mesh sizes.

    Built in 3-D: the outline prism minus cutter prisms (windows, bores, slits) that stick
    out on both sides (2-D face booleans of netgen.occ lost the orientation of the cutters).
    """
    from netgen.occ import Glue  # noqa: F401  (import check: netgen.occ present)

    t = d.thickness
    a = pad_points(d)[:, :2]
    # outline: rounded triangle, CCW: side 1->2, arc at 2, side 2->3, arc at 3, side 3->1, arc at 1
    wp = _wp(-t / 2)
    c0 = a.mean(axis=0)
    for idx in range(3):
        j, k = idx, (idx + 1) % 3
        e = (a[k] - a[j]) / np.linalg.norm(a[k] - a[j])
        nrm = np.array([e[1], -e[0]])
        if nrm @ (0.5 * (a[j] + a[k]) - c0) < 0:
            nrm = -nrm
        if idx == 0:
            wp.MoveTo(*(a[j] + d.corner_radius * nrm)).Direction(*e)
        wp.Line(float(np.linalg.norm(a[k] - a[j]))).Arc(d.corner_radius, 120.0)
    solid = wp.Face().Extrude(t)
    cutters = [_rounded_polygon_face(poly, d.window_corner_radius, -t)
               for poly in window_polygons(d)]
    cutters += [_wp(-t).Circle(*a[i], d.pad_bore_diameter / 2).Face() for i in range(3)]
    cutters += [_wp(-t).Circle(0.0, 0.0, d.hub_bore_diameter / 2).Face()]
    cutters += [_slot_face(sl, -t) for sl in slits(d)]
    for c in cutters:
        solid = solid - _prism(c, t)
    expected = _outline_area(d) - sum(_polygon_area(p) for p in window_polygons(d)) \
        - 3 * np.pi * d.pad_bore_diameter ** 2 / 4 - np.pi * d.hub_bore_diameter ** 2 / 4 \
        + 18 * d.window_corner_radius ** 2 * (1 - np.pi / 4) * 1.5  # fillets, roughly
    if not abs(solid.mass / t - expected) < 0.02 * expected:
        raise RuntimeError(f"plate geometry: the solid's area {solid.mass / t * 1e6:.1f} mm^2 "
                           f"differs from the expected ~{expected * 1e6:.1f} mm^2")
    return _name_and_size(solid, d)


def _polygon_area(p: np.ndarray) -> float:
    x, y = p[:, 0], p[:, 1]
    return 0.5 * abs(x @ np.roll(y, -1) - y @ np.roll(x, -1))


def _outline_area(d: PlateDesign) -> float:
    """Area of the rounded triangle (pad triangle grown by the corner radius)."""
    s = d.pad_circumradius * np.sqrt(3.0)
    return np.sqrt(3) / 4 * s ** 2 + 3 * s * d.corner_radius + np.pi * d.corner_radius ** 2


def _slot_face(sl: dict, z: float):
    """A slit as a face in the plane z: the rectangle from p0 to p1 (+ half a width beyond a
    closed end) of the slit width. Closed ends are square: netgen's curvature refinement at
    a 0.25-mm round end multiplied the mesh by 13 (231k instead of 18k tets) for a
    second-order effect on the stiffness (docs/plate_fe.md)."""
    p0, p1, w = np.asarray(sl["p0"]), np.asarray(sl["p1"]), sl["width"]
    e = (p1 - p0) / np.linalg.norm(p1 - p0)
    p1 = p1 + e * w / 2
    if sl["round0"]:
        p0 = p0 - e * w / 2
    nrm = np.array([-e[1], e[0]])
    return _polygon_face([p0 + nrm * w / 2, p1 + nrm * w / 2, p1 - nrm * w / 2,
                          p0 - nrm * w / 2], z)


def _name_and_size(solid, d: PlateDesign):
    """Name the bore faces by their centres; local maxh on faces near webs and T-bars."""
    a = pad_points(d)
    g = _derived(d)
    tol = 1e-6
    named = {"pad1": 0, "pad2": 0, "pad3": 0, "hub": 0}
    fine_boxes = []  # (centre 2-D, axis u, half u, axis v, v range)
    for s in range(3):
        m, e, n = _side_frame(d, s)
        fine_boxes.append((m, e, g["flex_half_span"] + d.slit_width + 0.5e-3, n,
                           (g["d_in"] - 0.5e-3, g["d_out"] + 0.5e-3)))
    for i in range(3):
        e_p = a[i, :2] / np.linalg.norm(a[i, :2])
        t_p = np.array([-e_p[1], e_p[0]])
        fine_boxes.append((np.zeros(2), t_p, d.tbar_half_length + d.slit_width + 0.5e-3, e_p,
                           (d.tbar_radius - 0.5e-3,
                            d.tbar_radius + d.tbar_thickness + 2 * d.slit_width + 0.5e-3)))
    for f in solid.faces:
        c = f.center
        cxy = np.array([c.x, c.y])
        for i in range(3):
            if abs(c.z) < tol and np.linalg.norm(cxy - a[i, :2]) < 1e-6:
                f.name = f"pad{i + 1}"
                named[f"pad{i + 1}"] += 1
        if abs(c.z) < tol and np.linalg.norm(cxy) < 1e-6:
            f.name = "hub"
            named["hub"] += 1
        if abs(abs(c.z) - d.thickness / 2) < tol:
            continue  # top and bottom faces keep the global size
        for (o, u_ax, hu, v_ax, (vlo, vhi)) in fine_boxes:
            du, dv = (cxy - o) @ u_ax, (cxy - o) @ v_ax
            if abs(du) <= hu and vlo <= dv <= vhi:
                f.maxh = d.web_maxh
    bad = {k: v for k, v in named.items() if v != 1}
    if bad:
        raise RuntimeError(f"plate geometry: bore faces not found exactly once: {bad}")
    return solid


class MesherMissingError(ModelError, ImportError):
    """netgen/ngsolve are not installed (the optional [fe] extra)."""


def _has_mesher() -> bool:
    import importlib.util

    return all(importlib.util.find_spec(m) is not None for m in ("ngsolve", "netgen"))


def require_mesher() -> None:
    """Refuse, with how to install them, if netgen/ngsolve are missing."""
    if not _has_mesher():
        raise MesherMissingError('meshing a plate design needs netgen/ngsolve: pip install -e '
                                 '".[fe]" (the committed reduced bodies need neither)')


def mesh_plate(d: PlateDesign, verbose: bool = False):
    """Netgen OCC mesh of the plate (ngsolve Mesh, first order geometry; element order is
    applied by the FE space). Bore faces named 'pad1'..'pad3' and 'hub'."""
    require_mesher()
    import ngsolve as ngs
    from netgen.meshing import MeshingParameters
    from netgen.occ import OCCGeometry

    solid = _occ_plate(d)
    geo = OCCGeometry(solid)
    mp = MeshingParameters(maxh=d.maxh, grading=0.3)
    # the webs' and T-bars' volume: web_maxh along their centre lines at the bottom, the
    # middle and the top (a face maxh on the slit walls alone left the top and bottom faces,
    # hence the volume, one coarse element across the web)
    _restrict(mp, d)
    ngmesh = geo.GenerateMesh(mp=mp)
    return ngs.Mesh(ngmesh)


def _restrict(mp, d: PlateDesign, groups=None) -> None:
    """Local mesh sizes: web_maxh along the webs' and T-bars' centre lines (bottom, middle,
    top), corner_maxh along the re-entrant corners through the thickness (slit ends, window
    corners: stress singularities; without them the side stiffness converged like h^1,
    -4.7 % from web_maxh 0.6 to 0.3 mm on the side-bar sub-model). ``groups``: restrict to
    the slits of these groups (sub-models)."""
    from netgen.meshing import Pnt

    t = d.thickness
    for p0, p1 in _fine_lines(d, groups):
        for z in (-t / 2, 0.0, t / 2):
            mp.RestrictHLine(Pnt(p0[0], p0[1], z), Pnt(p1[0], p1[1], z), d.web_maxh)
    for c in _corner_points(d, groups):
        mp.RestrictHLine(Pnt(c[0], c[1], -t / 2), Pnt(c[0], c[1], t / 2), d.corner_maxh)


def _corner_points(d: PlateDesign, groups=None) -> list[np.ndarray]:
    """Re-entrant corners (2-D): the closed ends of the slits, the windows' vertices."""
    pts = []
    for sl in slits(d):
        if groups is not None and sl["group"] not in groups:
            continue
        p0, p1, w = np.asarray(sl["p0"]), np.asarray(sl["p1"]), sl["width"]
        e = (p1 - p0) / np.linalg.norm(p1 - p0)
        nrm = np.array([-e[1], e[0]])
        ends = [p1 + e * w / 2] + ([p0 - e * w / 2] if sl["round0"] else [])
        pts += [q + sgn * nrm * w / 2 for q in ends for sgn in (1, -1)]
    if groups is None and d.window_corner_radius <= 0:
        for poly in window_polygons(d):
            pts += list(poly)
    return pts


def _fine_lines(d: PlateDesign, groups=None) -> list[tuple[np.ndarray, np.ndarray]]:
    """Centre lines (2-D) of the webs (their free length plus a web_maxh at each end) and of
    the T-bars' cross-bars (slot length); ``groups`` as in :func:`_restrict`."""
    lines = []
    for s in range(3):
        if groups is not None and f"side{s}" not in groups:
            continue
        wg = web_geometry(d, s)
        m, e, n = wg["m"], wg["e"], wg["n"]
        for ua, ub in wg["webs"]:
            uc = 0.5 * (ua + ub)
            lines.append((m + uc * e + (wg["v0"] - d.web_maxh - m @ n) * n,
                          m + uc * e + (wg["v1"] + d.web_maxh - m @ n) * n))
    a = pad_points(d)[:, :2]
    for i in range(3):
        if groups is not None and f"tbar{i}" not in groups:
            continue
        e_p = a[i] / np.linalg.norm(a[i])
        t_p = np.array([-e_p[1], e_p[0]])
        rc = d.tbar_radius + d.tbar_thickness / 2
        lines.append((rc * e_p - d.tbar_half_length * t_p, rc * e_p + d.tbar_half_length * t_p))
    return lines


def _fem_from_mesh(d: PlateDesign, mesh):
    """Exudyn FEMinterface of the mesh (second order), its bilinear forms and the bore node
    sets (dict name -> node array)."""
    return _fem_from_mesh_any(d, mesh, INTERFACES)


def _fem_from_mesh_any(d: PlateDesign, mesh, names):
    from exudyn.FEM import FEMinterface

    fem = FEMinterface()
    bfM, bfK, fes = fem.ImportMeshFromNGsolve(
        mesh, density=d.density, youngsModulus=d.youngs_modulus,
        poissonsRatio=d.poissons_ratio, meshOrder=d.element_order)
    sets = {ns["Name"]: np.asarray(ns["NodeNumbers"], dtype=int) for ns in fem.nodeSets}
    missing = [n for n in names if n not in sets or len(sets[n]) == 0]
    if missing:
        raise RuntimeError(f"plate mesh: no nodes on the bore face(s) {missing}")
    weights = {ns["Name"]: np.asarray(ns["NodeWeights"]) for ns in fem.nodeSets}
    return fem, bfM, bfK, fes, sets, weights


def _four_node_marker(pos: np.ndarray, nodes: np.ndarray, centre: np.ndarray, radius: float,
                      half_t: float) -> tuple[np.ndarray, np.ndarray]:
    """Four bore nodes around ``centre`` (top rim at 0 and 180 deg, bottom rim at 90 and 270
    deg) and weights (sum 1) whose weighted centroid is ``centre`` exactly."""
    p = pos[nodes] - centre
    ang = np.arctan2(p[:, 1], p[:, 0])
    chosen = []
    for target, z in ((0.0, half_t), (np.pi, half_t), (np.pi / 2, -half_t),
                      (-np.pi / 2, -half_t)):
        score = np.abs(np.angle(np.exp(1j * (ang - target)))) * radius + np.abs(p[:, 2] - z)
        score[np.isin(np.arange(len(nodes)), chosen)] = np.inf
        chosen.append(int(np.argmin(score)))
    q = p[chosen]  # (4, 3)
    a = np.vstack([np.ones(4), q.T])  # sum w = 1, sum w q = 0
    w = np.linalg.solve(a, np.array([1.0, 0.0, 0.0, 0.0]))
    return nodes[chosen], w


def _modes_at_points(fes, mesh, basis: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Displacements (n_p, 3, m) of the mode basis (Exudyn ordering) at arbitrary points."""
    import ngsolve as ngs
    from exudyn.FEM import ResortIndicesExudyn2NGvector

    gf = ngs.GridFunction(fes)
    mp = mesh(points[:, 0], points[:, 1], points[:, 2])
    out = np.empty((len(points), 3, basis.shape[1]))
    for k in range(basis.shape[1]):
        gf.vec.FV().NumPy()[:] = ResortIndicesExudyn2NGvector(basis[:, k])
        out[:, :, k] = np.asarray(gf(mp)).reshape(len(points), 3)
    return out


def _peak_rss_mb() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def reduce_plate(d: PlateDesign, cache_dir: str | Path | None = None, refine: int = 0,
                 keep_full: bool = False, n_eigen: int = N_EIGEN_REPORTED,
                 verbose: bool = False):
    """Mesh, reduce (HCB: hub + 3 pad interfaces, 18 static modes) and store the plate.

    Cached in ``cache_dir`` as ``plate_<hash>.npz`` (hash of design, refine, pipeline);
    a cached file is loaded instead of recomputed. ``refine`` halves both mesh sizes that
    many times. With ``keep_full`` (no caching then) returns ``(reduced, full)`` where
    ``full`` holds the mesh, the FEMinterface, fes and the full static basis for checks.
    ``n_eigen`` fixed-interface eigenmodes are computed for their frequencies (0: none, for
    design scans); they are not part of the stored basis.
    """
    dm = d.refined(refine) if refine else d
    h = d.hash(refine)
    cache = Path(cache_dir) / f"plate_{h}.npz" if cache_dir is not None else None
    if not keep_full and n_eigen == N_EIGEN_REPORTED:
        for path in ([body_path(d)] if not refine else []) + ([cache] if cache else []):
            if path.exists():
                return load_reduced(path)

    require_mesher()
    import ngsolve as ngs
    from exudyn.FEM import ObjectFFRFreducedOrderInterface

    timings = {}
    t0 = time.perf_counter()
    mesh = mesh_plate(dm)
    timings["mesh_s"] = time.perf_counter() - t0
    n_tets, n_vertices = mesh.ne, mesh.nv
    t1 = time.perf_counter()
    fem, bfM, bfK, fes, sets, area_w = _fem_from_mesh(dm, mesh)
    timings["assemble_s"] = time.perf_counter() - t1
    t1 = time.perf_counter()
    with ngs.TaskManager():
        fem.ComputeHurtyCraigBamptonModesNGsolve(
            bfM, bfK, [sets[n].tolist() for n in INTERFACES], nEigenModes=int(n_eigen),
            maxEigensolveIterations=EIGEN_ITERATIONS, verbose=verbose)
    timings["hcb_s"] = time.perf_counter() - t1
    freqs = np.sqrt(np.abs(np.asarray(fem.eigenValues))) / (2 * np.pi)
    n_static = 6 * (len(INTERFACES) - 1)
    basis = np.ascontiguousarray(fem.modeBasis["matrix"][:, :n_static])
    fem.modeBasis = {"matrix": basis, "type": "HCBmodes"}
    # pad hardware: lumped on the bore nodes by surface-area weights
    if d.pad_insert_mass > 0:
        import scipy.sparse as sp

        add = np.zeros(basis.shape[0])
        for n in INTERFACES[1:]:
            for node, w in zip(sets[n], area_w[n], strict=True):
                add[3 * node:3 * node + 3] += d.pad_insert_mass * w
        fem.massMatrix = (fem.massMatrix + sp.diags(add)).tocsr()
    t1 = time.perf_counter()
    cms = ObjectFFRFreducedOrderInterface(fem)
    timings["ffrf_terms_s"] = time.perf_counter() - t1

    pos = fem.GetNodePositionsAsArray()
    a = pad_points(dm)
    pad_nodes, pad_w = [], []
    for i in range(3):
        nn, w = _four_node_marker(pos, sets[f"pad{i + 1}"], a[i], dm.pad_bore_diameter / 2,
                                  dm.thickness / 2)
        pad_nodes.append(nn)
        pad_w.append(w)
    hub_nodes, _ = _four_node_marker(pos, sets["hub"], np.zeros(3), dm.hub_bore_diameter / 2,
                                     dm.thickness / 2)
    kept = np.concatenate([*pad_nodes, hub_nodes])
    local = {int(n): i for i, n in enumerate(kept)}
    node_modes = basis.reshape(-1, 3, n_static)[kept].reshape(-1, n_static)

    gpts, gcoef = gauge_layout(dm)
    gdisp = _modes_at_points(fes, mesh, basis, gpts.reshape(-1, 3)).reshape(
        len(gpts), 2, 3, n_static)
    gdir = gpts[:, 1] - gpts[:, 0]
    glen = np.linalg.norm(gdir, axis=1)
    strain = np.einsum("gc,gcm->gm", gdir / glen[:, None] ** 2, gdisp[:, 1] - gdisp[:, 0])
    gauge_matrix = gcoef @ strain

    red = ReducedPlate(
        design_hash=h, design=design_to_dict(d), refine=int(refine),
        stiffness=np.asarray(cms.stiffnessMatrixReduced), mass_modal=np.asarray(
            cms.massMatrixReduced), mass=float(cms.totalMass),
        inertia=np.asarray(cms.inertiaLocal), center_of_mass=np.asarray(cms.chiU),
        ffrf={k: np.asarray(getattr(cms, k)) for k in _FFRF_KEYS},
        node_positions=pos[kept].copy(), node_modes=node_modes,
        pad_nodes=np.array([[local[int(n)] for n in nn] for nn in pad_nodes]),
        pad_weights=np.array(pad_w), hub_nodes=np.array([local[int(n)] for n in hub_nodes]),
        pad_points=a, gauge_matrix=gauge_matrix, extension_matrix=np.zeros((3, n_static)),
        eigenfrequencies_hz=freqs,
        info={"n_tets": int(n_tets), "n_vertices": int(n_vertices),
              "n_nodes": int(len(pos)), "n_dof": int(3 * len(pos)),
              "maxh_mm": dm.maxh * 1e3, "web_maxh_mm": dm.web_maxh * 1e3,
              "element_order": dm.element_order,
              "interface_nodes": {n: int(len(sets[n])) for n in INTERFACES},
              "timings_s": timings, "peak_rss_mb": _peak_rss_mb()})
    red.extension_matrix = side_length_jacobian(a) @ red.pad_modes()
    timings["total_s"] = time.perf_counter() - t0
    if cache is not None and not keep_full and n_eigen == N_EIGEN_REPORTED:
        red.save(cache)
    if keep_full:
        return red, {"mesh": mesh, "fem": fem, "fes": fes, "basis": basis, "sets": sets,
                     "area_weights": area_w, "bfK": bfK, "bfM": bfM, "design": dm}
    return red


# ---------------------------------------------------------------------------------------
# direct FE solve (ngsolve), for checks: no reduction, no rigid interfaces at the pads
# ---------------------------------------------------------------------------------------


def direct_side_stiffness(d: PlateDesign, mesh=None, iterative: bool = False) -> dict:
    """Internal stiffness from a direct static FE solve of the plate (ngsolve, VectorH1 of
    the design's element order, curved geometry): hub bore clamped (Dirichlet), each pad
    force a uniform traction on its bore surface, each pad's displacement the surface mean
    over its bore (an RBE3-like pin instead of the reduced body's rigid RBE2 bore).
    ``iterative``: CG with a BDDC preconditioner instead of a sparse Cholesky (less memory,
    for refined meshes). Returns {'internal': K_int (3, 3) [N/m], 'pad_disp': (9, 3),
    'ndof', 'time_s'}."""
    import ngsolve as ngs

    t0 = time.perf_counter()
    mesh = mesh_plate(d) if mesh is None else mesh
    if d.element_order > 1:
        mesh.Curve(d.element_order)
    # iterative: BDDC with the vertices only in the wire basket (with the edges, as by
    # default for order 2, its coarse problem is nearly the whole system: 2 iterations, but
    # the memory of a direct solve, > 13 GB on the refined mesh)
    flags = {"wb_withedges": False} if iterative else {}
    fes = ngs.VectorH1(mesh, order=d.element_order, dirichlet="hub", **flags)
    u, v = fes.TnT()
    e_mod, nu = d.youngs_modulus, d.poissons_ratio
    mu, lam = e_mod / 2 / (1 + nu), e_mod * nu / ((1 + nu) * (1 - 2 * nu))

    def sigma(eps):
        return 2 * mu * eps + lam * ngs.Trace(eps) * ngs.Id(3)

    a = ngs.BilinearForm(fes, symmetric=True, condense=False)
    a += ngs.InnerProduct(sigma(ngs.Sym(ngs.Grad(u))), ngs.Sym(ngs.Grad(v))) * ngs.dx
    pre = ngs.Preconditioner(a, "bddc") if iterative else None
    with ngs.TaskManager():
        a.Assemble()
    areas = [ngs.Integrate(ngs.CF(1.0) * ngs.ds(f"pad{i + 1}"), mesh) for i in range(3)]
    red_like = ReducedPlate.__new__(ReducedPlate)
    red_like.pad_points = pad_points(d)
    loads = unit_internal_loads(red_like)
    gfu = ngs.GridFunction(fes)
    inv = None if iterative else a.mat.Inverse(fes.FreeDofs(), inverse="sparsecholesky")
    disp = np.zeros((9, loads.shape[1]))
    for k in range(loads.shape[1]):
        f = ngs.LinearForm(fes)
        for i in range(3):
            t = ngs.CF(tuple(float(x) for x in loads[3 * i:3 * i + 3, k] / areas[i]))
            f += t * v * ngs.ds(f"pad{i + 1}")
        with ngs.TaskManager():
            f.Assemble()
            if iterative:
                from ngsolve.krylovspace import CGSolver

                solver = CGSolver(a.mat, pre.mat, tol=1e-10, maxiter=2000)
                gfu.vec.data = solver * f.vec
            else:
                gfu.vec.data = inv * f.vec
        for i in range(3):
            disp[3 * i:3 * i + 3, k] = [
                ngs.Integrate(gfu[c] * ngs.ds(f"pad{i + 1}"), mesh) / areas[i]
                for c in range(3)]
    ext = side_length_jacobian(red_like.pad_points) @ disp
    return {"internal": -np.linalg.inv(ext), "pad_disp": disp, "ndof": fes.ndof,
            "n_tets": mesh.ne, "time_s": time.perf_counter() - t0}


def side_bar_response(d: PlateDesign, half_length: float = 25e-3) -> dict:
    """Sub-model for checks: side 12's bar (2 x ``half_length`` long) with its meander,
    clamped at one end face, rigid (RBE2) loads at the other; the mesh sizes of the design.
    Returns the bar's axial stiffness [N/m] and the gauge bridge and pad-line extension per
    unit side tension T [N], shear V [N], in-plane moment M [N m] and vertical force Fz [N]
    at the loaded end; 'n_tets'. The bridge should read T only."""
    import ngsolve as ngs
    from netgen.meshing import MeshingParameters
    from netgen.occ import OCCGeometry

    g = _derived(d)
    m, e, n = _side_frame(d, 0)
    t = d.thickness
    corners = [m + u * e + (v - m @ n) * n for u, v in
               ((-half_length, g["d_in"]), (half_length, g["d_in"]),
                (half_length, g["d_out"]), (-half_length, g["d_out"]))]
    solid = _prism(_polygon_face(corners, -t / 2), t / 2)
    for sl in slits(d):
        if sl["group"] == "side0":
            solid = solid - _prism(_slot_face(sl, -t), t)
    for f in solid.faces:
        c = np.array([f.center.x, f.center.y])
        if abs((c - m) @ e + half_length) < 1e-6:
            f.name = "left"
        if abs((c - m) @ e - half_length) < 1e-6:
            f.name = "right"
        if abs(f.center.z) < t / 2 - 1e-6 and abs((c - m) @ e) < g["flex_half_span"] + 1e-3:
            f.maxh = d.web_maxh
    mp = MeshingParameters(maxh=d.maxh, grading=0.3)
    _restrict(mp, d, groups=("side0",))
    mesh = ngs.Mesh(OCCGeometry(solid).GenerateMesh(mp=mp))
    fem, bfM, bfK, fes, sets, _ = _fem_from_mesh_any(d, mesh, ("left", "right"))
    with ngs.TaskManager():
        fem.ComputeHurtyCraigBamptonModesNGsolve(bfM, bfK, [sets["left"].tolist(),
                                                             sets["right"].tolist()], 0)
    basis = fem.modeBasis["matrix"]  # right end: [ux uy uz rx ry rz] about its node mean
    compliance = np.linalg.inv(basis.T @ fem.GetStiffnessMatrix() @ basis)
    gpts, gcoef = gauge_layout(d)
    sel = np.abs(gcoef[0]) > 0
    disp = _modes_at_points(fes, mesh, basis, gpts[sel].reshape(-1, 3)).reshape(-1, 2, 3, 6)
    gdir = gpts[sel, 1] - gpts[sel, 0]
    strain = np.einsum("gc,gcm->gm", gdir / np.linalg.norm(gdir, axis=1)[:, None] ** 2,
                       disp[:, 1] - disp[:, 0])
    bridge = gcoef[0, sel] @ strain
    vm = 0.5 * (g["d_in"] + g["d_out"])
    pa = m + (-g["flex_half_span"] - 3e-3) * e + (vm - m @ n) * n
    pb = m + (g["flex_half_span"] + 3e-3) * e + (vm - m @ n) * n
    dd = _modes_at_points(fes, mesh, basis, np.array([[*pa, 0.0], [*pb, 0.0]]))
    ext = e @ (dd[1, :2] - dd[0, :2])
    e3, n3 = np.array([*e, 0.0]), np.array([*n, 0.0])
    loads = {"T": np.r_[e3, 0, 0, 0], "V": np.r_[n3, 0, 0, 0], "M": np.r_[0, 0, 0, 0, 0, 1.0],
             "Fz": np.r_[0, 0, 1.0, 0, 0, 0]}
    out = {"n_tets": mesh.ne}
    for k, ld in loads.items():
        q = compliance @ ld
        out[k] = {"bridge": float(bridge @ q), "extension": float(ext @ q)}
    out["stiffness"] = 1.0 / out["T"]["extension"]
    return out



def draw_mesh(d: PlateDesign, path: str | Path, mesh=None, zoom_side: int = 0) -> Path:
    """Top view of the surface mesh (z = +t/2 faces) [mm], labelled, with a zoom on one
    side's meander and one T-bar; gauges marked. Returns the PNG path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    mesh = mesh_plate(d) if mesh is None else mesh
    ngm = mesh.ngmesh
    pts = np.array([p.p for p in ngm.Points()])
    top = []
    for el in ngm.Elements2D():
        vs = [v.nr - 1 for v in el.vertices]
        if np.all(np.abs(pts[vs, 2] - d.thickness / 2) < 1e-7):
            top.append(vs)
    segs = []
    for tri in top:
        for i in range(3):
            segs.append(pts[[tri[i], tri[(i + 1) % 3]], :2] * 1e3)
    gpts, _ = gauge_layout(d)
    a = pad_points(d) * 1e3
    fig, axes = plt.subplots(1, 3, figsize=(18, 6.5), gridspec_kw={"width_ratios": [2, 1, 1]})
    wg = web_geometry(d, zoom_side)
    mz = (wg["m"] + (0.5 * (wg["v0"] + wg["v1"]) - wg["m"] @ wg["n"]) * wg["n"]) * 1e3
    tb = a[0, :2] / np.linalg.norm(a[0, :2]) * (d.tbar_radius * 1e3 + 1)
    views = [(None, "plate"), ((mz, 5.0), f"side {''.join(str(x + 1) for x in SIDES[zoom_side])}"
                                          " meander"), ((tb, 12.0), "T-bar at pad 1")]
    for ax, (win, title) in zip(axes, views, strict=True):
        ax.add_collection(LineCollection(segs, linewidths=0.25 if win is None else 0.5,
                                         colors="0.3"))
        for g in gpts:
            ax.plot(g[:, 0] * 1e3, g[:, 1] * 1e3, "-", color="tab:red", lw=2)
        ax.set_aspect("equal")
        if win is None:
            ax.set_xlim(-70, 110)
            ax.set_ylim(-95, 95)
            for i in range(3):
                ax.annotate(f"pad {i + 1}", a[i, :2], xytext=(6, 6), textcoords="offset points",
                            color="tab:blue")
            ax.annotate("hub", (0, 0), xytext=(6, -14), textcoords="offset points",
                        color="tab:blue")
            for s, (j, k) in enumerate(SIDES):
                m, _, n = _side_frame(d, s)
                p = (m - 0.022 * n) * 1e3
                ax.annotate(f"side {j + 1}{k + 1}", p, ha="center", va="center",
                            color="tab:green")
        else:
            c, r = win
            ax.set_xlim(c[0] - r, c[0] + r)
            ax.set_ylim(c[1] - r, c[1] + r)
        ax.set_title(title)
        ax.set_xlabel("x [mm]")
        ax.set_ylabel("y [mm]")
    info = (f"{mesh.ne} tets, order {d.element_order}, maxh {d.maxh * 1e3:g} / web "
            f"{d.web_maxh * 1e3:g} / slit ends {d.corner_maxh * 1e3:g} mm; webs "
            f"{d.web_thickness * 1e3:g} x {d.web_length * 1e3:g} mm, slits "
            f"{d.slit_width * 1e3:g} mm, spokes {d.spoke_width * 1e3:g} mm, T-bars "
            f"{d.tbar_thickness * 1e3:g} mm; red: virtual gauges (top-surface lines)")
    fig.suptitle(info)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


_CLI_KEYS = {  # CLI option -> design file key
    "--web-thickness-mm": "web_thickness_mm", "--web-length-mm": "web_length_mm",
    "--slit-width-mm": "slit_width_mm", "--spoke-width-mm": "spoke_width_mm",
    "--tbar-thickness-mm": "tbar_thickness_mm", "--thickness-mm": "thickness_mm",
}


def main(argv: list[str] | None = None) -> int:
    """``plate [--web-thickness-mm W] [--web-length-mm L] [--slit-width-mm S] ... [--refine]``:
    reduce the plate design (cached), print its side stiffness, cross-talk, Fig 10 readings
    and lowest modes, and draw the mesh."""
    import argparse

    from ..errors import ModelError

    ap = argparse.ArgumentParser(prog="python -m models plate", description=main.__doc__)
    ap.add_argument("--design", type=Path, default=None, help="plate design file (TOML)")
    for opt, key in _CLI_KEYS.items():
        ap.add_argument(opt, type=float, default=None, help=f"override [{key}]")
    ap.add_argument("--refine", type=int, nargs="?", const=1, default=0,
                    help="halve both mesh sizes (n times)")
    ap.add_argument("--cache", type=Path, default=Path("results") / "plate" / "cache",
                    help="reduced-body cache (plate_<hash>.npz)")
    ap.add_argument("--out", type=Path, default=Path("results") / "plate",
                    help="output folder (the mesh drawing)")
    ap.add_argument("--no-draw", action="store_true", help="skip the mesh drawing")
    ap.add_argument("--commit-body", action="store_true",
                    help=f"also store the reduced body with the committed ones "
                         f"(models/params/{BODIES.name}/), for the plant and its FMU")
    args = ap.parse_args(argv)
    try:
        if not args.no_draw and not _has_mesher():  # before anything is computed
            raise MesherMissingError('drawing the mesh needs the [fe] extra (netgen/ngsolve): '
                                     'pip install -e ".[fe]"; or --no-draw to print the '
                                     'numbers of a committed or cached reduced body without it')
        over = {key: getattr(args, opt[2:].replace("-", "_")) for opt, key in _CLI_KEYS.items()
                if getattr(args, opt[2:].replace("-", "_")) is not None}
        d = load_design(args.design, **over)
        red = reduce_plate(d, args.cache, refine=args.refine)
        print(report(red))
        if args.commit_body:
            if args.refine:
                raise ParameterError("--commit-body stores the design's own mesh only (no "
                                     "--refine)")
            path = red.save(body_path(d))
            print(f"wrote {path} ({path.stat().st_size} bytes)")
        if not args.no_draw:
            png = draw_mesh(d.refined(args.refine) if args.refine else d,
                            args.out / f"plate_mesh_{red.design_hash}.png")
            print(f"wrote {png}")
    except ModelError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
