"""The Exudyn FEM Hurty-Craig-Bampton reduction of the meshed plate, cached by design hash."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ...statics import side_length_jacobian
from .design import PlateDesign, design_to_dict, gauge_layout, pad_points
from .mesh import (
    _fem_from_mesh,
    _four_node_marker,
    _modes_at_points,
    _peak_rss_mb,
    mesh_plate,
    require_mesher,
)
from .reduced import (
    _FFRF_KEYS,
    EIGEN_ITERATIONS,
    INTERFACES,
    N_EIGEN_REPORTED,
    ReducedPlate,
    body_path,
    load_reduced,
)


def _quiet(message: str) -> None:
    pass


def reduce_plate(d: PlateDesign, cache_dir: str | Path | None = None, refine: int = 0,
                 keep_full: bool = False, n_eigen: int = N_EIGEN_REPORTED,
                 verbose: bool = False, progress=None):
    """Mesh, reduce (HCB: hub + 3 pad interfaces, 18 static modes) and store the plate.

    Cached in ``cache_dir`` as ``plate_<hash>.npz`` (hash of design, refine, pipeline);
    a cached file is loaded instead of recomputed. ``refine`` halves both mesh sizes that
    many times. With ``keep_full`` (no caching then) returns ``(reduced, full)`` where
    ``full`` holds the mesh, the FEMinterface, fes and the full static basis for checks.
    ``n_eigen`` fixed-interface eigenmodes are computed for their frequencies (0: none, for
    design scans); they are not part of the stored basis. ``progress`` (a callable taking one
    line, e.g. ``print``) is told each stage as it starts and how long the last one took:
    the reduction takes minutes.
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

    say = _quiet if progress is None else progress
    web = f"web {d.web_thickness * 1e3:g} mm"
    timings = {}
    t0 = time.perf_counter()
    say(f"plate {h} ({web}): 1/5 meshing (netgen OCC)")
    mesh = mesh_plate(dm)
    timings["mesh_s"] = time.perf_counter() - t0
    n_tets, n_vertices = mesh.ne, mesh.nv
    say(f"plate {h}: meshed, {n_tets} tets in {timings['mesh_s']:.0f} s; 2/5 assembling "
        f"M and K")
    t1 = time.perf_counter()
    fem, bfM, bfK, fes, sets, area_w = _fem_from_mesh(dm, mesh)
    timings["assemble_s"] = time.perf_counter() - t1
    say(f"plate {h}: assembled in {timings['assemble_s']:.0f} s; 3/5 Hurty-Craig-Bampton "
        f"(18 static modes, {int(n_eigen)} fixed-interface eigenmodes)")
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
    say(f"plate {h}: HCB in {timings['hcb_s']:.0f} s; 4/5 FFRF mass terms")
    t1 = time.perf_counter()
    cms = ObjectFFRFreducedOrderInterface(fem)
    timings["ffrf_terms_s"] = time.perf_counter() - t1
    say(f"plate {h}: FFRF terms in {timings['ffrf_terms_s']:.0f} s; 5/5 markers and gauges")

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
    say(f"plate {h}: reduced in {timings['total_s']:.0f} s, peak "
        f"{red.info['peak_rss_mb'] / 1024:.1f} GB")
    if cache is not None and not keep_full and n_eigen == N_EIGEN_REPORTED:
        red.save(cache)
    if keep_full:
        return red, {"mesh": mesh, "fem": fem, "fes": fes, "basis": basis, "sets": sets,
                     "area_weights": area_w, "bfK": bfK, "bfM": bfM, "design": dm}
    return red


