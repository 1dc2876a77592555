"""The direct (unreduced) FE solve with ngsolve, and a side-bar sub-model: checks of the
reduction."""

from __future__ import annotations

import time

import numpy as np

from ...statics import side_length_jacobian
from .design import PlateDesign, _derived, _side_frame, gauge_layout, pad_points, slits
from .mesh import (
    _fem_from_mesh_any,
    _modes_at_points,
    _polygon_face,
    _prism,
    _restrict,
    _slot_face,
    mesh_plate,
)
from .reduced import ReducedPlate
from .response import unit_internal_loads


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


