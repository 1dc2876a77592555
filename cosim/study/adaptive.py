"""Adaptive boundary studies: the response class over two parameters, sampled where it
changes (``kind = "adaptive"``)::

    name = "loop-boundary"
    kind = "adaptive"
    runner = "loop-model"
    [fixed]
    sample_period_s = 0.02
    [adaptive]
    x = "k_i_n_per_mm"
    x_bounds = [2.5, 30.0]
    y = "k_side_n_per_mm"
    y_bounds = [1.0, 8.0]
    max_points = 133          # the budget
    resolution = 0.06         # how closely a boundary is located, a fraction of each axis

The `adaptive` package's :class:`~adaptive.Learner2D` chooses the points, on the unit
square of the two axes (``x_scale``/``y_scale = "log"`` maps log-uniformly). Its loss is
:func:`class_change_loss`: a triangle of the sampled points that a boundary crosses (its
corners' classes on both sides of it) is refined until it is narrower than ``resolution``
across the boundary; any other triangle only while it is large (``explore`` weighs it). It
stops when no triangle needs refining or at ``max_points``. The learner's ask/tell loop
drives the Dask futures as adaptive's own runners do, one point per worker in flight, and
each result goes through the study's point store, so a rerun resumes from the stored
points. ``boundaries`` chooses which class changes matter (default the stability limit and
the oscillation onset).

The class of a point is its metric ``metric`` (default ``stability_class``) as an index of
``models.loop.CLASSES`` (0 unstable ... 3 non-oscillatory); a failed point, or one with no
class, counts as -1, so the learner refines around it too. The boundary between class i and
i + 1 is the level i + 0.5 of the linear interpolant on the triangulation; per row (y) it is
where the class first rises past that level along x (:func:`crossings`).
"""

from __future__ import annotations

import math

import numpy as np

from models import schema
from models.loop import CLASSES

#: the boundaries reported: (level, name); between CLASSES[i] and CLASSES[i + 1]
LEVELS = ((0.5, "stability limit"), (1.5, "oscillation onset"), (2.5, "overshoot onset"))
NO_CLASS = -1.0

_n = schema.number
FIELDS = (
    schema.text("x"), schema.numbers("x_bounds", 2),
    schema.choice("x_scale", ("linear", "log"), default="linear"),
    schema.text("y"), schema.numbers("y_bounds", 2),
    schema.choice("y_scale", ("linear", "log"), default="linear"),
    schema.integer("max_points", lo=8, hi=100000),
    _n("resolution", lo=0.0, hi=0.5, lo_open=True, default=0.05),
    _n("explore", lo=0.0, hi=1.0, default=0.05),
    schema.text("metric", default="stability_class"),
    schema.custom("boundaries", lambda name, v: _boundaries(name, v),
                  default=["stability limit", "oscillation onset"]),
)


def _boundaries(name: str, value) -> list[str]:
    from .runners import StudyError

    known = [b for _, b in LEVELS]
    if not (isinstance(value, list) and value and all(v in known for v in value)):
        raise StudyError(f"{name} = {value!r} must be a non-empty list of {known}")
    return [b for b in known if b in value]


def levels(spec: dict) -> list[float]:
    """The class levels of the spec's boundaries."""
    return [lv for lv, b in LEVELS if b in spec["boundaries"]]


def parse_spec(table, fixed: dict, check, where: str, error) -> dict:
    """The ``[adaptive]`` table checked: fields and ranges (schema), two different axes not
    in ``[fixed]``, increasing bounds (positive on a log scale), each bound a value the
    runner accepts (``check(params, label)``)."""
    spec = schema.parse_table(table, FIELDS, where, "adaptive", error)
    if spec["x"] == spec["y"]:
        raise error(f"{where}: [adaptive] x and y are both {spec['x']!r}; give two parameters")
    for ax in ("x", "y"):
        name, (lo, hi) = spec[ax], spec[f"{ax}_bounds"]
        if name in fixed:
            raise error(f"{where}: [adaptive] {ax} = {name!r} is also in [fixed]; an axis "
                        f"varies, so give it only in [adaptive]")
        if not lo < hi:
            raise error(f"{where}: [adaptive] {ax}_bounds = [{lo:g}, {hi:g}] must increase")
        if spec[f"{ax}_scale"] == "log" and lo <= 0:
            raise error(f"{where}: [adaptive] {ax}_bounds = [{lo:g}, {hi:g}] must be positive "
                        f"on a log scale")
        for value in (lo, hi):
            check({name: value}, f"[adaptive] {ax}_bounds:")
    return spec


# ---------------------------------------------------------------------------------------
# the unit square and the parameters
# ---------------------------------------------------------------------------------------

def to_param(spec: dict, ax: str, u: float) -> float:
    """The parameter value at ``u`` in [0, 1] of the axis (the bounds exactly at 0 and 1)."""
    lo, hi = (float(b) for b in spec[f"{ax}_bounds"])
    u = min(1.0, max(0.0, float(u)))
    if spec[f"{ax}_scale"] == "log":
        v = math.exp(math.log(lo) + u * (math.log(hi) - math.log(lo)))
    else:
        v = lo + u * (hi - lo)
    return lo if u == 0.0 else hi if u == 1.0 else min(hi, max(lo, v))


def to_unit(spec: dict, ax: str, value: float) -> float:
    lo, hi = spec[f"{ax}_bounds"]
    if spec[f"{ax}_scale"] == "log":
        return (math.log(value) - math.log(lo)) / (math.log(hi) - math.log(lo))
    return (value - lo) / (hi - lo)


def unit_point(spec: dict, params: dict) -> tuple[float, float]:
    return (to_unit(spec, "x", params[spec["x"]]), to_unit(spec, "y", params[spec["y"]]))


def point_params(spec: dict, fixed: dict, uv) -> dict:
    return dict(fixed, **{spec["x"]: to_param(spec, "x", uv[0]),
                          spec["y"]: to_param(spec, "y", uv[1])})


def belongs(spec: dict, fixed: dict, params: dict) -> bool:
    """Whether a stored point is one of this study's: the fixed values and the two axes
    inside their bounds, nothing else."""
    if set(params) != set(fixed) | {spec["x"], spec["y"]}:
        return False
    if any(params[k] != v for k, v in fixed.items()):
        return False
    for ax in ("x", "y"):
        v, (lo, hi) = params[spec[ax]], spec[f"{ax}_bounds"]
        tol = 1e-9 * (hi - lo)  # rounding at the bounds
        if not (isinstance(v, int | float) and lo - tol <= v <= hi + tol):
            return False
    return True


def class_value(rec: dict, metric: str) -> float:
    cls = rec["metrics"].get(metric) if rec["status"] == "ok" else None
    return float(CLASSES.index(cls)) if cls in CLASSES else NO_CLASS


# ---------------------------------------------------------------------------------------
# the learner
# ---------------------------------------------------------------------------------------

#: above this badness (adaptive's: longest edge squared over area, 1 for an equilateral
#: triangle) a triangle is a sliver; the learner splits its longest edge
MAX_BADNESS = 5.0


def class_change_loss(resolution: float, explore: float, levels_: list[float]):
    """Loss per triangle for Learner2D. Where the corners' classes lie on both sides of one
    of ``levels_`` (a boundary crosses the triangle): how uncertain the boundary's place is,
    the triangle's width across the boundary (along the gradient of the class on it, unit
    square), or its longest edge for a sliver, whose gradient says nothing. Elsewhere
    ``explore`` times the longest edge. Triangles below ``resolution`` get 0: a boundary is
    located to ``resolution``, a region of one class explored to ``resolution / explore``."""

    def loss(ip) -> np.ndarray:
        tri = ip.tri.points[ip.tri.simplices]  # (n, 3, 2), scaled like the unit square
        vals = np.asarray(ip.values)[:, 0][ip.tri.simplices]  # (n, 3)
        lo, hi = vals.min(axis=1), vals.max(axis=1)
        differ = np.zeros(len(tri), dtype=bool)
        for level in levels_:
            differ |= (lo < level) & (hi > level)
        edges = np.linalg.norm(tri - np.roll(tri, 1, axis=1), axis=2).max(axis=1)
        d = tri[:, 1:] - tri[:, :1]
        area = 0.5 * np.abs(d[:, 0, 0] * d[:, 1, 1] - d[:, 0, 1] * d[:, 1, 0])
        sliver = edges ** 2 * (np.sqrt(3) / 4) > MAX_BADNESS * area
        out = explore * edges
        out[differ] = edges[differ]
        fat = differ & ~sliver
        out[fat] = _width_across(tri[fat], vals[fat])
        out[out < resolution] = 0.0
        return out

    return loss


def _width_across(tri: np.ndarray, vals: np.ndarray) -> np.ndarray:
    """Per triangle (n, 3, 2) with corner values (n, 3), none degenerate: its extent along
    the gradient of the linear interpolant."""
    d = tri[:, 1:] - tri[:, :1]  # (n, 2, 2) edge vectors from corner 0
    dv = vals[:, 1:] - vals[:, :1]  # (n, 2)
    g = np.linalg.solve(d, dv[..., None])[..., 0]  # d @ g = dv
    n = g / np.linalg.norm(g, axis=1, keepdims=True)
    proj = np.einsum("nkj,nj->nk", tri, n)
    return proj.max(axis=1) - proj.min(axis=1)


def _never(_xy):
    raise RuntimeError("the study engine tells the learner its values; it never calls it")


def make_learner(spec: dict):
    import adaptive

    learner = adaptive.Learner2D(_never, bounds=((0.0, 1.0), (0.0, 1.0)),
                                 loss_per_triangle=class_change_loss(
                                     spec["resolution"], spec["explore"], levels(spec)))
    learner.stack_size = 1  # every point chosen on the newest data, none from a stale stack
    return learner


def done(learner, spec: dict) -> bool:
    """The budget is spent (points told and pending) or no triangle needs refining (with
    points pending: none would, whatever their classes are like their neighbours')."""
    if learner.npoints + len(learner.pending_points) >= spec["max_points"]:
        return True
    if not learner.bounds_are_done:
        return False
    return learner.loss(real=not learner.pending_points) <= 0.0


def one_blas_thread():
    """The learner's triangulations make many tiny LAPACK calls; a multi-threaded BLAS makes
    them up to a hundred times slower on a loaded machine, so they run on one thread."""
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1, user_api="blas")


def drive(learner, pool, spec: dict, fixed: dict, key, limit: int | None,
          first=()) -> None:
    """Ask, run on ``pool`` (a PointPool), tell, until done or ``limit`` new points;
    ``first``: points (parameters) to run again first (failed ones, retried)."""
    with one_blas_thread():
        _drive(learner, pool, spec, fixed, key, limit, first)


def _drive(learner, pool, spec, fixed, key, limit, first) -> None:
    asked: dict[str, tuple] = {}
    budget = math.inf if limit is None else limit

    def submit(uv, params):
        asked[key(params)] = uv
        pool.submit(key(params), params)

    def ask_one() -> bool:
        if len(asked) + pool.computed >= budget or done(learner, spec):
            return False
        (uv,), _ = learner.ask(1)
        submit(uv, point_params(spec, fixed, uv))
        return True

    for params in list(first)[: int(min(budget, len(first)))]:
        uv = unit_point(spec, params)
        learner.tell_pending(uv)
        submit(uv, params)
    while len(asked) < pool.workers and ask_one():
        pass
    for rec in pool.results():
        learner.tell(asked.pop(rec["key"]), class_value(rec, spec["metric"]))
        while len(asked) < pool.workers and ask_one():
            pass


# ---------------------------------------------------------------------------------------
# the boundary
# ---------------------------------------------------------------------------------------

def unit_points(spec: dict, recs: list[dict]) -> tuple[np.ndarray, np.ndarray]:
    """(points (n, 2) on the unit square, class values (n,)) of the records."""
    uv = np.array([unit_point(spec, r["params"]) for r in recs])
    return uv.reshape(-1, 2), np.array([class_value(r, spec["metric"]) for r in recs])


def crossings(spec: dict, recs: list[dict], level: float, ys, n: int = 801) -> np.ndarray:
    """Per y (parameter values), the x where the interpolated class first rises past
    ``level`` along x: ``x_bounds[0]`` if it starts above, NaN if it never does."""
    from scipy.interpolate import LinearNDInterpolator

    uv, vals = unit_points(spec, recs)
    if len(uv) < 3:
        return np.full(len(ys), np.nan)
    with one_blas_thread():
        ip = LinearNDInterpolator(uv, vals)
        return np.array([_first_rise(spec, ip, y, level, n) for y in ys])


def _first_rise(spec: dict, ip, y: float, level: float, n: int) -> float:
    """Along the row at ``y``: where the interpolated class first exceeds ``level``."""
    us = np.linspace(0.0, 1.0, n)
    v = ip(us, np.full(n, to_unit(spec, "y", y)))
    above = np.nonzero(np.nan_to_num(v, nan=-np.inf) > level)[0]
    if not len(above):
        return np.nan
    i = above[0]
    if i == 0:
        return to_param(spec, "x", 0.0)
    a, b = v[i - 1], v[i]
    frac = (level - a) / (b - a) if np.isfinite(a) and b != a else 1.0
    return to_param(spec, "x", us[i - 1] + frac * (us[i] - us[i - 1]))


def boundary_rows(spec: dict, recs: list[dict], n_rows: int = 101) -> list[dict]:
    """The boundaries as a tidy table: boundary, level, y, x (interior crossings only)."""
    ys = [to_param(spec, "y", u) for u in np.linspace(0.0, 1.0, n_rows)]
    lo = spec["x_bounds"][0]
    rows = []
    for level, name in LEVELS:
        if name not in spec["boundaries"]:
            continue
        for y, x in zip(ys, crossings(spec, recs, level, ys), strict=True):
            if np.isfinite(x) and x > lo:
                rows.append({"boundary": name, "level": level, spec["y"]: float(y),
                             spec["x"]: float(x)})
    return rows
