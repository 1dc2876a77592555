"""The stored reduced body (Hurty-Craig-Bampton, NPZ): loading, the committed bodies, the
plant's condensed body."""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from ...errors import ParameterError
from .design import _MM, BODIES, DEFAULT_DESIGN, PIPELINE_VERSION, PlateDesign, load_design

#: interface order of the HCB; the first (hub) defines the reference frame
INTERFACES = ("hub", "pad1", "pad2", "pad3")
N_EIGEN_REPORTED = 4  # fixed-interface eigenmodes computed for their frequencies only
EIGEN_ITERATIONS = 20  # PINVIT iterations (15 -> 25 changes the 4 frequencies by < 0.1 %)

_FFRF_KEYS = ("mPsiTildePsi", "mPsiTildePsiTilde", "mPhitTPsi", "mPhitTPsiTilde",
              "mXRefTildePsi", "mXRefTildePsiTilde")


@dataclass
class ReducedPlate:
    """What the plant needs of the reduced plate (SI), loadable without ngsolve.

    Mode shapes only at the kept mesh nodes (``node_positions``): the 4 nodes of each pad
    marker and of the hub check marker. ``pad_nodes`` (3, 4) index into them with weights
    ``pad_weights`` (3, 4) whose weighted node centroid is the bore centre exactly, so the
    marker moves like the rigid insert's centre. The FFRF mass terms are of the full mesh.
    """

    design_hash: str
    design: dict  # file units, as design_to_dict
    refine: int
    stiffness: np.ndarray  # (m, m) reduced (modal) stiffness [N/m-ish]
    mass_modal: np.ndarray  # (m, m)
    mass: float  # plate + inserts [kg]
    inertia: np.ndarray  # (3, 3) about the reference point (plate centre)
    center_of_mass: np.ndarray  # (3,)
    ffrf: dict  # the six special FFRF matrices (full mesh)
    node_positions: np.ndarray  # (n_k, 3) kept nodes, plate frame
    node_modes: np.ndarray  # (3 n_k, m) mode shapes at the kept nodes (xyz per node)
    pad_nodes: np.ndarray  # (3, 4) int, into node_positions
    pad_weights: np.ndarray  # (3, 4)
    hub_nodes: np.ndarray  # (4,) int
    pad_points: np.ndarray  # (3, 3) bore centres
    gauge_matrix: np.ndarray  # (3, m): bridge signal per side [strain] = G q
    extension_matrix: np.ndarray  # (3, m): side-length change [m] = E q (linear)
    eigenfrequencies_hz: np.ndarray  # fixed-interface modes (all four interfaces clamped)
    info: dict  # mesh size, timings, ...

    @property
    def n_modes(self) -> int:
        return int(self.stiffness.shape[0])

    def pad_modes(self) -> np.ndarray:
        """(9, m): displacement of the three pad centres per modal coordinate."""
        phi = self.node_modes.reshape(-1, 3, self.n_modes)
        out = np.zeros((9, self.n_modes))
        for i in range(3):
            out[3 * i:3 * i + 3] = np.einsum("k,kcm->cm", self.pad_weights[i],
                                             phi[self.pad_nodes[i]])
        return out

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        arrays = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                  if isinstance(getattr(self, f.name), np.ndarray)}
        arrays.update({f"ffrf_{k}": v for k, v in self.ffrf.items()})
        meta = {"design_hash": self.design_hash, "design": self.design,
                "refine": self.refine, "mass": self.mass, "info": self.info,
                "pipeline": PIPELINE_VERSION}
        tmp = path.with_suffix(".tmp.npz")
        np.savez_compressed(tmp, meta=np.array(json.dumps(meta)), **arrays)
        tmp.replace(path)
        return path


def load_reduced(path: str | Path) -> ReducedPlate:
    """Read a reduced plate NPZ (numpy only)."""
    path = Path(path)
    try:
        z = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise ParameterError(f"cannot read reduced plate {path}: {exc}") from exc
    with z:
        meta = json.loads(str(z["meta"]))
        kw = {f.name: z[f.name] for f in dataclasses.fields(ReducedPlate)
              if f.name in z.files}
        ffrf = {k: z[f"ffrf_{k}"] for k in _FFRF_KEYS}
    return ReducedPlate(design_hash=meta["design_hash"], design=meta["design"],
                        refine=int(meta["refine"]), mass=float(meta["mass"]), ffrf=ffrf,
                        info=meta["info"], **kw)


def body_path(design: PlateDesign, folder: str | Path | None = None) -> Path:
    """Where the reduced body of ``design`` is stored: ``plate_<hash>.npz`` in ``folder``
    (default: the committed bodies, models/params/plates/)."""
    return Path(BODIES if folder is None else folder) / f"plate_{design.hash()}.npz"


def available_web_thicknesses_mm(design: PlateDesign | None = None) -> list[float]:
    """Web thicknesses [mm] with a committed reduced body, the rest of ``design`` (default:
    plate.toml) as it is."""
    d = load_design() if design is None else design
    out = []
    for f in sorted(BODIES.glob("plate_*.npz")):
        w = load_reduced(f).design["flexure"]["web_thickness_mm"]
        if body_path(d.replace(web_thickness=w * _MM)).name == f.name:
            out.append(float(w))
    return sorted(out)


def reduced_for(design: PlateDesign, cache_dir: str | Path | None = None) -> ReducedPlate:
    """The stored reduced body of ``design``: the committed one (models/params/plates/) or,
    failing that, one in ``cache_dir`` (made by ``python -m models plate``). Refuses a design
    without one, naming what exists and how to make it: the plant needs no mesher."""
    for folder in (BODIES, cache_dir):
        if folder is None:
            continue
        path = body_path(design, folder)
        if path.exists():
            red = load_reduced(path)
            if red.design_hash != design.hash(red.refine):
                raise ParameterError(f"{path} holds design {red.design_hash}, not "
                                     f"{design.hash(red.refine)}")
            return red
    ws = ", ".join(f"{w:g}" for w in available_web_thicknesses_mm())
    where = f"models/params/{BODIES.name}/" + ("" if cache_dir is None else f" or {cache_dir}")
    raise ParameterError(
        f"no reduced plate body for design {design.hash()} (web_thickness_mm = "
        f"{design.web_thickness / _MM:g}) in {where}; committed web thicknesses [mm]: {ws}. "
        f"Make it with `python -m models plate --web-thickness-mm W --commit-body` (needs "
        f"the [fe] extra)")


def condensed(red: ReducedPlate) -> ReducedPlate:
    """The body with the pads' rotations condensed out statically: 9 modal coordinates, the
    pad centres' displacements (pad_modes() = I), kept at three nodes, the pad centres.
    Exact in statics wherever the pads take
    forces only (the legs' spherical joints): q = T u with T = K^-1 Phi^T (Phi K^-1 Phi^T)^-1
    minimises the strain energy for the pad displacements u. Dynamically it drops the pad
    rotations' own (kHz) modes. Every matrix transforms with T; the FFRF terms built on the
    skew-symmetric mode matrices (PsiTilde) with T (x) I3, as PsiTilde is linear in Psi."""
    phi = red.pad_modes()
    ki = np.linalg.solve(red.stiffness, phi.T)
    t = ki @ np.linalg.inv(phi @ ki)
    b = np.kron(t, np.eye(3))
    f = red.ffrf
    ffrf = {"mPsiTildePsi": b.T @ f["mPsiTildePsi"] @ t,
            "mPsiTildePsiTilde": b.T @ f["mPsiTildePsiTilde"] @ b,
            "mPhitTPsi": f["mPhitTPsi"] @ t, "mPhitTPsiTilde": f["mPhitTPsiTilde"] @ b,
            "mXRefTildePsi": f["mXRefTildePsi"] @ t,
            "mXRefTildePsiTilde": f["mXRefTildePsiTilde"] @ b}
    sym = lambda a: 0.5 * (a + a.T)  # noqa: E731
    # the kept nodes become the three pad centres (their modes: phi T = I) and the hub's
    # nodes: a pad marker is then one node of weight 1 instead of four (Exudyn evaluates the
    # mode basis only at the marker nodes; the FFRF mass terms are of the full mesh)
    hub = red.node_modes.reshape(-1, 3, red.n_modes)[red.hub_nodes] @ t
    modes = np.vstack([phi @ t, hub.reshape(-1, t.shape[1])])
    return dataclasses.replace(
        red, stiffness=sym(t.T @ red.stiffness @ t), mass_modal=sym(t.T @ red.mass_modal @ t),
        ffrf=ffrf, node_positions=np.vstack([red.pad_points, red.node_positions[red.hub_nodes]]),
        node_modes=modes, pad_nodes=np.arange(3)[:, None], pad_weights=np.ones((3, 1)),
        hub_nodes=3 + np.arange(len(red.hub_nodes)), gauge_matrix=red.gauge_matrix @ t,
        extension_matrix=red.extension_matrix @ t, info={**red.info, "condensed": True})


def plant_body(p, pp) -> ReducedPlate:
    """The reduced body the plant uses: plate.toml beside the plant parameter file (else the
    package's) with plant.toml's ``fe_web_thickness_mm``, checked against the prototype's
    geometry; its body from the ``plates/`` folder beside that design file, the pad rotations
    condensed out (:func:`condensed`: 9 instead of 18 modal coordinates, the same statics).
    Cached."""
    folder = Path(pp.source).parent
    design_file = folder / "plate.toml"
    if not design_file.is_file():
        design_file = DEFAULT_DESIGN
    # to 1e-6 mm: a study's 0.8 mm made by arithmetic finds the body made for 0.8 mm
    web = round(float(pp.plate.fe_web_thickness) / _MM, 6) * _MM
    return _plant_body(str(design_file), web, float(p.geometry.plate_circumradius))


@lru_cache(maxsize=8)
def _plant_body(design_file: str, web_thickness: float, circumradius: float) -> ReducedPlate:
    base = load_design(design_file)
    d = base.replace(web_thickness=web_thickness)
    if abs(d.pad_circumradius - circumradius) > 1e-9:
        raise ParameterError(
            f"{design_file}: [outline] pad_circumradius_mm = {d.pad_circumradius * 1e3:g} "
            f"differs from the prototype's plate_circumradius_mm = {circumradius * 1e3:g}")
    bodies = Path(design_file).parent / BODIES.name
    path = body_path(d, bodies)
    if path.exists():
        return condensed(load_reduced(path))
    try:
        return condensed(reduced_for(d))
    except ParameterError as exc:
        raise ParameterError(f"plant parameters [plate] fe_web_thickness_mm = "
                             f"{web_thickness * 1e3:g}: {exc}") from None


def default_reduced(design: PlateDesign | None = None) -> ReducedPlate:
    """The committed reduced body of the default design (plate.toml); refuses a stale one
    (none whose hash is plate.toml's)."""
    return reduced_for(load_design() if design is None else design)


