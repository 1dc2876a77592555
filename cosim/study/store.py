"""The point store of a study: per point a JSON record ``<key>.json`` and its time series
``<key>.npz``, written so that no reader ever sees half a file and read so that a damaged
file is noticed.

* Writing: a file goes to a temporary name unique to its writer (host, process, random
  suffix) beside the target, then is renamed over the target, which is atomic on POSIX. Two
  studies writing one point at once therefore both succeed, and a reader sees the old file or
  the new one, never a mix. The series are written before the record, and the record names
  them (``"series"``), so a record's series exist when the record does. Files are not
  fsynced: after a power cut a file may be empty or truncated, which the reading notices.
* Reading: a record must be a JSON table with the record fields and its own key, and the
  series it names must load completely (every array, so the zip checksums are checked).
  Otherwise :func:`read_record` warns (:class:`StoreWarning`, naming the file and what is
  wrong) and returns None: the point counts as missing and a rerun computes it again.
"""

from __future__ import annotations

import json
import warnings
import zipfile
from pathlib import Path

import numpy as np

from ..engine.atomic import write_file

#: a record's fields and their types
FIELDS = {"key": str, "params": dict, "status": str, "error": str, "metrics": dict}
STATUSES = ("ok", "failed")


class StoreWarning(UserWarning):
    """A point file is damaged (truncated, empty, not a record); the point is recomputed."""


def write_atomic(path: Path, data: bytes | None = None, write=None) -> Path:
    """Write ``data`` (or call ``write(fh)`` on the open file) to ``path`` whole
    (:func:`cosim.engine.atomic.write_file`: a temporary file unique to this writer, renamed
    over ``path``; a failure raises WriteError naming ``path``)."""
    def fill(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            if write is None:
                fh.write(data)
            else:
                write(fh)

    return write_file(path, fill)


def write_json(path: Path, obj) -> Path:
    return write_atomic(path, json.dumps(obj, indent=1, default=_jsonable).encode())


def write_point(pts: Path, rec: dict) -> None:
    """Store one point's record; its ``"series"`` (name -> array) go to ``<key>.npz`` first,
    and the record keeps their names."""
    rec = dict(rec)
    series = rec.pop("series", None) or {}
    rec["series"] = sorted(series)
    if series:
        write_atomic(pts / f"{rec['key']}.npz", write=lambda fh: np.savez_compressed(fh, **series))
    write_json(pts / f"{rec['key']}.json", rec)


def _jsonable(x):
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    raise TypeError(f"cannot write {type(x).__name__} to JSON")


def read_record(path: Path, series: bool = True) -> dict | None:
    """The record in ``path``, or None if there is none or it is damaged (then with a
    StoreWarning naming the file). ``series``: also check that its series load."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        return None
    try:
        rec = json.loads(raw)
        problem = _record_problem(rec, path.stem)
    except ValueError as exc:  # JSONDecodeError and UnicodeDecodeError
        rec, problem = None, f"not a JSON record ({type(exc).__name__}: {exc})"
    if problem is None and series:
        problem = _series_problem(path.with_suffix(".npz"), rec.get("series"))
    if problem is not None:
        warnings.warn(f"point file {path}: {problem}; the point will be computed again",
                      StoreWarning, stacklevel=2)
        return None
    return rec


def _record_problem(rec, stem: str) -> str | None:
    if not isinstance(rec, dict):
        return f"a {type(rec).__name__}, not a record table"
    for name, kind in FIELDS.items():
        if not isinstance(rec.get(name), kind):
            return f"field {name!r} is missing or not a {kind.__name__}"
    if rec["key"] != stem:
        return f"its key {rec['key']!r} is not its file name"
    if rec["status"] not in STATUSES:
        return f"status {rec['status']!r} is not one of {list(STATUSES)}"
    return None


#: npz files found whole in this process: path -> (inode, size, mtime_ns)
_WHOLE: dict[str, tuple[int, int, int]] = {}


def _series_problem(npz: Path, names) -> str | None:
    """What is wrong with the series file of a record naming ``names`` (None: records from
    before the names were kept, whose series file may or may not exist)."""
    try:
        st = npz.stat()
    except FileNotFoundError:
        return f"its series file {npz.name} is missing" if names else None
    stamp = (st.st_ino, st.st_size, st.st_mtime_ns)
    if _WHOLE.get(str(npz)) == stamp:
        return None
    try:
        with np.load(npz, allow_pickle=False) as z:
            for name in z.files:
                z[name]
            lost = sorted(set(names or ()) - set(z.files))
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as exc:
        return f"its series file {npz.name} is damaged ({type(exc).__name__}: {exc})"
    if lost:
        return f"its series file {npz.name} lacks {lost}"
    _WHOLE[str(npz)] = stamp
    return None
