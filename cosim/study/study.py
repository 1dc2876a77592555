"""Parameter studies as data, executed point by point on dask.distributed.

A study file (TOML) names a runner and the points to run::

    name = "loop-map"
    runner = "loop-model"          # see cosim.study.runners
    [fixed]                        # the same for every point
    sample_period_s = 0.02
    [grid]                         # cartesian product, in the order written
    k_i_n_per_mm = [5.0, 10.0, 15.0]
    k_side_n_per_mm = [2.0, 3.5, 5.0]

``kind`` says how the points are chosen: ``"grid"`` (the default: ``[grid]`` and ``points``),
``"adaptive"`` (the class boundary over two parameters, sampled where the class changes:
:mod:`cosim.study.adaptive`), ``"sobol"`` and ``"morris"`` (sensitivity indices over
``[parameters]`` ranges: :mod:`cosim.study.sensitivity`).

Each point is one task. Its result (parameters, metrics, status, error) is written to
``<out>/points/<key>.json`` as soon as it arrives, ``key`` a hash of the runner and the
point's parameters, and its time series to ``<key>.npz`` (:mod:`cosim.study.store`: atomic
writes, validated reads). A rerun skips every point that has a sound result (resume); a
damaged point file is computed again with a warning naming it; ``retry_failed`` computes the
failed points again. A killed or interrupted study loses at most the points in flight.

Every point's parameters are checked against the runner's before anything runs (an unknown
parameter or a value out of range refuses the whole study, naming the key). A point whose
run fails is recorded with its error and the study goes on. ``results.csv`` is assembled
from the point files in the study's own order, so it is the same whatever the number of
workers (an adaptive study's points sorted by their two axes).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

from models import schema

from . import adaptive, sensitivity
from .cluster import PointPool, StudyInterrupted, connect, disconnect, execute_point
from .runners import Runner, StudyError, runner
from .store import StoreWarning, read_record, write_atomic, write_json

#: the top-level keys of a study file: common, and per kind
_COMMON = {"name", "runner", "kind", "fixed", "description"}
KINDS = {"grid": {"grid", "points"}, "adaptive": {"adaptive"},
         "sobol": {"sobol", "parameters"}, "morris": {"morris", "parameters"}}
STUDIES = Path(__file__).parents[1] / "studies"
ROOT = Path(__file__).resolve().parents[2]

__all__ = ["KINDS", "StoreWarning", "Study", "StudyError", "StudyInterrupted", "StudyRun",
           "execute_point", "load_study", "read_points", "records", "run_study",
           "study_from_dict", "study_from_info", "write_outputs", "write_table"]


@dataclass(frozen=True)
class Study:
    name: str
    runner: str
    points: list[dict]  # all of them; an adaptive study's are chosen as it runs (empty)
    source: str = "<dict>"
    description: str = ""
    grid_axes: tuple[str, ...] = ()  # the grid's axes (adaptive: y, x)
    kind: str = "grid"
    fixed: dict = field(default_factory=dict)
    spec: dict = field(default_factory=dict)  # the kind's table, checked

    def key(self, point: dict, model: str = "") -> str:
        """Hash of the runner, the point's parameters and the model (the FMUs' checksums):
        a changed plant or controller makes every point new."""
        blob = json.dumps({"runner": self.runner, "params": point, "model": model},
                          sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    @property
    def planned(self) -> int:
        """The number of points: all of them, or an adaptive study's budget."""
        return self.spec["max_points"] if self.kind == "adaptive" else len(self.points)


def study_from_dict(data: dict, where: str = "<dict>") -> Study:
    """Validate a parsed study file; errors name the file, the key and what is allowed."""
    kind = _kind(data, where)
    for req in ("name", "runner"):
        if not isinstance(data.get(req), str) or not data[req]:
            raise StudyError(f"{where}: '{req}' must be a non-empty string, got "
                             f"{data.get(req)!r}")
    run = runner_of(data["runner"], where)
    fixed = data.get("fixed", {})
    if not isinstance(fixed, dict):
        raise StudyError(f"{where}: 'fixed' must be a table, got {fixed!r}")
    run.check(fixed, where, "[fixed]", partial=True)
    spec, axes = {}, ()
    if kind == "grid":
        points, axes = _grid_points(data, fixed, run, where)
        checked = points
    elif kind == "adaptive":
        spec = adaptive.parse_spec(_section(data, kind, where), fixed,
                                         _partial_check(run, where), where, StudyError)
        points, axes = [], (spec["y"], spec["x"])
        checked = [adaptive.point_params(spec, fixed, c)
                   for c in itertools.product((0.0, 1.0), repeat=2)]
    else:
        spec = sensitivity.parse_spec(
            kind, _section(data, kind, where), data.get("parameters"), fixed,
            lambda name: _field(run, name), _partial_check(run, where), where, StudyError)
        points = sensitivity.sample_points(kind, spec, fixed)
        checked = [dict(fixed, **{k: b[end] for k, b in spec["parameters"].items()})
                   for end in (0, 1)]
    # as a whole (a cosim point's scenario: steps, times, trajectory); the points of an
    # adaptive or a sensitivity study lie inside ranges whose ends were checked, so it is
    # checked at the corners
    for p in checked:
        run.check(p, f"{where}: point {p}")
    return Study(data["name"], data["runner"], points, where, data.get("description", ""),
                 tuple(axes), kind, dict(fixed), spec)


def _kind(data: dict, where: str) -> str:
    kind = data.get("kind", "grid")
    if kind not in KINDS:
        raise StudyError(f"{where}: kind = {kind!r} is unknown; allowed {sorted(KINDS)}")
    allowed = _COMMON | KINDS[kind]
    extra = sorted(set(data) - allowed)
    if extra:
        raise StudyError(f"{where}: unknown key(s) {extra} for kind = {kind!r}; allowed "
                         f"{sorted(allowed)}")
    return kind


def _section(data: dict, kind: str, where: str) -> dict:
    if not isinstance(data.get(kind), dict):
        raise StudyError(f"{where}: kind = {kind!r} needs a table [{kind}], got "
                         f"{data.get(kind)!r}")
    return data[kind]


def _partial_check(run: Runner, where: str):
    return lambda params, label: run.check(params, where, label, partial=True)


def _field(run: Runner, name: str):
    return next((f for f in run.fields if f.key == name), None) if run.fields else None


def _grid_points(data: dict, fixed: dict, run: Runner, where: str):
    grid = data.get("grid", {})
    listed = data.get("points", [])
    if not isinstance(grid, dict) or not isinstance(listed, list):
        raise StudyError(f"{where}: 'grid' must be a table, 'points' a list of tables")
    for name, values in grid.items():
        if not isinstance(values, list) or not values:
            raise StudyError(f"{where}: grid axis {name!r} must be a non-empty list, got "
                             f"{values!r}")
    for name, values in grid.items():
        for value in values:
            run.check({name: value}, where, "[grid]", partial=True)
    points = [dict(fixed, **dict(zip(grid, combo, strict=True)))
              for combo in itertools.product(*grid.values())] if grid else []
    for i, p in enumerate(listed):
        if not isinstance(p, dict):
            raise StudyError(f"{where}: points[{i}] must be a table, got {p!r}")
        run.check(p, where, f"points[{i}]", partial=True)
        points.append(dict(fixed, **p))
    if not points:
        raise StudyError(f"{where}: the study has no points (give 'grid' or 'points')")
    return points, tuple(grid)


def study_from_info(info: dict) -> Study:
    """The study as its ``study.json`` records it (for reports of a finished study)."""
    return Study(info["name"], info["runner"], info["points"], info.get("source", ""),
                 info.get("description", ""), tuple(info.get("grid_axes") or ()),
                 info.get("kind", "grid"), info.get("fixed", {}), info.get("spec", {}))


def runner_of(name: str, where: str) -> Runner:
    try:
        return runner(name)
    except StudyError as exc:
        raise StudyError(f"{where}: {exc}") from None


def study_path(name_or_path: str | Path) -> Path:
    """A study file by path (from the working directory, else from the project root) or by
    name: the file's stem in cosim/studies/ (``stability_map``) or the study's ``name``, which
    is its folder's under results/studies/ (``stability-map``)."""
    path = Path(name_or_path)
    for cand in (path, ROOT / path):
        if cand.is_file():
            return cand
    if not path.suffix and len(path.parts) == 1:
        files = sorted(STUDIES.glob("*.toml"))
        for f in files:
            if f.stem == path.name:
                return f
        for f in files:
            if _declared_name(f) == path.name:
                return f
    known = ", ".join(sorted(f.stem for f in STUDIES.glob("*.toml")))
    raise StudyError(f"cannot read study file {path}: no such file, here or in {ROOT}; "
                     f"the studies of cosim/studies/: {known}")


def _declared_name(path: Path) -> str | None:
    """The ``name`` a study file declares (None if it cannot be read: load_study says why)."""
    try:
        return schema.read_toml(path, StudyError, what="study file").get("name")
    except StudyError:
        return None


def study_dir(name_or_path: str | Path, results: str | Path = "results") -> Path:
    """The folder ``cosim study NAME`` writes, for any NAME it takes:
    ``results/studies/<the study's name>/``.

    >>> study_dir("stability_map"), study_dir("stability-map")
    (PosixPath('results/studies/stability-map'), PosixPath('results/studies/stability-map'))
    """
    return Path(results) / "studies" / load_study(name_or_path).name


def load_study(name_or_path: str | Path) -> Study:
    path = study_path(name_or_path)
    return study_from_dict(schema.read_toml(path, StudyError, what="study file"), str(path))


@dataclass(frozen=True)
class StudyRun:
    table: Path  # results.csv
    computed: int  # points run now
    failed: int  # of those, failed
    finished: int  # points with a result now, of study.planned


def run_study(study: Study, out_dir: str | Path, scheduler: str | None = None,
              n_workers: int | None = None, progress: bool = True,
              limit: int | None = None, connect_timeout: float = 10.0,
              retry_failed: bool = False) -> StudyRun:
    """Run the missing points of ``study`` on Dask and write results.csv (and the kind's
    results: :func:`write_outputs`).

    ``scheduler``: address of an existing Dask scheduler; default a LocalCluster with
    ``n_workers`` single-threaded worker processes (default: one per core). ``limit``
    runs at most that many missing points (to split a study, and in tests).
    ``connect_timeout`` [s]: how long to try to reach ``scheduler`` before a StudyError
    (tried even when every point is done: the address is checked, not ignored).
    ``retry_failed``: compute the failed points again. Ctrl-C raises StudyInterrupted.
    """
    out = Path(out_dir)
    pts = out / "points"
    fmus, model = _model(study)
    work = _work(study, pts, model, retry_failed, limit)
    # connect before anything is written: an unreachable scheduler leaves no trace. A named
    # scheduler is reached even when no point is left, so that a wrong address is said, not
    # hidden by a finished study; a local cluster starts only for work
    reach = work or scheduler is not None
    client, cluster = connect(scheduler, n_workers, connect_timeout) if reach else (None, None)
    pool = None
    try:
        pts.mkdir(parents=True, exist_ok=True)
        write_json(out / "study.json", _info(study, model))
        if work:
            pool = PointPool(client, study.runner, pts, fmus, progress, work.total)
            work.run(pool)
    except KeyboardInterrupt:
        raise (pool.interrupted() if pool is not None else StudyInterrupted(
            "interrupted before any point ran")) from None
    except OSError as exc:
        raise _write_failed(study, pts, exc) from exc
    finally:
        if pool is not None:
            pool.close()
        disconnect(client, cluster)
    try:
        table = write_outputs(study, out)
    except OSError as exc:
        raise _write_failed(study, pts, exc) from exc
    return StudyRun(table, pool.computed if pool else 0, pool.failed if pool else 0,
                    len(read_points(study, out)))


def _write_failed(study: Study, pts: Path, exc: OSError) -> StudyError:
    """A write of the study failed (a full disk): one line saying what, and that the points
    stored so far are whole (cosim.store writes each atomically) and a rerun resumes."""
    from ..engine.atomic import os_error_line

    stored = len(list(pts.glob("*.json"))) if pts.is_dir() else 0
    return StudyError(f"study {study.name!r}: cannot write {os_error_line(exc)}; the "
                      f"{stored} point(s) stored in {pts} are whole: run the study again "
                      f"when there is room, it computes only the missing points")


def _model(study: Study) -> tuple[dict, str]:
    """(FMUs, their checksum) when the runner needs FMUs (built once here, before any
    point), else ({}, "")."""
    if not runner(study.runner).needs_fmus:
        return {}, ""
    from ..engine.run import ensure_fmus

    fmus = ensure_fmus()
    model = hashlib.sha256("".join(
        hashlib.sha256(Path(f).read_bytes()).hexdigest() for _, f in sorted(fmus.items())
    ).encode()).hexdigest()[:16]
    return fmus, model


def _info(study: Study, model: str) -> dict:
    return {"name": study.name, "runner": study.runner, "kind": study.kind,
            "source": study.source, "model": model, "points": study.points,
            "description": study.description, "grid_axes": list(study.grid_axes),
            "fixed": study.fixed, "spec": study.spec}


class _Listed:
    """The work of a study whose points are known: the missing ones, each once."""

    def __init__(self, todo: list[tuple[str, dict]]):
        self.todo, self.total = todo, len(todo)

    def __bool__(self) -> bool:
        return bool(self.todo)

    def run(self, pool: PointPool) -> None:
        for key, p in self.todo:
            pool.submit(key, p)
        for _ in pool.results():
            pass


class _Adaptive:
    """The work of an adaptive study: a learner told the stored points, run until done."""

    def __init__(self, study: Study, recs: list[dict], model: str, retry_failed: bool,
                 limit: int | None):
        self.study, self.model, self.limit = study, model, limit
        spec = study.spec
        self.learner = adaptive.make_learner(spec)
        self.retry = [r["params"] for r in recs if retry_failed and r["status"] != "ok"]
        for r in recs:
            if r["params"] not in self.retry:
                self.learner.tell(adaptive.unit_point(spec, r["params"]),
                                  adaptive.class_value(r, spec["metric"]))
        left = max(0, spec["max_points"] - self.learner.npoints)
        self.total = left if limit is None else min(left, limit)

    def __bool__(self) -> bool:
        return self.total > 0 and (bool(self.retry) or not adaptive.done(
            self.learner, self.study.spec))

    def run(self, pool: PointPool) -> None:
        adaptive.drive(self.learner, pool, self.study.spec, self.study.fixed,
                             lambda p: self.study.key(p, self.model), self.limit, self.retry)


def _work(study: Study, pts: Path, model: str, retry_failed: bool, limit: int | None):
    if study.kind == "adaptive":
        return _Adaptive(study, _adaptive_records(study, pts, model), model, retry_failed,
                         limit)
    todo: dict[str, dict] = {}
    for p in study.points:
        key = study.key(p, model)
        if key not in todo:
            rec = read_record(pts / f"{key}.json")
            if rec is None or (retry_failed and rec["status"] != "ok"):
                todo[key] = p
    return _Listed(list(todo.items())[:limit])


def _recorded_model(out_dir: Path) -> str:
    info = Path(out_dir) / "study.json"
    try:
        return json.loads(info.read_text()).get("model", "") if info.exists() else ""
    except ValueError:
        return ""


def _adaptive_records(study: Study, pts: Path, model: str) -> list[dict]:
    """The stored points of an adaptive study (every sound record in ``pts`` with this
    study's fixed values, the axes in bounds and its own key), sorted by (y, x)."""
    spec = study.spec
    recs = []
    for f in sorted(Path(pts).glob("*.json")):
        rec = read_record(f)
        if rec is not None and adaptive.belongs(spec, study.fixed, rec["params"]) \
                and study.key(rec["params"], model) == rec["key"]:
            recs.append(rec)
    return sorted(recs, key=lambda r: (r["params"][spec["y"]], r["params"][spec["x"]]))


def records(study: Study, out_dir: str | Path) -> list[dict | None]:
    """The records of the study's points in its order, None where a point has none (an
    adaptive study: its stored points)."""
    pts = Path(out_dir) / "points"
    model = _recorded_model(Path(out_dir))
    if study.kind == "adaptive":
        return list(_adaptive_records(study, pts, model))
    return [read_record(pts / f"{study.key(p, model)}.json") for p in study.points]


def read_points(study: Study, out_dir: str | Path) -> list[dict]:
    """The finished points' records, in the study's order (missing ones skipped)."""
    return [r for r in records(study, out_dir) if r is not None]


def write_outputs(study: Study, out_dir: str | Path) -> Path:
    """results.csv, and per kind: the sensitivity indices (indices.csv, indices.json) or
    the adaptive boundary (boundary.csv). Returns the path of results.csv."""
    out = Path(out_dir)
    recs = records(study, out)
    table = write_table(study, out, [r for r in recs if r is not None])
    if study.kind in ("sobol", "morris"):
        rows, notes = sensitivity.analyze(study.kind, study.spec, study.points, recs)
        _write_rows(out / "indices.csv", rows, ["metric", "parameter", "index", "value",
                                                "conf", "used", "planned"])
        write_json(out / "indices.json", {"kind": study.kind,
                                          "confidence": study.spec["confidence"],
                                          "rows": rows, "notes": notes})
    elif study.kind == "adaptive":
        spec = study.spec
        rows = adaptive.boundary_rows(spec, [r for r in recs if r is not None])
        _write_rows(out / "boundary.csv", rows, ["boundary", "level", spec["y"], spec["x"]])
    return table


def write_table(study: Study, out_dir: str | Path, recs: list[dict] | None = None) -> Path:
    """A tidy CSV (and Parquet when pyarrow is installed): one row per finished point,
    parameter and metric columns."""
    recs = read_points(study, out_dir) if recs is None else recs
    pcols = list(dict.fromkeys(k for r in recs for k in r["params"]))
    mcols = list(dict.fromkeys(k for r in recs for k in r["metrics"]))
    rows = [{"key": r["key"], **{c: r["params"].get(c) for c in pcols}, "status": r["status"],
             **{c: r["metrics"].get(c) for c in mcols},
             "error": r["error"].splitlines()[0] if r["error"] else ""} for r in recs]
    return _write_rows(Path(out_dir) / "results.csv", rows,
                       ["key", *pcols, "status", *mcols, "error"])


def _write_rows(path: Path, rows: list[dict], columns: list[str]) -> Path:
    import csv
    import io

    buf = io.StringIO(newline="")
    w = csv.writer(buf)
    w.writerow(columns)
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in columns])
    write_atomic(path, buf.getvalue().encode())
    _parquet(path)
    return path


def _parquet(csv_path: Path) -> None:
    """``<name>.parquet`` beside the CSV when pyarrow is installed (optional extra)."""
    try:
        import pyarrow as pa
        from pyarrow import csv as pa_csv
        from pyarrow import parquet as pq
    except ImportError:
        return
    text = {c: pa.string() for c in ("key", "status", "error", "boundary", "metric",
                                     "parameter", "index")}
    table = pa_csv.read_csv(csv_path, convert_options=pa_csv.ConvertOptions(
        column_types=text, strings_can_be_null=False))
    write_atomic(csv_path.with_suffix(".parquet"), write=lambda fh: pq.write_table(table, fh))


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else str(v)
    return str(v)
