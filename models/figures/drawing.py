"""3-D drawing of the mechanism (matplotlib): legs, swing frames, plate, base."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..geometry import frames, input_points
from ..kinematics import elbows, inverse_kinematics
from ..parameters import Params
from ..reproducible import save_figure

_LEG_COLOURS = ("C0", "C1", "C2")


def _swing_frame(p: Params, leg: int, phi: float, margin: float = 0.015,
                 height: float = 0.03) -> np.ndarray:
    """Corners (5, 3) of the swing bracket: a rectangle in the linkage plane on the axis."""
    fr = frames(p.geometry)
    e, m = fr.edge_dir[leg], fr.edge_mid[leg]
    n = np.cos(phi) * np.array([0.0, 0.0, 1.0]) + np.sin(phi) * fr.edge_out[leg]
    u = p.geometry.motor_half_spacing + margin
    pts = [m - u * e, m + u * e, m + u * e + height * n, m - u * e + height * n, m - u * e]
    return np.array(pts)


#: the plate's sides in the order of the internal forces: f_i1 on A1A2, f_i2 on A1A3,
#: f_i3 on A2A3 (see models.statics)
SIDES = ((0, 1), (0, 2), (1, 2))


@dataclass
class Drawn:
    """The artists of one drawing, for callers that restyle them (the animation)."""

    sides: list  # (3,) Line3D of the plate's sides, in the order of SIDES
    distal: list  # (3, 2) Line3D, elbow -> input point
    proximal: list  # (3, 2) Line3D, motor -> elbow


def draw(ax, p: Params, pose, title: str, shade_leg_plane: int | None = None) -> Drawn:
    """Draw the manipulator at ``pose`` on a 3-D axis (mm), joints from the inverse
    kinematics."""
    q = inverse_kinematics(p, pose, check_limits=False)
    return draw_state(ax, p, q, pose, title, shade_leg_plane)


def draw_state(ax, p: Params, q, pose, title: str = "",
               shade_leg_plane: int | None = None) -> Drawn:
    """Draw the manipulator on a 3-D axis (mm) for given joints ``q`` (9,) and ``pose`` (6,).

    The elbows come from the joints (:func:`models.kinematics.elbows`), the legs' tips are
    the plate's corners from the pose: for a recorded state the distal links show whether
    the two agree. The axis is set up (limits, labels, view) every call, so it can be cleared
    and drawn again.
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    g, fr = p.geometry, frames(p.geometry)
    q, pose = np.asarray(q, dtype=float), np.asarray(pose, dtype=float)
    a = input_points(g, pose) * 1e3
    c = elbows(p, q) * 1e3
    b = fr.base_vertices * 1e3
    ax.add_collection3d(Poly3DCollection([b], facecolor="0.85", edgecolor="0.4", alpha=0.35))
    ax.add_collection3d(Poly3DCollection([a], facecolor="C2", edgecolor="none", alpha=0.45))
    sides = [ax.plot(*a[[i, j]].T, color="k", lw=1.0)[0] for i, j in SIDES]
    distal, proximal = [], []
    for i in range(3):
        col = _LEG_COLOURS[i]
        mid, e = fr.edge_mid[i] * 1e3, fr.edge_dir[i]
        ends = np.array([b[(i + 1) % 3], b[(i + 2) % 3]])
        ax.plot(*ends.T, color="k", lw=2.5)  # the swing axis (base edge)
        ax.plot(*(_swing_frame(p, i, q[6 + i]) * 1e3).T, color=col, lw=1.2)
        distal.append([])
        proximal.append([])
        for j, s in enumerate((-1.0, 1.0)):
            motor = mid + s * g.motor_half_spacing * 1e3 * e
            proximal[i].append(ax.plot(*np.array([motor, c[i, j]]).T, color=col, lw=3.0)[0])
            distal[i].append(ax.plot(*np.array([c[i, j], a[i]]).T, color=col, lw=1.6)[0])
            ax.scatter(*motor, color="k", s=14)
        ax.scatter(*a[i], color=col, s=25, edgecolor="k", zorder=5)
        ax.text(*(a[i] + [0, 0, 12]), f"A{i + 1}", fontsize=8)
        if shade_leg_plane == i:
            n = np.cos(q[6 + i]) * np.array([0, 0, 1.0]) + np.sin(q[6 + i]) * fr.edge_out[i]
            v = 1.25 * np.linalg.norm(np.cross(a[i] - mid, e))
            patch = [mid - 140 * e, mid + 140 * e, mid + 140 * e + v * n, mid - 140 * e + v * n]
            ax.add_collection3d(Poly3DCollection([patch], facecolor=col, alpha=0.18))
    ax.scatter(*(pose[:3] * 1e3), color="k", marker="+", s=40)
    _axes(ax, g, title)
    return Drawn(sides, distal, proximal)


def _axes(ax, g, title: str) -> None:
    # the box fits the base; its height the mechanism over the poses drawn (the plate and
    # the elbows stay below 1.6 times the nominal height), at true scale; ticks sparse enough
    # not to run into each other at the corners
    fr = frames(g)
    lim = 1.05 * float(np.abs(fr.base_vertices[:, :2]).max()) * 1e3
    top = 1.6 * g.nominal_height * 1e3
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_zlim(0, top)
    ax.set_box_aspect((1, 1, top / (2 * lim)))
    ticks = np.arange(-200, 201, 200)
    ax.set_xticks(ticks)
    ax.set_yticks(ticks)
    ax.set_zticks(np.arange(0, top, 50))
    ax.tick_params(labelsize=8, pad=1)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_zlabel("z [mm]")
    ax.set_title(title, fontsize=10)
    ax.view_init(elev=24, azim=-48)


def draw_mechanism(p: Params, path: Path) -> Path:
    """Nominal pose and the Fig 2(a) singular pose side by side, written to ``path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..geometry import nominal_pose, singular_pose

    fig = plt.figure(figsize=(14, 4.6))
    eta = np.degrees(p.geometry.singular_eta)
    draw(fig.add_subplot(1, 2, 1, projection="3d"), p, nominal_pose(p.geometry),
         "nominal pose (plate horizontal)")
    draw(fig.add_subplot(1, 2, 2, projection="3d"), p, singular_pose(p.geometry),
         f"Fig 2(a) singular pose: eta = {eta:g} deg,\nleg 1's plane (shaded) = plate plane",
         shade_leg_plane=0)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    save_figure(fig, path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path
