"""One reading of the prototype: the paper set run in-process and scored by the paper's criteria.

A reading is a set of overrides of the parameter files, in their units and keys
(``{"prototype": {"geometry": {"proximal_length_mm": 80.0}}, "plant": {...}}``), applied on
top of ``models/params/prototype.toml`` and ``plant.toml``. :func:`run_paper_set` runs the main
job's paper set (fig13a, fig13b, fig13c, fig12 at 15/10/5 N/mm, payload) in-process on it
(:func:`cosim.engine.inprocess.run_inprocess`: the Python plant and the Python reference of the
law, which the FMU path equals to round-off, tests/test_cosim.py) and
:func:`cosim.analysis.criteria.score` scores it.

The study runner ``cosim.study.reading:run_reading_point`` takes a point of the flat keys of
:data:`KNOBS` (the choices the reading issue searches) and returns the criteria's values and
margins as metrics.
"""

from __future__ import annotations

import copy
import dataclasses
import math
from pathlib import Path

import numpy as np

from cosim.analysis import criteria
from models import schema
from models.parameters import DEFAULT_PARAMS, params_from_dict
from models.plant.params import DEFAULT_PLANT_PARAMS, plant_params_from_dict

#: a study point's key -> (file, section, key) of the override; the stop is the plant's
KNOBS = {
    "proximal_length_mm": ("prototype", "geometry", "proximal_length_mm"),
    "distal_length_mm": ("prototype", "geometry", "distal_length_mm"),
    "plate_circumradius_mm": ("prototype", "geometry", "plate_circumradius_mm"),
    "base_inradius_mm": ("prototype", "geometry", "base_inradius_mm"),
    "nominal_height_mm": ("prototype", "geometry", "nominal_height_mm"),
    "motor_half_spacing_mm": ("prototype", "geometry", "motor_half_spacing_mm"),
    "kp_nm_per_rad": ("prototype", "servo", "kp_nm_per_rad"),
    "kd_nms_per_rad": ("prototype", "servo", "kd_nms_per_rad"),
    "ki_nm_per_rad_s": ("prototype", "servo", "ki_nm_per_rad_s"),
    "setpoint_ramp": ("prototype", "servo", "setpoint_ramp"),
    "law": ("prototype", "controller", "law"),
    "formulation": ("plant", "friction", "formulation"),
    "swing_gearheads_unpowered": ("plant", "friction", "swing_gearheads_unpowered"),
    "forward_efficiency": ("plant", "friction", "forward_efficiency"),
    "backward_efficiency": ("plant", "friction", "backward_efficiency"),
    "static_friction_ratio": ("plant", "friction", "static_friction_ratio"),
    "coulomb_friction_nm": ("plant", "friction", "coulomb_friction_nm"),
    "viscous_friction_nms_per_rad": ("plant", "friction", "viscous_friction_nms_per_rad"),
    "filter_time_constant_ms": ("plant", "signal", "filter_time_constant_ms"),
    "free_swing_stop_past_singular_deg": ("plant", "stops",
                                          "free_swing_stop_past_singular_deg"),
}

_FILES = {"prototype": DEFAULT_PARAMS, "plant": DEFAULT_PLANT_PARAMS}
#: named readings: override files ``[prototype.<section>]`` / ``[plant.<section>]``
READINGS = DEFAULT_PARAMS.parent / "readings"


def reading_overrides(name: str) -> dict:
    """The overrides of a named reading (``models/params/readings/<name>.toml``, or a path);
    ``"default"``: none (the parameter files as they are)."""
    if name == "default":
        return {}
    path = READINGS / f"{name}.toml"
    if not path.is_file():
        path = Path(name)
    if not path.is_file():
        known = sorted(p.stem for p in READINGS.glob("*.toml"))
        raise FileNotFoundError(f"reading {name!r} is neither default, one of {known} nor a "
                                f"file")
    data = schema.read_toml(path, what="reading file")
    data.pop("description", None)
    return data


def overrides_from_point(point: dict) -> dict:
    """The nested overrides of a flat study point (keys of :data:`KNOBS`)."""
    unknown = sorted(set(point) - set(KNOBS) - {"noise_seed"})
    if unknown:
        raise ValueError(f"unknown reading key(s) {unknown}; allowed {sorted(KNOBS)}")
    out: dict = {"prototype": {}, "plant": {}}
    for k, v in point.items():
        if k == "noise_seed":
            out["plant"].setdefault("signal", {})["noise_seed"] = int(v)
            continue
        f, sec, key = KNOBS[k]
        out[f].setdefault(sec, {})[key] = v
    return out


def load_reading(overrides: dict | None = None):
    """(Params, PlantParams) of the files with ``overrides`` applied (file units)."""
    overrides = overrides or {}
    unknown = sorted(set(overrides) - set(_FILES))
    if unknown:
        raise ValueError(f"unknown parameter file(s) {unknown}; allowed {sorted(_FILES)}")
    data = {}
    for f, path in _FILES.items():
        d = copy.deepcopy(schema.read_toml(path, what=f"{f} parameter file"))
        for sec, table in overrides.get(f, {}).items():
            d.setdefault(sec, {}).update(table)
        data[f] = d
    where = "reading " + repr(overrides)
    return (params_from_dict(data["prototype"], where),
            plant_params_from_dict(data["plant"], where))


def run_paper_set(overrides: dict | None = None) -> tuple[list, dict]:
    """(criteria, series by run name) of the paper set on the reading."""
    from cosim.engine.inprocess import run_inprocess
    from cosim.engine.scenario import load_scenario

    p, pp = load_reading(overrides)
    runs, scs = {}, {}
    for name in ("fig13a", "fig13b", "fig13c", "fig12", "payload"):
        for sc in load_scenario(name).variants():
            sc = dataclasses.replace(sc, law=p.controller.law)  # the reading's, not the file's
            scs[sc.name] = sc
            runs[sc.name] = run_inprocess(sc, params=p, plant_params=pp)
    from models.plant import internal_stiffness

    a, c = scs["fig13a"], scs["fig13c"]
    pred = criteria.predicted_residual(c.law, internal_stiffness(p, pp),
                                       c.k_i_n_per_mm * schema.N_PER_MM,
                                       criteria.standing_force(runs["fig13b"]))
    crit = criteria.score(runs, pp.signal.noise_std, p.actuators.peak_torque,
                          a.start[4], a.target[4], scs["fig12_k15"].feedback_on_s, pred)
    return crit, runs


def run_reading_point(params: dict) -> tuple[dict, dict]:
    """Study runner: the paper set at one reading (flat keys of :data:`KNOBS`); metrics: each
    criterion's value and margin, ``passed`` (how many hold), ``all_pass`` and the least
    margin relative to its bound's scale (``worst_margin``)."""
    try:
        crit, runs = run_paper_set(overrides_from_point(params))
    except Exception as exc:  # a reading whose plant fails is a failed point, recorded
        raise RuntimeError(f"reading {params}: {exc}") from exc
    m: dict = {}
    for c in crit:
        m[f"{c.name}"] = c.value
        m[f"{c.name}_margin"] = c.margin
    m["passed"] = sum(c.passed for c in crit)
    m["criteria"] = len(crit)
    m["all_pass"] = float(criteria.all_pass(crit))
    # the 6 s runs on one time grid (the report plots a point's series against "time")
    series = {"time": runs["fig13b"]["time"]}
    for name in ("fig13a", "fig13b", "fig13c", "payload"):
        series[f"{name}_f_n"] = np.linalg.norm(criteria.internal_forces(runs[name]), axis=1)
    series["fig13a_eta_deg"] = np.degrees(runs["fig13a"]["plant.eta"])
    # JSON has no infinity: an unbounded value (fig12_bounded) is stored as +-1e9, its sign kept
    return {k: (v if not isinstance(v, float) or math.isfinite(v) else math.copysign(1e9, v))
            for k, v in m.items()}, series


def failed_criteria(metrics: dict) -> list[str]:
    """The criteria of a stored point that do not hold. (Points stored before the sign of an
    infinite margin was kept have +1e9 there with the value 1e9: failed too.)"""
    out = []
    for k, v in metrics.items():
        if k.endswith("_margin"):
            name = k[: -len("_margin")]
            if v <= 0 or (v >= 1e9 and metrics.get(name, 0) >= 1e9):
                out.append(name)
    return out


#: the searches of the reading, in their order (cosim/studies/)
SEARCHES = ("reading_search", "reading_search_fig12", "reading_geometry",
            "reading_friction", "reading_neighbourhood", "reading_plate", "reading_servo_pi",
            "reading_servo_pi_frictionless", "reading_base", "reading_base_choices",
            "reading_base_neighbourhood", "reading_base_friction", "reading_base_pi",
            "reading_base_seeds", "reading_servo_ramp", "reading_servo_ramp_soft",
            "reading_base_ramp", "reading_base_ramp_frictionless",
            "reading_servo_ramp_neighbourhood", "reading_servo_ramp_seeds")


def plot_search(results: Path, path: Path) -> Path:
    """The search's figure: every point of :data:`SEARCHES` (their stored records under
    ``results/studies/``) in the planes of the criteria that bind: (a) Fig 12, the overshoot
    at k = 15 N/mm against the least oscillation at 10 N/mm, (b) the 2.5 kg payload's torque
    ratio against fig13c's residual; the region where both criteria of a panel hold shaded,
    the points coloured by how many of all the criteria hold."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from models.reproducible import save_figure

    from .study import load_study, read_points

    pts = []
    for name in SEARCHES:
        st = load_study(name)
        pts += [r for r in read_points(st, results / "studies" / st.name)
                if r.get("status") == "ok"]
    if not pts:
        raise FileNotFoundError(f"no point of {list(SEARCHES)} under {results / 'studies'}: "
                                f"run cosim study NAME for each first")
    m = [r["metrics"] for r in pts]
    n_crit = max(x["criteria"] for x in m)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.6), layout="constrained")
    panels = (("fig12_k15_non_oscillatory", "fig12_k10_oscillatory",
               (0, criteria.OVERSHOOT), (criteria.OVERSHOOT, np.inf),
               "Fig 12, k = 15 N/mm: largest overshoot [-]",
               "Fig 12, k = 10 N/mm: least oscillation [-]"),
              ("fig13c_residual", "payload_torque", (0, criteria.RESIDUAL),
               (criteria.TORQUE_LO, criteria.TORQUE_HI),
               "Fig 13(c) rms |f_i| 3-6 s / Fig 13(b)'s [-]",
               "2.5 kg: max |torque| last 1 s / 1.3 N m [-]"))
    for ax, (kx, ky, bx, by, lx, ly) in zip(axes, panels, strict=True):
        x = np.clip([v[kx] for v in m], 0, 2.0)
        y = np.clip([v[ky] for v in m], 0, 2.0)
        ax.axvspan(*bx, color="0.9", zorder=0)
        ax.axhspan(by[0], min(by[1], 2.0), color="0.9", zorder=0)
        ax.fill_between([bx[0], bx[1]], by[0], min(by[1], 2.0), color="tab:green",
                        alpha=0.25, zorder=0, label="both hold")
        sc = ax.scatter(x, y, c=[v["passed"] for v in m], cmap="viridis", vmin=n_crit - 6,
                        vmax=n_crit, s=18, edgecolors="k", linewidths=0.3)
        ax.set_xlabel(lx)
        ax.set_ylabel(ly)
        ax.set_xlim(0, 1.4 if kx.startswith("fig12") else 0.45)
        ax.set_ylim(0, 1.4 if ky.startswith("fig12") else 0.7)
        ax.legend(loc="upper right", fontsize=8)
    fig.colorbar(sc, ax=axes, label=f"criteria that hold (of {n_crit})")
    fig.suptitle(f"The reading search: {len(m)} paper sets, each point one reading "
                 f"(overshoots over the initial deviation; shaded: where a criterion holds)",
                 fontsize=10)
    path.parent.mkdir(parents=True, exist_ok=True)
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


def plot_neighbourhood(results: Path, path: Path, name: str = "reading_neighbourhood") -> Path:
    """The neighbourhood study's figure: per filter time constant a kp x kd map of how many
    criteria hold, each cell naming the ones that fail."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from models.reproducible import save_figure

    from .study import load_study, read_points

    st = load_study(name)
    recs = read_points(st, results / "studies" / st.name)
    if not recs:
        raise FileNotFoundError(f"no point of {name} under {results / 'studies'}: run "
                                f"cosim study {name} first")
    axes_vals = {k: sorted({p[k] for p in st.points}) for k in st.grid_axes}
    fk, pk, dk = "filter_time_constant_ms", "kp_nm_per_rad", "kd_nms_per_rad"
    fig, axes = plt.subplots(1, len(axes_vals[fk]), figsize=(4.2 * len(axes_vals[fk]), 4.0),
                             layout="constrained", squeeze=False)
    n_crit = 0
    for ax, fv in zip(axes[0], axes_vals[fk], strict=True):
        grid = np.full((len(axes_vals[dk]), len(axes_vals[pk])), np.nan)
        for r in recs:
            p = r["params"]
            if p[fk] != fv:
                continue
            i, j = axes_vals[dk].index(p[dk]), axes_vals[pk].index(p[pk])
            if r.get("status") != "ok":
                ax.text(j, i, "failed", ha="center", va="center", fontsize=7)
                continue
            m = r["metrics"]
            n_crit = max(n_crit, m["criteria"])
            grid[i, j] = m["passed"]
            fails = [k.replace("fig12_", "12 ").replace("fig13", "13").replace("_", " ")
                     for k in failed_criteria(m)]
            pay = m["payload_torque"]
            ax.text(j, i, "\n".join([f"{int(m['passed'])} hold", *fails,
                                     f"payload {pay:.3f}"]), ha="center", va="center",
                    fontsize=6.5)
        im = ax.imshow(grid, origin="lower", cmap="RdYlGn", vmin=n_crit - 4 if n_crit else 9,
                       vmax=n_crit or 13, aspect="auto")
        ax.set_xticks(range(len(axes_vals[pk])), [f"{v:g}" for v in axes_vals[pk]])
        ax.set_yticks(range(len(axes_vals[dk])), [f"{v:g}" for v in axes_vals[dk]])
        ax.set_xlabel("servo kp [N m/rad]")
        ax.set_ylabel("servo kd [N m s/rad]")
        ax.set_title(f"amplifier filter {fv:g} ms", fontsize=10)
    fig.colorbar(im, ax=axes[0].tolist(), label=f"criteria that hold (of {n_crit})")
    fig.suptitle(f"{name}: {st.description}", fontsize=9)
    path.parent.mkdir(parents=True, exist_ok=True)
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path
