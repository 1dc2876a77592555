"""A recorded run read back from ``results/<run>/``: run.json and timeseries.csv.

The animation and the report work from these files only, never by simulating again.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from .scenario import Scenario


@dataclass(frozen=True)
class RecordedRun:
    path: Path  # the run's folder
    info: dict  # run.json
    series: np.ndarray  # timeseries.csv as a structured array (may have no rows)

    @property
    def name(self) -> str:
        return self.info.get("scenario", {}).get("name", self.path.name)

    @property
    def error(self) -> str:
        return self.info.get("error", "")

    def scenario(self) -> Scenario:
        """The scenario the run was made with, from run.json."""
        known = {f.name for f in fields(Scenario)}
        data = {k: tuple(v) if isinstance(v, list) else v
                for k, v in self.info["scenario"].items() if k in known}
        return Scenario(**data)

    def has(self, *columns: str) -> bool:
        return all(c in (self.series.dtype.names or ()) for c in columns)


def resolve_run(run: str | Path, results: Path = Path("results")) -> Path:
    """A run's folder from a path or a run name (``fig13a`` -> ``results/fig13a``)."""
    path = Path(run)
    if (path / "run.json").is_file():
        return path
    if (results / path / "run.json").is_file():
        return results / path
    raise FileNotFoundError(f"{run}: no run.json there nor in {results / path} "
                            f"(python -m cosim run NAME makes a run)")


def load_run(run_dir: str | Path) -> RecordedRun:
    from fmpy.util import read_csv

    path = Path(run_dir)
    for f in ("run.json", "timeseries.csv"):
        if not (path / f).is_file():
            raise FileNotFoundError(f"{path}: {f} is missing; not a run folder "
                                    f"(python -m cosim run NAME makes one)")
    info = json.loads((path / "run.json").read_text())
    series = _read(path / "timeseries.csv", read_csv)
    return RecordedRun(path, info, series)


def _read(csv: Path, read_csv) -> np.ndarray:
    lines = csv.read_text().splitlines()
    if len(lines) < 2:  # a run that failed before its first step: a header only
        names = [n.strip().strip('"') for n in lines[0].split(",")] if lines else ["time"]
        return np.zeros(0, dtype=[(n, "f8") for n in names])
    return read_csv(str(csv))
