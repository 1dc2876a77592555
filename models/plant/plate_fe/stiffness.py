"""The plate's stiffness in the paper's channels, its cross-talk and the printed summary."""

from __future__ import annotations

import numpy as np

from ...statics import SIDES
from .design import _N_PER_MM
from .reduced import ReducedPlate
from .response import SIGNALS, fig10_table, modal_response, raw_response, unit_internal_loads


def internal_coupling_matrix(red: ReducedPlate) -> np.ndarray:
    """N N^T (3, 3) of the plate's pad triangle (models.statics.internal_coupling)."""
    from ...statics import internal_coupling

    return internal_coupling(red.pad_points)


def internal_stiffness(red: ReducedPlate) -> np.ndarray:
    """K_int (3, 3) [N/m]: internal forces f_i (paper's channels, compression positive) per
    side shortening, hub clamped. An ideal spring plate (sides k_s, no mount) gives
    k_s N N^T: diagonal 2 k_s, off-diagonal k_s / 2."""
    ext = red.extension_matrix @ modal_response(red, unit_internal_loads(red))
    return -np.linalg.inv(ext)


def side_stiffness(red: ReducedPlate) -> np.ndarray:
    """The internal stiffness of the plate in the side channels (3, 3) [N/m]: side force
    (s = (N N^T)^-1 f_i, compression positive) per side shortening, hub clamped. The spring
    plate (models/plant/builder.py) gives its slit_stiffness on the diagonal and ~0 off it; here
    the spokes (in parallel with the flexures) add to both."""
    return np.linalg.solve(internal_coupling_matrix(red), internal_stiffness(red))


def crosstalk(red: ReducedPlate, signal: str = "gauge") -> float:
    """Uncalibrated cross-talk in the side-force channels: the largest off-diagonal raw
    response to a unit side force relative to the diagonal of its column."""
    d = raw_response(red, signal) @ internal_coupling_matrix(red)
    rel = np.abs(d / np.diag(d)[None, :])
    return float(np.max(rel - np.diag(np.diag(rel))))


def mount_and_side_springs(red: ReducedPlate) -> dict:
    """Equivalent springs from the 9 x 9 pad stiffness (hub clamped, pad rotations free):
    per side the axial pad-to-pad spring [N/m]; per pad the hub-to-pad mount (the force on
    the pad when all pads translate together) radial, tangential, vertical [N/m]."""
    phi = red.pad_modes()
    k = np.linalg.inv(phi @ np.linalg.solve(red.stiffness, phi.T))
    a = red.pad_points
    sides = []
    for j, kk in SIDES:
        e = (a[kk] - a[j]) / np.linalg.norm(a[kk] - a[j])
        sides.append(-e @ k[3 * j:3 * j + 3, 3 * kk:3 * kk + 3] @ e)
    mounts = []
    for i in range(3):
        mt = sum(k[3 * i:3 * i + 3, 3 * j:3 * j + 3] for j in range(3))
        e = a[i] / np.linalg.norm(a[i])
        t = np.array([-e[1], e[0], 0.0])
        mounts.append([e @ mt @ e, t @ mt @ t, mt[2, 2]])
    return {"side_axial": np.array(sides), "mount_rtz": np.array(mounts)}

def report(red: ReducedPlate) -> str:
    """The printed summary of a reduced plate."""
    ks = side_stiffness(red) / _N_PER_MM
    ms = mount_and_side_springs(red)
    lines = [f"design {red.design_hash} (refine {red.refine}): {red.info['n_tets']} tets, "
             f"{red.info['n_dof']} DOF, {red.n_modes} static modes, mass {red.mass:.3f} kg",
             "side stiffness [N/mm] (side force per side shortening, hub clamped):"]
    lines += ["  " + "  ".join(f"{x:9.1f}" for x in row) for row in ks]
    lines.append("internal stiffness K_int [N/mm] (paper's channels f_i):")
    lines += ["  " + "  ".join(f"{x:9.1f}" for x in row)
              for row in internal_stiffness(red) / _N_PER_MM]
    lines.append(f"equivalent springs [N/mm]: side axial "
                 f"{np.round(ms['side_axial'] / _N_PER_MM, 1)};"
                 f" hub-to-pad mount radial/tangential/vertical "
                 f"{np.round(ms['mount_rtz'].mean(axis=0) / _N_PER_MM, 1)}")
    for sig in SIGNALS:
        t = fig10_table(red, sig)
        ext = np.abs(t["external_relative"]).max(axis=0) * 100
        lines.append(f"{sig:9s}: cross-talk {crosstalk(red, sig) * 100:.2f} % (uncalibrated, "
                     f"side-force channels); external loads read (max over channels, % of "
                     f"size) Fx {ext[0]:.2f} Fy {ext[1]:.2f} Fz {ext[2]:.2f} Mx {ext[3]:.2f} "
                     f"My {ext[4]:.2f} Mz {ext[5]:.2f}")
    if len(red.eigenfrequencies_hz):
        lines.append("lowest fixed-interface modes [Hz]: "
                     + ", ".join(f"{f:.0f}" for f in red.eigenfrequencies_hz))
    return "\n".join(lines)


