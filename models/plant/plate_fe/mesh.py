"""The plate meshed with netgen OCC (named bores pad1..3, hub), and the mesh drawn."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...errors import ModelError
from ...statics import SIDES
from .design import (
    PlateDesign,
    _derived,
    _fillet_tangent_lengths,
    _side_frame,
    gauge_layout,
    pad_points,
    slits,
    web_geometry,
    window_polygons,
)
from .reduced import INTERFACES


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
            f"{d.tbar_thickness * 1e3:g} mm; red: virtual gauges (grids on the slit faces, "
            f"seen from above)")
    fig.suptitle(info)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path

