"""Stability map of a study: the class of every point over two grid axes, with the boundary
that the linear loop model (:mod:`models.loop`) predicts drawn over it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from models.loop import CLASSES

from .study import Study, read_points

_COLOURS = {"unstable": "#d62728", "oscillatory": "#ff7f0e", "overshooting": "#f2d43d",
            "non-oscillatory": "#2ca02c", "failed": "#7f7f7f"}


def class_grid(study: Study, out_dir, x: str, y: str):
    """(xs, ys, classes[len(ys), len(xs)]) of the finished points; '' where missing."""
    recs = read_points(study, out_dir)
    xs = sorted({r["params"][x] for r in recs})
    ys = sorted({r["params"][y] for r in recs})
    grid = np.full((len(ys), len(xs)), "", dtype=object)
    for r in recs:
        cls = r["metrics"].get("stability_class", "failed") if r["status"] == "ok" else "failed"
        grid[ys.index(r["params"][y]), xs.index(r["params"][x])] = cls
    return np.array(xs), np.array(ys), grid


def predicted_classes(xs, ys, fun) -> np.ndarray:
    """fun(x, y) -> class on a fine grid, for the predicted boundary."""
    return np.array([[CLASSES.index(fun(xv, yv)) for xv in xs] for yv in ys])


def stability_map(study: Study, out_dir, x: str, y: str, predicted=None,
                  path: Path | None = None, title: str | None = None) -> Path:
    """Heat map of the class over (x, y); ``predicted(x, y) -> class`` draws the boundaries."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    xs, ys, grid = class_grid(study, out_dir, x, y)
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    for j, i in zip(*np.nonzero(grid != ""), strict=True):
        ax.scatter(i, j, s=600, marker="s", color=_COLOURS[grid[j, i]])
    drawn = []
    if predicted is not None:  # per grid row, where the predicted class changes along x
        fine = np.linspace(xs[0], xs[-1], 81)
        pc = predicted_classes(fine, ys, predicted)
        for level, ls, lab in ((0.5, "-", "stability limit"), (1.5, "--", "oscillation onset")):
            pts = []
            for j in range(len(ys)):
                above = np.nonzero(pc[j] > level)[0]
                if len(above) and above[0] > 0:
                    xb = 0.5 * (fine[above[0] - 1] + fine[above[0]])
                    pts.append((np.interp(xb, xs, np.arange(len(xs))), j))
            if pts:
                px, py = zip(*pts, strict=True)
                ax.plot(px, py, "k", ls=ls, lw=1.8, marker="|", ms=14)
                drawn.append((ls, lab))
    ax.set_xlim(-0.5, len(xs) - 0.5)
    ax.set_ylim(-0.5, len(ys) - 0.5)
    ax.set_xticks(range(len(xs)), [f"{v:g}" for v in xs])
    ax.set_yticks(range(len(ys)), [f"{v:g}" for v in ys])
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    handles = [Patch(color=c, label=k) for k, c in _COLOURS.items() if (grid == k).any()]
    if predicted is not None:
        from matplotlib.lines import Line2D

        handles += [Line2D([], [], color="k", ls=ls, label=f"predicted: {lab}")
                    for ls, lab in drawn]
    ax.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title(title or f"study {study.name}: stability class")
    fig.tight_layout()
    path = Path(path or Path(out_dir) / "stability_map.png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def predicted_by_analysis(x: str, y: str):
    """``predicted(x, y)`` from :mod:`cosim.analysis` when the axes are k_i and the slit
    stiffness (either order); None otherwise."""
    import functools

    from .analysis import identify, predict_class

    axes = {"k_internal_n_per_mm", "slit_stiffness_n_per_mm"}
    if {x, y} != axes:
        return None
    ident = functools.lru_cache(None)(identify)

    def fun(xv, yv):
        k, slit = (xv, yv) if x == "k_internal_n_per_mm" else (yv, xv)
        return predict_class(ident(float(slit)), float(k) * 1e3)

    return fun
