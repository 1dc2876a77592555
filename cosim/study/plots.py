"""Stability map of a study: the class of every point over two grid axes, with the boundary
that :mod:`cosim.analysis.stability` predicts from the plant's identified response drawn over it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from models.loop import CLASSES
from models.schema import N_PER_MM

from ..engine.atomic import save_figure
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


#: unit suffixes of parameter keys (the project's naming rule) and how to print them
_UNITS = (("_n_per_mm", "N/mm"), ("_nm_per_rad", "N m/rad"), ("_nms_per_rad", "N m s/rad"),
          ("_ns_per_mm", "N s/mm"), ("_mm", "mm"), ("_ms", "ms"), ("_deg", "deg"),
          ("_kg", "kg"), ("_hz", "Hz"), ("_n", "N"), ("_m", "m"), ("_s", "s"))
_NAMES = {"k_i": "gain $k_i$", "slit_stiffness": "slit stiffness",
          "k_side": "effective side stiffness $k_s$", "web_thickness": "web thickness"}


def quantity_label(key: str) -> str:
    """Axis label of a parameter key: ``k_i_n_per_mm`` -> ``gain k_i [N/mm]``."""
    for suffix, unit in _UNITS:
        if key.endswith(suffix):
            base = key[: -len(suffix)]
            return f"{_NAMES.get(base, base.replace('_', ' '))} [{unit}]"
    return _NAMES.get(key, key.replace("_", " "))


def _edges(values: np.ndarray, log: bool) -> np.ndarray:
    """Cell edges around uneven grid values (midpoints, geometric on a log axis)."""
    v = np.log(values) if log else np.asarray(values, dtype=float)
    if len(v) == 1:
        mid = np.array([v[0] - 0.5, v[0] + 0.5]) if not log else np.array([v[0] - 0.3,
                                                                            v[0] + 0.3])
    else:
        inner = 0.5 * (v[1:] + v[:-1])
        mid = np.concatenate([[v[0] - (inner[0] - v[0])], inner, [v[-1] + (v[-1] - inner[-1])]])
    return np.exp(mid) if log else mid


def _log_axis(values: np.ndarray) -> bool:
    return bool(len(values) > 2 and values.min() > 0 and values.max() / values.min() >= 10)


def stability_map(study: Study, out_dir, x: str, y: str, predicted=None,
                  path: Path | None = None, title: str | None = None) -> Path:
    """Map of the class over (x, y) at the points' true values (log axes where they span a
    decade or more); ``predicted(x, y) -> class`` draws the boundaries. Written to
    ``<out_dir>/<study name>.png`` unless ``path`` is given."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch, Rectangle

    xs, ys, grid = class_grid(study, out_dir, x, y)
    logx, logy = _log_axis(xs), _log_axis(ys)
    ex, ey = _edges(xs, logx), _edges(ys, logy)
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    for j, i in zip(*np.nonzero(grid != ""), strict=True):
        ax.add_patch(Rectangle((ex[i], ey[j]), ex[i + 1] - ex[i], ey[j + 1] - ey[j],
                               facecolor=_COLOURS[grid[j, i]], edgecolor="white", lw=1.5))
    drawn = _draw_predicted(ax, predicted, xs[0], xs[-1], ys, logx)
    ax.set_xscale("log" if logx else "linear")
    ax.set_yscale("log" if logy else "linear")
    ax.set_xlim(ex[0], ex[-1])
    ax.set_ylim(ey[0], ey[-1])
    ax.set_xticks(xs, [f"{v:g}" for v in xs])
    ax.set_yticks(ys, [f"{v:g}" for v in ys])
    ax.minorticks_off()
    ax.set_xlabel(quantity_label(x))
    ax.set_ylabel(quantity_label(y))
    handles = [Patch(color=c, label=k) for k, c in _COLOURS.items() if (grid == k).any()]
    handles += [Line2D([], [], color="k", ls=ls, label=f"predicted: {lab}")
                for ls, lab in drawn]
    ax.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title(title or f"study {study.name}: response class of each point")
    fig.tight_layout()
    path = Path(path or Path(out_dir) / f"{study.name}.png")
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


#: the predicted boundaries drawn: (level, line style, label)
_PREDICTED = ((0.5, "-", "stability limit"), (1.5, "--", "oscillation onset"))


def predicted_boundary(predicted, x_lo: float, x_hi: float, ys, logx: bool, level: float):
    """Per row y, where ``predicted(x, y)`` first rises past ``level`` along x (the midpoint
    of the fine step where it does): a list of (x, y)."""
    fine = (np.geomspace if logx else np.linspace)(x_lo, x_hi, 81)
    pc = predicted_classes(fine, ys, predicted)
    pts = []
    for j in range(len(ys)):
        above = np.nonzero(pc[j] > level)[0]
        if len(above) and above[0] > 0:
            a, b = fine[above[0] - 1], fine[above[0]]
            pts.append((np.sqrt(a * b) if logx else 0.5 * (a + b), ys[j]))
    return pts


def _draw_predicted(ax, predicted, x_lo, x_hi, ys, logx) -> list[tuple[str, str]]:
    drawn = []
    if predicted is None:
        return drawn
    for level, ls, lab in _PREDICTED:
        pts = predicted_boundary(predicted, x_lo, x_hi, ys, logx, level)
        if pts:
            px, py = zip(*pts, strict=True)
            ax.plot(px, py, "k", ls=ls, lw=1.8, marker="|", ms=14)
            drawn.append((ls, lab))
    return drawn


def predicted_by_analysis(x: str, y: str):
    """``predicted(x, y)`` from :mod:`cosim.analysis.stability` when the axes are k_i and the slit
    stiffness (either order); None otherwise."""
    import functools

    from ..analysis.stability import identify, predict_class

    axes = {"k_i_n_per_mm", "slit_stiffness_n_per_mm"}
    if {x, y} != axes:
        return None
    ident = functools.lru_cache(None)(identify)

    def fun(xv, yv):
        k, slit = (xv, yv) if x == "k_i_n_per_mm" else (yv, xv)
        return predict_class(ident(float(slit)), float(k) * N_PER_MM)

    return fun


# ---------------------------------------------------------------------------------------
# adaptive studies: the sampled points and the boundary found
# ---------------------------------------------------------------------------------------

#: the adaptive boundaries drawn: name -> line style (the predicted ones are black)
_FOUND = {"stability limit": "-", "oscillation onset": "--", "overshoot onset": ":"}
_FOUND_COLOUR = "#1f4fa8"


def adaptive_map(study: Study, out_dir, predicted=None, path: Path | None = None,
                 rows: int = 12) -> Path:
    """The points an adaptive study sampled, coloured by class, over their triangulation;
    the boundaries found (blue) and, when ``predicted(x, y) -> class`` is given, the
    predicted ones (black, at ``rows`` rows). Written to ``<out_dir>/<study name>.png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import adaptive as ad

    spec, recs = study.spec, read_points(study, out_dir)
    x, y = spec["x"], spec["y"]
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    _draw_samples(ax, spec, recs)
    for name, ls in _FOUND.items():
        curve = [(r[x], r[y]) for r in ad.boundary_rows(spec, recs) if r["boundary"] == name]
        if curve:
            ax.plot(*zip(*curve, strict=True), color=_FOUND_COLOUR, ls=ls, lw=2.0,
                    label=f"found: {name}")
    ys = [ad.to_param(spec, "y", u) for u in np.linspace(0.0, 1.0, rows)]
    for ls, lab in _draw_predicted(ax, predicted, *spec["x_bounds"], ys,
                                   spec["x_scale"] == "log"):
        ax.plot([], [], "k", ls=ls, label=f"predicted: {lab}")
    ax.set_xscale(spec["x_scale"])
    ax.set_yscale(spec["y_scale"])
    ax.set_xlim(*spec["x_bounds"])
    ax.set_ylim(*spec["y_bounds"])
    ax.set_xlabel(quantity_label(x))
    ax.set_ylabel(quantity_label(y))
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title(f"study {study.name}: {len(recs)} points sampled adaptively")
    fig.tight_layout()
    path = Path(path or Path(out_dir) / f"{study.name}.png")
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def _draw_samples(ax, spec: dict, recs: list[dict]) -> None:
    from matplotlib.tri import Triangulation

    from . import adaptive as ad

    if not recs:
        return
    px = np.array([r["params"][spec["x"]] for r in recs])
    py = np.array([r["params"][spec["y"]] for r in recs])
    uv, _ = ad.unit_points(spec, recs)
    if len(recs) >= 3:  # the learner's triangulation (on the unit square)
        tri = Triangulation(uv[:, 0], uv[:, 1])
        ax.triplot(Triangulation(px, py, tri.triangles), color="0.8", lw=0.5, zorder=1)
    cls = [r["metrics"].get(spec["metric"], "failed") if r["status"] == "ok" else "failed"
           for r in recs]
    for name, colour in _COLOURS.items():
        sel = np.array([c == name for c in cls])
        if sel.any():
            ax.scatter(px[sel], py[sel], s=22, color=colour, edgecolor="k", lw=0.4, zorder=3,
                       label=f"{name} ({int(sel.sum())})")


# ---------------------------------------------------------------------------------------
# sensitivity studies: the indices as bars
# ---------------------------------------------------------------------------------------

#: per kind: (index, its label, bar colour)
_BARS = {"sobol": (("S1", "first order $S_1$", "#9ecae1"), ("ST", "total $S_T$", "#08519c")),
         "morris": (("mu_star", r"$\mu^*$", "#08519c"), ("sigma", r"$\sigma$", "#fdae6b"))}


def indices_plot(rows: list[dict], kind: str, path: Path, title: str,
                 confidence: float = 0.95) -> Path:
    """One panel per metric: per parameter the indices as bars with their confidence
    intervals (Sobol S1 and ST; Morris mu* and sigma)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    metrics = list(dict.fromkeys(r["metric"] for r in rows))
    params = list(dict.fromkeys(r["parameter"] for r in rows))
    ncols = 2 if len(metrics) > 1 else 1
    nrows = max(1, -(-len(metrics) // ncols))
    fig, axes = plt.subplots(nrows, ncols, squeeze=False, sharey=True,
                             figsize=(6.0 * ncols, 0.9 + (0.32 * len(params) + 0.6) * nrows))
    for ax, metric in zip(axes.flat, metrics, strict=False):
        _index_bars(ax, [r for r in rows if r["metric"] == metric], kind, params)
        ax.set_title(metric, fontsize=9)
    for ax in list(axes.flat)[len(metrics):]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=7, loc="lower right")
    fig.suptitle(f"{title} (bars: {confidence:.0%} confidence intervals)", fontsize=10)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 1.0 - 0.35 / fig.get_figheight()))
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return Path(path)


def _index_bars(ax, rows: list[dict], kind: str, params: list[str]) -> None:
    pos = np.arange(len(params))
    height = 0.8 / len(_BARS[kind])
    for i, (idx, label, colour) in enumerate(_BARS[kind]):
        by = {r["parameter"]: r for r in rows if r["index"] == idx}
        val = [by[p]["value"] if p in by else np.nan for p in params]
        err = [by[p]["conf"] if p in by and np.isfinite(by[p]["conf"]) else 0.0
               for p in params]
        ax.barh(pos + (i - 0.5 * (len(_BARS[kind]) - 1)) * height, val, height, xerr=err,
                color=colour, label=label, error_kw={"lw": 0.8, "capsize": 2})
    ax.set_yticks(pos, params, fontsize=7)
    ax.invert_yaxis()
    ax.axvline(0.0, color="0.3", lw=0.6)
    ax.tick_params(axis="x", labelsize=7)
    ax.grid(axis="x", alpha=0.3)


# ---------------------------------------------------------------------------------------
# a study's figures, by kind
# ---------------------------------------------------------------------------------------

def study_figures(study: Study, out_dir) -> list[Path]:
    """The figures of a finished study: a grid's stability map (two axes), an adaptive
    study's map and boundary, a sensitivity study's indices; with the boundary predicted by
    :mod:`cosim.analysis.stability` where the axes are k_i and the slit stiffness."""
    import json

    out = Path(out_dir)
    if study.kind == "adaptive":
        x, y = study.spec["x"], study.spec["y"]
        return [adaptive_map(study, out, predicted_by_analysis(x, y))]
    if study.kind in ("sobol", "morris"):
        info = json.loads((out / "indices.json").read_text())
        if not info["rows"]:
            return []
        return [indices_plot(info["rows"], study.kind, out / "indices.png",
                             f"study {study.name}: {study.kind} indices",
                             info["confidence"])]
    if len(study.grid_axes) == 2:
        x, y = study.grid_axes[1], study.grid_axes[0]
        return [stability_map(study, out, x, y, predicted_by_analysis(x, y))]
    return []
