"""Sensitivity studies with SALib: Sobol indices (``kind = "sobol"``) and Morris screening
(``kind = "morris"``) of the study metrics over parameter ranges::

    name = "loop-sobol"
    kind = "sobol"
    runner = "loop-model"
    [fixed]
    sample_period_s = 0.02
    [sobol]
    samples = 256            # N, a power of 2: N (D + 2) points for D parameters
    seed = 1
    [parameters]             # uniform ranges
    k_i_n_per_mm = [10.0, 30.0]
    k_side_n_per_mm = [1.0, 4.0]

The points are SALib's seeded sample (Sobol: Saltelli's scheme on a scrambled Sobol'
sequence, first- and total-order indices; Morris: ``trajectories`` one-at-a-time paths on a
``levels`` grid), known before anything runs. They run like a grid's, with the same resume
by hash and failure recording (another SciPy may draw other points from the same seed: then
they are new points to run, not wrong ones). The indices come with SALib's bootstrap
confidence intervals at ``confidence``. A failed point (or a non-finite metric) removes its
whole Saltelli block or Morris trajectory from that metric's analysis, and the table says
how many were used.
"""

from __future__ import annotations

import math

import numpy as np

from models import schema

from .runners import StudyError

_seed = schema.integer("seed", lo=0, hi=2 ** 32 - 1, default=0)
_conf = schema.number("confidence", lo=0.5, hi=0.999, default=0.95)
_resamples = schema.integer("resamples", lo=10, hi=100000, default=1000)


def _metrics(name, value):
    if not (isinstance(value, list) and value and all(isinstance(v, str) and v
                                                      for v in value)):
        raise StudyError(f"{name} = {value!r} must be a non-empty list of metric names")
    return list(value)


_metric_field = schema.custom("metrics", _metrics, default=None)
FIELDS = {
    "sobol": (schema.integer("samples", lo=2, hi=2 ** 20), _seed, _conf, _resamples,
              _metric_field),
    "morris": (schema.integer("trajectories", lo=2, hi=100000),
               schema.integer("levels", lo=2, hi=100, default=4), _seed, _conf, _resamples,
               _metric_field),
}
#: the indices of each method, as SALib names them, and their confidence intervals
INDICES = {"sobol": (("S1", "S1_conf"), ("ST", "ST_conf")),
           "morris": (("mu_star", "mu_star_conf"), ("sigma", None), ("mu", None))}


def parse_spec(kind: str, table, params, fixed: dict, field_of, check, where: str,
               error) -> dict:
    """The ``[sobol]``/``[morris]`` table and the ``[parameters]`` ranges checked: schema
    fields, a power-of-2 Sobol sample, even Morris levels, ranges [lo, hi] increasing, real
    parameters the runner accepts (``field_of(name)``: its schema field or None) and not
    fixed."""
    spec = schema.parse_table(table, FIELDS[kind], where, kind, error)
    if kind == "sobol" and spec["samples"] & (spec["samples"] - 1):
        raise error(f"{where}: [sobol] samples = {spec['samples']} must be a power of 2 "
                    f"(the Sobol' sequence's balance), e.g. "
                    f"{2 ** int(math.log2(spec['samples']))}")
    if kind == "morris" and spec["levels"] % 2:
        raise error(f"{where}: [morris] levels = {spec['levels']} must be even")
    if not isinstance(params, dict) or len(params) < 2:
        raise error(f"{where}: [parameters] must be a table of at least two parameters, "
                    f"each [lo, hi]; got {params!r}")
    bounds = {}
    for name, rng in params.items():
        bounds[name] = _range(name, rng, fixed, field_of, where, error)
        for value in bounds[name]:
            check({name: value}, "[parameters]")
    spec["parameters"] = bounds
    return spec


def _range(name, rng, fixed, field_of, where, error) -> list[float]:
    ok = (isinstance(rng, list) and len(rng) == 2
          and all(isinstance(v, int | float) and not isinstance(v, bool) for v in rng))
    if not ok or not rng[0] < rng[1]:
        raise error(f"{where}: [parameters] {name} = {rng!r} must be [lo, hi] with lo < hi")
    if name in fixed:
        raise error(f"{where}: [parameters] {name} is also in [fixed]; a parameter varies, "
                    f"so give it only in [parameters]")
    fld = field_of(name)
    if fld is not None and fld.kind != "number":
        raise error(f"{where}: [parameters] {name} is not a real parameter (kind "
                    f"{fld.kind!r}); only real ones are sampled (fix it in [fixed], or vary "
                    f"it in a grid)")
    return [float(rng[0]), float(rng[1])]


def problem(spec: dict) -> dict:
    names = list(spec["parameters"])
    return {"num_vars": len(names), "names": names,
            "bounds": [spec["parameters"][n] for n in names]}


def sample(kind: str, spec: dict) -> np.ndarray:
    """SALib's seeded sample (rows: points)."""
    if kind == "sobol":
        from SALib.sample import sobol

        return sobol.sample(problem(spec), spec["samples"], calc_second_order=False,
                            seed=spec["seed"])
    from SALib.sample import morris

    return morris.sample(problem(spec), spec["trajectories"], num_levels=spec["levels"],
                         seed=spec["seed"])


def sample_points(kind: str, spec: dict, fixed: dict) -> list[dict]:
    names = list(spec["parameters"])
    return [dict(fixed, **{n: float(v) for n, v in zip(names, row, strict=True)})
            for row in sample(kind, spec)]


def block_size(kind: str, spec: dict) -> int:
    """Points per Saltelli block (D + 2, no second order) or Morris trajectory (D + 1)."""
    d = len(spec["parameters"])
    return d + 2 if kind == "sobol" else d + 1


def metric_names(spec: dict, recs: list) -> list[str]:
    """The metrics analysed: the spec's, or every numeric metric of the finished points."""
    if spec.get("metrics"):
        return list(spec["metrics"])
    names = dict.fromkeys(k for r in recs if r and r["status"] == "ok"
                          for k, v in r["metrics"].items()
                          if isinstance(v, int | float) and not isinstance(v, bool))
    return list(names)


def analyze(kind: str, spec: dict, points: list[dict], recs: list) -> tuple[list, list]:
    """(rows, notes): the indices as tidy rows (metric, parameter, index, value, conf, used,
    planned) and a note per metric that could not be analysed. ``recs`` in the points' order,
    None where a point has no record."""
    rows, notes = [], []
    size = block_size(kind, spec)
    planned = len(points) // size
    known = {k for r in recs if r and r["status"] == "ok" for k in r["metrics"]}
    for metric in metric_names(spec, recs):
        if known and metric not in known:
            notes.append(f"{metric}: not a metric of this runner; its metrics are "
                         f"{sorted(known)}")
            continue
        y = np.array([_value(r, metric) for r in recs], dtype=float)
        keep = np.isfinite(y.reshape(planned, size)).all(axis=1)
        if keep.sum() < 2:
            notes.append(f"{metric}: {int(keep.sum())} of {planned} complete "
                         f"{'blocks' if kind == 'sobol' else 'trajectories'}; not analysed")
            continue
        mask = np.repeat(keep, size)
        if np.ptp(y[mask]) == 0:
            notes.append(f"{metric}: the same value {y[mask][0]:g} at every point; "
                         f"no sensitivity")
            continue
        res = _salib(kind, spec, points, mask, y[mask])
        for i, name in enumerate(spec["parameters"]):
            for idx, conf in INDICES[kind]:
                rows.append({"metric": metric, "parameter": name, "index": idx,
                             "value": float(res[idx][i]),
                             "conf": float(res[conf][i]) if conf else math.nan,
                             "used": int(keep.sum()), "planned": planned})
    return rows, notes


def _value(rec, metric) -> float:
    if rec is None or rec["status"] != "ok":
        return math.nan
    v = rec["metrics"].get(metric)
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) else math.nan


def _salib(kind, spec, points, mask, y):
    names = list(spec["parameters"])
    if kind == "sobol":
        from SALib.analyze import sobol

        return sobol.analyze(problem(spec), y, calc_second_order=False,
                             num_resamples=spec["resamples"], conf_level=spec["confidence"],
                             seed=spec["seed"])
    from SALib.analyze import morris

    x = np.array([[p[n] for n in names] for p, m in zip(points, mask, strict=True) if m])
    return morris.analyze(problem(spec), x, y, num_resamples=spec["resamples"],
                          conf_level=spec["confidence"], num_levels=spec["levels"],
                          seed=spec["seed"])
