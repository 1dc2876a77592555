"""The plate design file (models/params/plate.toml): its schema, loader and checks, and the plane
layout it draws (numpy only): pads, windows, slits, webs and gauge lines."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ... import schema
from ...errors import ParameterError
from ...statics import SIDES

PARAMS = Path(__file__).resolve().parents[2] / "params"
DEFAULT_DESIGN = PARAMS / "plate.toml"
#: the committed reduced bodies (stripped NPZ), ``plate_<design hash>.npz``: the default
#: design and the web-thickness variants the plant and the studies may use without a mesher
BODIES = PARAMS / "plates"
#: bump when the pipeline changes what a design produces (part of the cache key)
PIPELINE_VERSION = "plate_fe-4"
_MM = schema.MM
_N_PER_MM = schema.N_PER_MM


@dataclass(frozen=True)
class PlateDesign:
    """The plate design in SI units (see plate.toml for the meaning of every value)."""

    pad_circumradius: float
    thickness: float
    corner_radius: float
    side_width: float
    window_corner_radius: float
    pad_bore_diameter: float
    hub_bore_diameter: float
    pad_insert_mass: float
    hub_inradius: float
    spoke_width: float
    tbar_radius: float
    tbar_half_length: float
    tbar_thickness: float
    web_thickness: float
    web_length: float
    slit_width: float
    gauge_length: float
    gauge_end_clearance: float
    gauge_inset: float
    gauge_grid_width: float
    gauge_grid_lines: int
    youngs_modulus: float
    poissons_ratio: float
    density: float
    element_order: int
    maxh: float
    web_maxh: float
    corner_maxh: float
    source: str = dataclasses.field(default="<dict>", compare=False)

    def replace(self, **changes) -> PlateDesign:
        """A copy with some fields changed (SI values), re-checked for consistency."""
        d = dataclasses.replace(self, **changes)
        _check_design(d, d.source)
        return d

    def values(self) -> dict[str, float]:
        """The design values (SI) without the source: what the cache hash is made of."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if f.name != "source"}

    def hash(self, refine: int = 0) -> str:
        """Hash of the design, the mesh refinement and the pipeline version (hex, 16)."""
        key = json.dumps({"design": {k: repr(v) for k, v in self.values().items()},
                          "refine": int(refine), "pipeline": PIPELINE_VERSION},
                         sort_keys=True)
        return hashlib.sha256(key.encode()).hexdigest()[:16]

    def refined(self, times: int = 1) -> PlateDesign:
        """Both mesh sizes halved ``times`` times."""
        f = 0.5 ** int(times)
        return dataclasses.replace(self, maxh=self.maxh * f, web_maxh=self.web_maxh * f,
                                   corner_maxh=self.corner_maxh * f)


def _f(key, attr, factor, lo, hi, integer=False) -> schema.Field:
    if integer:
        return schema.integer(key, attr, lo, hi)
    return schema.number(key, attr, lo, hi, factor)


#: section -> fields (models.schema: the project's one loader); ranges in file units
PLATE_SCHEMA: dict[str, list[schema.Field]] = {
    "outline": [
        _f("pad_circumradius_mm", "pad_circumradius", _MM, 20.0, 500.0),
        _f("thickness_mm", "thickness", _MM, 1.0, 50.0),
        _f("corner_radius_mm", "corner_radius", _MM, 2.0, 50.0),
        _f("side_width_mm", "side_width", _MM, 2.0, 60.0),
        _f("window_corner_radius_mm", "window_corner_radius", _MM, 0.0, 20.0),
    ],
    "bores": [
        _f("pad_bore_diameter_mm", "pad_bore_diameter", _MM, 1.0, 40.0),
        _f("hub_bore_diameter_mm", "hub_bore_diameter", _MM, 1.0, 60.0),
        _f("pad_insert_mass_kg", "pad_insert_mass", 1.0, 0.0, 1.0),
    ],
    "hub": [
        _f("hub_inradius_mm", "hub_inradius", _MM, 2.0, 100.0),
    ],
    "spokes": [
        _f("spoke_width_mm", "spoke_width", _MM, 0.5, 30.0),
        _f("tbar_radius_mm", "tbar_radius", _MM, 5.0, 400.0),
        _f("tbar_half_length_mm", "tbar_half_length", _MM, 1.0, 100.0),
        _f("tbar_thickness_mm", "tbar_thickness", _MM, 0.2, 20.0),
    ],
    "flexure": [
        _f("web_thickness_mm", "web_thickness", _MM, 0.2, 10.0),
        _f("web_length_mm", "web_length", _MM, 0.5, 50.0),
        _f("slit_width_mm", "slit_width", _MM, 0.1, 5.0),
    ],
    "gauges": [
        _f("gauge_length_mm", "gauge_length", _MM, 0.1, 10.0),
        _f("gauge_end_clearance_mm", "gauge_end_clearance", _MM, 0.0, 10.0),
        _f("gauge_inset_mm", "gauge_inset", _MM, 0.01, 2.0),
        _f("gauge_grid_width_mm", "gauge_grid_width", _MM, 0.0, 50.0),
        _f("gauge_grid_lines", "gauge_grid_lines", 1, 1, 99, integer=True),
    ],
    "material": [
        _f("youngs_modulus_gpa", "youngs_modulus", 1e9, 1.0, 1000.0),
        _f("poissons_ratio", "poissons_ratio", 1.0, 0.0, 0.49),
        _f("density_kg_per_m3", "density", 1.0, 100.0, 30000.0),
    ],
    "mesh": [
        _f("element_order", "element_order", 1, 1, 2, integer=True),
        _f("maxh_mm", "maxh", _MM, 0.05, 50.0),
        _f("web_maxh_mm", "web_maxh", _MM, 0.01, 10.0),
        _f("corner_maxh_mm", "corner_maxh", _MM, 0.005, 10.0),
    ],
}


def _refuse(where: str, msg: str) -> ParameterError:
    return ParameterError(f"{where}: {msg}")


def design_from_dict(data: dict[str, Any], where: str = "<dict>") -> PlateDesign:
    """Validate a parsed design file (file units) into a :class:`PlateDesign`: every key
    (models.schema), then the dimensions against each other."""
    sections = schema.parse_sections(data, PLATE_SCHEMA, where)
    d = PlateDesign(**{k: v for sec in sections.values() for k, v in sec.items()},
                    source=where)
    _check_design(d, where)
    return d


def design_to_dict(d: PlateDesign) -> dict[str, dict[str, float]]:
    """The file-unit dictionary of a design (inverse of :func:`design_from_dict`)."""
    out: dict[str, dict[str, float]] = {}
    for section, fields in PLATE_SCHEMA.items():
        out[section] = {}
        for fld in fields:
            v = getattr(d, fld.attr)
            out[section][fld.key] = int(v) if fld.kind == "int" else float(v) / fld.factor
    return out


def load_design(path: str | Path | None = None, **overrides_file_units) -> PlateDesign:
    """Read and validate a design file (default plate.toml); ``overrides_file_units`` maps
    file keys (``web_thickness_mm=1.0``) to values that replace the file's before checking."""
    path = Path(path) if path is not None else DEFAULT_DESIGN
    data = schema.read_toml(path, what="plate design file")
    for key, value in overrides_file_units.items():
        sections = [s for s, fl in PLATE_SCHEMA.items() if any(f.key == key for f in fl)]
        if not sections:
            raise ParameterError(f"{path}: override of unknown key {key!r}")
        data.setdefault(sections[0], {})[key] = value
    return design_from_dict(data, where=str(path))


def _check_design(d: PlateDesign, where: str) -> None:
    """Dimensions against each other; every message names the keys and values."""
    mm = 1e3
    g = _derived(d)
    checks = [
        (d.pad_bore_diameter / 2 < d.corner_radius - 1e-3,
         f"[bores] pad_bore_diameter_mm = {d.pad_bore_diameter * mm:g} must leave >= 1 mm of "
         f"wall inside [outline] corner_radius_mm = {d.corner_radius * mm:g}"),
        (d.hub_bore_diameter / 2 < d.hub_inradius - 2e-3,
         f"[bores] hub_bore_diameter_mm = {d.hub_bore_diameter * mm:g} must leave >= 2 mm of "
         f"wall inside [hub] hub_inradius_mm = {d.hub_inradius * mm:g}"),
        (g["d_in"] > d.hub_inradius + 5e-3,
         f"[outline] side_width_mm = {d.side_width * mm:g} leaves no window: the inner edge "
         f"({g['d_in'] * mm:.3g} mm from the centre) must be > 5 mm beyond [hub] "
         f"hub_inradius_mm = {d.hub_inradius * mm:g}"),
        (d.web_length < d.side_width - 2 * d.slit_width,
         f"[flexure] web_length_mm = {d.web_length * mm:g} must be below [outline] "
         f"side_width_mm - 2 slit_width_mm = {(d.side_width - 2 * d.slit_width) * mm:g} "
         f"(the slits would cut the side through)"),
        (g["tbar_y_free"] >= d.tbar_half_length + 0.5e-3,
         f"[spokes] tbar_half_length_mm = {d.tbar_half_length * mm:g} must be at least 0.5 mm "
         f"below the window's half-width at tbar_radius_mm = {d.tbar_radius * mm:g}, "
         f"{g['tbar_y_free'] * mm:.3g} mm"),
        (d.tbar_half_length > d.spoke_width / 2 + 2 * d.slit_width,
         f"[spokes] tbar_half_length_mm = {d.tbar_half_length * mm:g} must exceed half the "
         f"spoke_width_mm = {d.spoke_width * mm:g} plus two slit widths"),
        (g["spoke_start"] < d.tbar_radius - 5e-3,
         f"[spokes] tbar_radius_mm = {d.tbar_radius * mm:g} must be > 5 mm beyond the spoke's "
         f"root at {g['spoke_start'] * mm:.3g} mm"),
        (d.tbar_radius + d.tbar_thickness + d.slit_width + 2e-3
         < d.pad_circumradius - d.pad_bore_diameter / 2,
         f"[spokes] tbar_radius_mm + tbar_thickness_mm + slit = "
         f"{(d.tbar_radius + d.tbar_thickness + d.slit_width) * mm:g} must stay > 2 mm inside "
         f"the pad bore (at {(d.pad_circumradius - d.pad_bore_diameter / 2) * mm:g} mm)"),
        (g["flex_half_span"] < 0.25 * g["side_length"],
         f"[flexure] the meander ({2 * g['flex_half_span'] * mm:.3g} mm along the side) must "
         f"take < half the side ({g['side_length'] * mm:.3g} mm)"),
        (d.gauge_length + d.gauge_end_clearance < d.web_length / 2,
         f"[gauges] gauge_length_mm + gauge_end_clearance_mm = "
         f"{(d.gauge_length + d.gauge_end_clearance) * mm:g} must be below half the "
         f"web_length_mm = {d.web_length * mm:g}"),
        (2 * d.gauge_inset < d.web_thickness and 2 * d.gauge_inset < d.thickness,
         f"[gauges] gauge_inset_mm = {d.gauge_inset * mm:g} must be below half the web "
         f"thickness ({d.web_thickness * mm:g} mm)"),
        (d.gauge_grid_width <= d.thickness - 2 * d.gauge_inset + 1e-12,
         f"[gauges] gauge_grid_width_mm = {d.gauge_grid_width * mm:g} must fit the slit face "
         f"inside the insets: at most thickness_mm - 2 gauge_inset_mm = "
         f"{(d.thickness - 2 * d.gauge_inset) * mm:g}"),
        (d.gauge_grid_lines % 2 == 1 and (d.gauge_grid_lines > 1 or d.gauge_grid_width == 0),
         f"[gauges] gauge_grid_lines = {d.gauge_grid_lines} must be odd (symmetric about the "
         f"mid-plane, one line on it), and > 1 for a grid_width > 0"),
        (d.web_maxh <= d.maxh,
         f"[mesh] web_maxh_mm = {d.web_maxh * mm:g} must not exceed maxh_mm = {d.maxh * mm:g}"),
        (d.corner_maxh <= d.web_maxh,
         f"[mesh] corner_maxh_mm = {d.corner_maxh * mm:g} must not exceed web_maxh_mm = "
         f"{d.web_maxh * mm:g}"),
    ]
    if d.window_corner_radius > 0:
        for poly in window_polygons(d):
            tl = _fillet_tangent_lengths(poly, d.window_corner_radius)
            edges = np.linalg.norm(np.roll(poly, -1, axis=0) - poly, axis=1)
            if np.any(edges < tl + np.roll(tl, -1) + 0.2e-3):
                checks.append((False, f"[outline] window_corner_radius_mm = "
                                      f"{d.window_corner_radius * mm:g} does not fit the "
                                      f"window's shortest edge ({edges.min() * mm:.3g} mm)"))
                break
    for ok, msg in checks:
        if not ok:
            raise _refuse(where, msg)


def check_against_geometry(d: PlateDesign, geometry) -> None:
    """Refuse a plate whose pads are not at the prototype's input points (plate circumradius)."""
    if abs(d.pad_circumradius - geometry.plate_circumradius) > 1e-9:
        raise ParameterError(
            f"plate design: [outline] pad_circumradius_mm = {d.pad_circumradius * 1e3:g} differs "
            f"from the prototype's plate_circumradius_mm = {geometry.plate_circumradius * 1e3:g}")


# the plane layout (numpy only)

_ANG = 2.0 * np.pi / 3.0 * np.arange(3)


def pad_points(d: PlateDesign) -> np.ndarray:
    """Pad centres a_i (3, 3) [m] in the plate frame (= frames().plate_local)."""
    return np.column_stack([d.pad_circumradius * np.cos(_ANG),
                            d.pad_circumradius * np.sin(_ANG), np.zeros(3)])


def _derived(d: PlateDesign) -> dict[str, float]:
    r = d.pad_circumradius
    d_out = r / 2 + d.corner_radius
    d_in = d_out - d.side_width
    # window half-width (from the pad's radial line) at the T-bar's inner edge, pad 1 and side
    # 12 (normal at 60 deg): 0.5 x + sin60 y = d_in
    y_free = (d_in - 0.5 * d.tbar_radius) / np.sin(np.pi / 3)
    # spoke edge y = b_s/2 meets the hub cut 0.5 x + sin60 y = r_hub
    spoke_start = (d.hub_inradius - np.sin(np.pi / 3) * d.spoke_width / 2) / 0.5
    pitch = d.web_thickness + d.slit_width
    return {"d_out": d_out, "d_in": d_in, "tbar_y_free": y_free, "spoke_start": spoke_start,
            "pitch": pitch, "flex_half_span": pitch + d.slit_width,
            "side_length": r * np.sqrt(3.0),
            "slit_depth": (d.side_width + d.web_length) / 2}


def _side_frame(d: PlateDesign, s: int):
    """Midpoint m, unit along the side e (pad j -> k), unit outward normal n (2-D)."""
    a = pad_points(d)[:, :2]
    j, k = SIDES[s]
    m = 0.5 * (a[j] + a[k])
    e = (a[k] - a[j]) / np.linalg.norm(a[k] - a[j])
    n = m / np.linalg.norm(m)
    return m, e, n


def _clip(poly: np.ndarray, normal, offset) -> np.ndarray:
    """Sutherland-Hodgman: keep the part of a convex polygon with normal . x <= offset."""
    out = []
    nn = np.asarray(normal, float)
    for i in range(len(poly)):
        p, q = poly[i], poly[(i + 1) % len(poly)]
        fp, fq = nn @ p - offset, nn @ q - offset
        if fp <= 0:
            out.append(p)
        if fp * fq < 0:
            out.append(p + fp / (fp - fq) * (q - p))
    return np.array(out)


def window_polygons(d: PlateDesign) -> list[np.ndarray]:
    """The three windows (convex polygons, (n, 2) [m], CCW), one per side, in SIDES order."""
    g = _derived(d)
    a = pad_points(d)[:, :2]
    polys = []
    for s, (j, k) in enumerate(SIDES):
        _, _, n = _side_frame(d, s)
        big = 10 * d.pad_circumradius
        poly = np.array([[-big, -big], [big, -big], [big, big], [-big, big]])
        poly = _clip(poly, n, g["d_in"])
        poly = _clip(poly, -n, -d.hub_inradius)
        for p in (j, k):
            e_p = a[p] / np.linalg.norm(a[p])
            t_p = np.array([-e_p[1], e_p[0]])
            if t_p @ n < 0:
                t_p = -t_p
            poly = _clip(poly, -t_p, -d.spoke_width / 2)
            poly = _clip(poly, e_p, d.tbar_radius)
        # CCW order
        c = poly.mean(axis=0)
        ang = np.arctan2(poly[:, 1] - c[1], poly[:, 0] - c[0])
        polys.append(poly[np.argsort(ang)])
    return polys


def slits(d: PlateDesign) -> list[dict]:
    """All slits as dicts: 'p0' (open or closed end), 'p1' (closed end), 'width',
    'round0' (p0 end closed too), 'group' ('side<s>' or 'tbar<i>') [m, 2-D]."""
    g = _derived(d)
    out = []
    depth, ov = g["slit_depth"], 1e-3  # overshoot beyond an edge
    s_w = d.slit_width
    for s in range(3):
        m, e, n = _side_frame(d, s)
        for u, from_outer in ((-g["pitch"], True), (0.0, False), (g["pitch"], True)):
            if from_outer:
                p0 = m + u * e + (g["d_out"] - m @ n + ov) * n
                p1 = m + u * e + (g["d_out"] - m @ n - depth + s_w / 2) * n
            else:
                p0 = m + u * e + (g["d_in"] - m @ n - ov) * n
                p1 = m + u * e + (g["d_in"] - m @ n + depth - s_w / 2) * n
            out.append({"p0": p0, "p1": p1, "width": s_w, "round0": False,
                        "group": f"side{s}"})
    a = pad_points(d)[:, :2]
    for i in range(3):
        e_p = a[i] / np.linalg.norm(a[i])
        t_p = np.array([-e_p[1], e_p[0]])
        rc = d.tbar_radius + d.tbar_thickness + s_w / 2
        half = d.tbar_half_length - s_w / 2
        out.append({"p0": rc * e_p - half * t_p, "p1": rc * e_p + half * t_p, "width": s_w,
                    "round0": True, "group": f"tbar{i}"})
    return out


def web_geometry(d: PlateDesign, s: int) -> dict:
    """Webs of side s in its frame: u along the side from the midpoint, v outward from the
    centre. Returns the webs' u-intervals, the free v-interval and the frame."""
    g = _derived(d)
    m, e, n = _side_frame(d, s)
    p, sw = g["pitch"], d.slit_width
    v0 = g["d_out"] - g["slit_depth"]  # deepest point of the outer slits
    v1 = g["d_in"] + g["slit_depth"]  # deepest point of the inner slit
    return {"m": m, "e": e, "n": n, "v0": v0, "v1": v1,
            "webs": [(-p + sw / 2, -sw / 2), (sw / 2, p - sw / 2)]}


def gauge_layout(d: PlateDesign) -> tuple[np.ndarray, np.ndarray]:
    """Virtual gauges: sample lines (n_l, 2, 3) [m] (each line's two end points) and the
    bridge coefficients (3, n_l): side signal = sum_l c[s, l] (u(P2) - u(P1)) . dir_l / length.

    Per web: one gauge along v (the web's axis) at each end of its free length ('lo' near
    v0, 'hi' near v1) on each slit face (inset), 8 per side. A gauge reads the mean strain
    over its grid, gauge_length along v by gauge_grid_width across the face's depth (z),
    centred on the mid-plane: ``gauge_grid_lines`` lines evenly across it, each the
    displacement difference of its ends (exact along v, sampled across z).
    The bridge (lo - hi) x (face A - face B), web 2 with the opposite sign (mirror image),
    averaged over the 2 webs: the web's bending-moment gradient, i.e. the side force; a
    uniform strain (web axial force = side shear) and a constant moment along the web (side
    bending) cancel. Symmetric about the mid-plane within each gauge: the out-of-plane
    bending of the webs under F_z and the plate's own bending (strain ~ z) and the webs'
    torsion warping (~ u z) cancel in every gauge, not only between a top and a bottom gauge
    (point gauges at the corners read the mesh's asymmetry of these large out-of-plane
    strains: 1.6 % of F_z on the internal channels, docs/plate_fe.md)."""
    pts, coef = [], []
    n_z = d.gauge_grid_lines
    zs = (np.linspace(-0.5, 0.5, n_z) * d.gauge_grid_width) if n_z > 1 else np.zeros(1)
    for s in range(3):
        wg = web_geometry(d, s)
        m, e, n = wg["m"], wg["e"], wg["n"]
        vm = m @ n
        for iw, (ua, ub) in enumerate(wg["webs"]):
            sgn_w = 1.0 if iw == 0 else -1.0
            for end, (va, vb) in (
                    (+1.0, (wg["v0"] + d.gauge_end_clearance,
                            wg["v0"] + d.gauge_end_clearance + d.gauge_length)),
                    (-1.0, (wg["v1"] - d.gauge_end_clearance - d.gauge_length,
                            wg["v1"] - d.gauge_end_clearance))):
                for face, u in ((+1.0, ua + d.gauge_inset), (-1.0, ub - d.gauge_inset)):
                    for z in zs:
                        p1 = m + u * e + (va - vm) * n
                        p2 = m + u * e + (vb - vm) * n
                        pts.append([[*p1, z], [*p2, z]])
                        c = np.zeros(3)
                        # (lo - hi) x (face A - face B), summed over 2 webs, mean over the grid
                        c[s] = sgn_w * end * face / (2 * 2 * 2 * len(zs))
                        coef.append(c)
    return np.array(pts), np.array(coef).T


def _fillet_tangent_lengths(poly: np.ndarray, r: float) -> np.ndarray:
    """Distance from each vertex of a convex CCW polygon to the tangent points of a fillet
    of radius r: r tan(phi/2), phi the exterior (turn) angle."""
    d_in = poly - np.roll(poly, 1, axis=0)
    d_out = np.roll(poly, -1, axis=0) - poly
    d_in /= np.linalg.norm(d_in, axis=1)[:, None]
    d_out /= np.linalg.norm(d_out, axis=1)[:, None]
    phi = np.arccos(np.clip(np.sum(d_in * d_out, axis=1), -1.0, 1.0))
    return r * np.tan(phi / 2)


