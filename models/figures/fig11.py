"""Fig 11 reproduced: force capability along the two singular sweeps, CSV and plot.

Sweep (a) is the paper's: plate at constant nominal height, tilted by eta about y, through
the Fig 2(a) singularity at eta* = 30 deg. Sweep (b) twists it by zeta about z through the
Fig 2(b) singularity at zeta = 90 deg. Both mechanisms, all six pure wrench directions.
As in the paper each curve is normalised by its own maximum over the sweep.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..capability import WRENCH_NAMES, WRENCH_UNITS, sweep
from ..geometry import nominal_pose
from ..parameters import Params
from ..reproducible import ALGEBRA_DIGITS, column, rounded, save_figure, write_json
from ..wrench import singularity_measures

#: name -> (pose index, first deg, last deg, description)
SWEEPS = {
    "eta": (4, -15.0, 45.0, "Fig 2(a): tilt eta about y at constant height"),
    "zeta": (5, 0.0, 100.0, "Fig 2(b): twist zeta about z at constant height"),
}


@dataclass(frozen=True)
class SweepResult:
    name: str
    degrees: np.ndarray  # (n,)
    redundant: np.ndarray  # (n, 6) [N | N m]
    nonredundant: np.ndarray  # (n, 6)
    sigma2_redundant: np.ndarray  # (n,) type-2 measure
    sigma2_nonredundant: np.ndarray

    @staticmethod
    def normalised(values: np.ndarray) -> np.ndarray:
        """Each column divided by its maximum over the sweep (the paper's presentation)."""
        return values / values.max(axis=0)

    def force_gain_percent(self) -> np.ndarray:
        """(n, 3) redundant over non-redundant translational capability, in %."""
        nr = self.nonredundant[:, :3]
        safe = np.where(nr > 0, nr, 1.0)
        return np.where(nr > 0, 100.0 * (self.redundant[:, :3] / safe - 1.0), np.inf)


def run_sweep(p: Params, name: str, step_deg: float = 0.5, progress: bool = False) -> SweepResult:
    axis, first, last, _ = SWEEPS[name]
    deg = np.arange(first, last + 0.5 * step_deg, step_deg)
    s = sweep(p, axis, np.radians(deg), progress=progress)
    s2r, s2n = np.empty(len(deg)), np.empty(len(deg))
    for k, v in enumerate(np.radians(deg)):
        pose = nominal_pose(p.geometry)
        pose[axis] = v
        m = singularity_measures(p, pose)
        s2r[k], s2n[k] = m.type2_sigma_min_redundant, m.type2_sigma_min_nonredundant
    return SweepResult(name, deg, s["redundant"], s["nonredundant"], s2r, s2n)


def write_csv(res: SweepResult, path: Path) -> None:
    units = [u.replace(" ", "") for u in WRENCH_UNITS]
    head = [f"{res.name}_deg"]
    for mech in ("nonredundant", "redundant"):
        head += [f"{mech}_{n}_{u}" for n, u in zip(WRENCH_NAMES, units, strict=True)]
    head += ["sigma2_nonredundant", "sigma2_redundant"]
    cols = ([res.nonredundant[:, k] for k in range(6)] + [res.redundant[:, k] for k in range(6)]
            + [res.sigma2_nonredundant, res.sigma2_redundant])
    text = [column(c, ALGEBRA_DIGITS) for c in cols]  # round-off does not reach the file
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(head)
        for k, d in enumerate(res.degrees):
            w.writerow([f"{d:g}"] + [c[k] for c in text])


def plot(results: list[SweepResult], path: Path, singular_deg: dict[str, float]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    styles = dict(zip(WRENCH_NAMES, ["C0-", "C1-", "C2-", "C0--", "C1--", "C2--"], strict=True))
    fig, axes = plt.subplots(len(results), 3, figsize=(15, 4.2 * len(results)), squeeze=False)
    for r, (row, res) in enumerate(zip(axes, results, strict=True)):
        sym = "\\eta" if res.name == "eta" else "\\zeta"
        la, lb, lc = (f"({chr(ord('a') + 3 * r + k)})" for k in range(3))  # one per panel
        for ax, vals, title in ((row[0], res.nonredundant, f"{la} non-redundant (6 actuators)"),
                                (row[1], res.redundant, f"{lb} redundant (9 actuators)")):
            norm = SweepResult.normalised(vals)
            for k, n in enumerate(WRENCH_NAMES):
                lw = 2.4 if n == ("t_oy" if res.name == "eta" else "t_oz") else 1.3
                ax.plot(res.degrees, norm[:, k], styles[n], lw=lw, label=f"${n[0]}_{{{n[2:]}}}$")
            ax.axvline(singular_deg[res.name], color="0.6", lw=0.8, ls=":")
            ax.set_ylim(-0.02, 1.05)
            ax.set_xlabel(f"${sym}$ [deg]")
            ax.set_ylabel("capability / its maximum")
            ax.set_title(f"{title}, sweep ${sym}$")
            ax.grid(alpha=0.3)
        row[0].legend(ncol=2, fontsize=8, loc="lower left")
        gain = res.force_gain_percent()
        for k, n in enumerate(WRENCH_NAMES[:3]):
            row[2].plot(res.degrees, gain[:, k], styles[n], label=f"${n[0]}_{{{n[2:]}}}$")
        row[2].axvline(singular_deg[res.name], color="0.6", lw=0.8, ls=":")
        row[2].set_yscale("symlog", linthresh=100)
        row[2].set_xlabel(f"${sym}$ [deg]")
        row[2].set_ylabel("redundant / non-redundant - 1 [%]")
        row[2].set_title(f"{lc} gain of translational force by redundancy")
        row[2].grid(alpha=0.3, which="both")
        row[2].legend(fontsize=8)
    fig.suptitle("Fig 11 reproduced: pure force/moment capability, |tau| <= 1.3 N m on every "
                 "actuator, constant height", fontsize=11)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)


def summary(res: SweepResult, window: tuple[float, float]) -> dict[str, float]:
    """The Fig 11 numbers the tests and the README quote, for the critical moment channel."""
    k = 4 if res.name == "eta" else 5
    sel = (res.degrees >= window[0]) & (res.degrees <= window[1])
    nr = SweepResult.normalised(res.nonredundant)[:, k]
    r = res.redundant[:, k] / res.redundant[:, k].max()
    gain = res.force_gain_percent()
    return {
        "nonredundant_min_normalised_moment": float(nr[sel].min()),
        "redundant_min_normalised_moment": float(r[sel].min()),
        "force_gain_min_percent": float(gain.min()),
        "force_gain_median_percent": float(np.median(gain)),
        "force_gain_at_nominal_percent": [float(x) for x in gain[np.argmin(abs(res.degrees))]],
    }


def make_fig11(p: Params, out_dir: Path, step_deg: float = 0.5,
               progress: bool = True) -> dict[str, dict]:
    """Run both sweeps, write fig11_<sweep>.csv, fig11.png and summary.json into ``out_dir``;
    returns the summary as written (at :data:`~models.reproducible.ALGEBRA_DIGITS`)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    singular = {"eta": float(np.degrees(p.geometry.singular_eta)), "zeta": 90.0}
    results = [run_sweep(p, name, step_deg, progress) for name in SWEEPS]
    for res in results:
        write_csv(res, out_dir / f"fig11_{res.name}.csv")
    plot(results, out_dir / "fig11.png", singular)
    numbers = rounded({res.name: summary(res, (singular[res.name] - 5, singular[res.name] + 5))
                       for res in results})
    write_json(out_dir / "summary.json", numbers)
    return numbers
