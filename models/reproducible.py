"""Results written so that the same command writes the same bytes, and committed results stay
unchanged when a rerun only moves the round-off.

Two things made reruns differ: numbers written with all 17 digits of a double, whose last
digits follow the order of floating-point operations (the BLAS's threading, a refactor that
sums in another order), and the PNG's "Software" stamp (the matplotlib version). So:

* a number is written at the digits its computation supports. The linear programs and
  matrix decompositions of Fig 11 are exact to round-off (~1e-15 relative): 10 significant
  digits (:data:`ALGEBRA_DIGITS`) hold. The simulations with gear friction amplify round-off
  through stick-slip: a refactor that only reordered sums moved ``cosim friction``'s numbers
  in the 9th digit, so they get 6 (:data:`SIMULATION_DIGITS`, the digits of their CSVs);
* a column of a table is written at those digits of its largest magnitude (:func:`column`),
  since round-off is relative to the scale of the computation, not to each value: a measure
  that is zero at a singularity comes out as 1e-16 or 2e-17 and is written 0;
* figures are saved without the version stamp (:func:`save_figure`).

>>> round_sig(0.9246600487468359), round_sig(0.9246600487468362)
(0.9246600487, 0.9246600487)
>>> column([1.22457, 2.14918e-16, -1e-17, 0.0076109], 6)
['1.22457', '0', '0', '0.00761']
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable
from pathlib import Path

import numpy as np

ALGEBRA_DIGITS = 10  # linear programs and decompositions: exact to ~1e-15
SIMULATION_DIGITS = 6  # time-stepped runs with friction: round-off grows to ~1e-8

#: PNG metadata without matplotlib's "Software" stamp (its version)
PNG_METADATA = {"Software": None}


def round_sig(x: float, digits: int = ALGEBRA_DIGITS) -> float:
    """``x`` rounded to ``digits`` significant digits (non-finite values unchanged)."""
    x = float(x)
    return float(f"{x:.{digits}g}") + 0.0 if math.isfinite(x) else x


def rounded(obj, digits: int = ALGEBRA_DIGITS):
    """A copy of a JSON-able structure with every float rounded by :func:`round_sig`."""
    if isinstance(obj, dict):
        return {k: rounded(v, digits) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [rounded(v, digits) for v in obj]
    if isinstance(obj, float | np.floating):
        return round_sig(obj, digits)
    return obj


def write_json(path: str | Path, obj, digits: int = ALGEBRA_DIGITS) -> Path:
    """``obj`` as indented JSON, its floats at ``digits`` significant digits."""
    path = Path(path)
    path.write_text(json.dumps(rounded(obj, digits), indent=2) + "\n")
    return path


def column(values: Iterable[float], digits: int) -> list[str]:
    """The values as text at ``digits`` significant digits of the largest magnitude."""
    v = np.asarray(list(values), dtype=float)
    finite = v[np.isfinite(v)]
    top = float(np.abs(finite).max()) if finite.size else 0.0
    if top == 0.0:
        return [f"{x:g}" for x in v + 0.0]
    decimals = digits - 1 - math.floor(math.log10(top))
    return [f"{round(float(x), decimals) + 0.0:.{digits}g}" if math.isfinite(x) else f"{x}"
            for x in v]


def save_figure(fig, path, **kwargs):
    """``fig.savefig`` to a path or a file object without the version stamp, so equal
    pixels give equal bytes; returns ``path``."""
    named = isinstance(path, str | os.PathLike)
    fmt = kwargs.get("format") or (Path(path).suffix[1:] if named else "") or "png"
    if fmt.lower() == "png":
        kwargs.setdefault("metadata", PNG_METADATA)
    fig.savefig(path, **kwargs)
    return path
