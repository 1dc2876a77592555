"""Figures of runs: one run, and the paper's Fig 12 and Fig 13 side by side."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from models.signals import INTERNAL

from .atomic import save_figure
from .scenario import Scenario, quintic


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


#: one colour and line style per internal-force channel: f_i1 and f_i2 coincide by symmetry
#: in some runs, so the styles must tell them apart where the colours overlap
_STYLES = {"f_i1": ("C0", "-", 2.2), "f_i2": ("C1", "--", 1.4), "f_i3": ("C2", ":", 1.6)}


def _forces(ax, res, title, legend: bool = True):
    for n in INTERNAL:
        colour, ls, lw = _STYLES[n]
        ax.plot(res["time"], res[f"plant.{n}"], color=colour, ls=ls, lw=lw,
                label=f"${n[0]}_{{{n[2:]}}}$")
    ax.set_ylabel("internal force [N]")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    if legend:
        ax.legend(fontsize=8, loc="best")


def _legend_on_top(fig, ax, y: float) -> None:
    """One legend for panels that share their lines' styles, in a row under the title at
    height ``y`` (figure fraction): outside every axes, it covers no curve."""
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="center", bbox_to_anchor=(0.5, y), ncol=len(labels),
               fontsize=9, frameon=False)


def _span(runs, pad: float = 0.1) -> tuple[float, float]:
    """y limits holding every internal-force channel of ``runs``, with ``pad`` of the range."""
    v = np.concatenate([r[f"plant.{n}"] for r in runs for n in INTERNAL])
    lo, hi = float(v.min()), float(v.max())
    d = pad * max(hi - lo, 1e-3)
    return lo - d, hi + d


def _eta(ax, sc: Scenario, res):
    traj = quintic(sc.start, sc.target, sc.move_time_s)
    t = res["time"]
    ax.plot(t, np.degrees(res["plant.eta"]), "k", lw=1.4, label=r"$\eta$")
    ax.plot(t, [math.degrees(traj(x)[4]) for x in t], "k--", lw=1.0, label=r"target $\eta$")
    ax.set_ylabel(r"tilt $\eta$ [deg]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")


def _height(ax, sc: Scenario, res):
    traj = quintic(sc.start, sc.target, sc.move_time_s)
    t = res["time"]
    z_t = np.array([traj(x)[2] for x in t])
    ax.plot(t, 1e3 * (res["plant.z"] - z_t), "C3", lw=1.0, label=r"$z - z_t$")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(r"height error $z - z_t$ [mm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")


def plot_run(sc: Scenario, res, path: Path) -> Path:
    """One run: internal forces, tilt eta against its target, height error (the run's PNG)."""
    plt = _plt()
    fig, (a, b, c) = plt.subplots(3, 1, figsize=(7, 7.5), sharex=True,
                                  gridspec_kw={"height_ratios": [1.4, 1, 0.8]})
    _forces(a, res, f"{sc.name}: {sc.description}")
    _eta(b, sc, res)
    _height(c, sc, res)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def plot_fig13(runs: list[tuple[Scenario, np.ndarray]], path: Path) -> Path:
    """Fig 13 (a), (b), (c): internal forces, tilt and height error, one column each.

    (a)'s internal forces reach tens of newtons where (b)'s and (c)'s stay within a few: (a)
    has its own force scale, (b) and (c) share a zoomed one, so that they compare with each
    other; the panel titles say so.
    """
    plt = _plt()
    fig, axes = plt.subplots(3, len(runs), figsize=(5 * len(runs), 8.8), sharex=True,
                             squeeze=False, gridspec_kw={"height_ratios": [1.4, 1, 0.8]})
    shared = _span([r for _, r in runs[1:]]) if len(runs) > 1 else None
    for col, (sc, res) in enumerate(runs):
        scale = "its own force scale" if col == 0 else "force scale zoomed, the same in (b) and (c)"
        _forces(axes[0, col], res, f"({'abc'[col]}) {sc.description}\n({scale})",
                legend=False)
        axes[0, col].set_ylim(*(_span([res]) if col == 0 or shared is None else shared))
        _eta(axes[1, col], sc, res)
        _height(axes[2, col], sc, res)
    fig.suptitle("Fig 13 reproduced: from the Fig 2(a) singular pose to the neutral pose, "
                 "payload 1 kg", fontsize=11, y=0.99)
    fig.tight_layout(rect=(0, 0, 1, 0.965))
    _legend_on_top(fig, axes[0, 0], 0.952)
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def plot_fig12(runs: list[tuple[Scenario, np.ndarray]], path: Path) -> Path:
    """Fig 12 (a), (b), (c): internal forces after the disturbance for each k."""
    plt = _plt()
    fig, axes = plt.subplots(1, len(runs), figsize=(5 * len(runs), 3.9), squeeze=False)
    for col, (sc, res) in enumerate(runs):
        _forces(axes[0, col], res, f"({'abc'[col]}) k_i = {sc.k_i_n_per_mm:g} N/mm",
                legend=False)
        axes[0, col].axvline(sc.feedback_on_s, color="0.5", ls=":", lw=0.8,
                             label="feedback on")
        axes[0, col].set_xlabel("time [s]")
    fig.suptitle("Fig 12 reproduced: internal force response to the feedback switched on",
                 fontsize=11, y=0.985)
    fig.tight_layout(rect=(0, 0, 1, 0.92))
    _legend_on_top(fig, axes[0, 0], 0.885)
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path
