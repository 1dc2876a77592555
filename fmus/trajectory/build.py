"""Build the trajectory source FMUs (FMI 2.0 and 3.0 co-simulation) from this package's C
(``model.c``, ``config.h``) and the shared glue ``fmus/cglue/``, through :mod:`fmus.cmodel`
under the one freshness rule."""

from __future__ import annotations

from pathlib import Path

from .. import cmodel
from .variables import MODEL


def ensure_trajectory_fmus(out_dir: str | Path | None = None,
                           params_path: str | Path | None = None,
                           force: bool = False) -> dict[str, Path]:
    """Paths {"fmi2": ..., "fmi3": ...} of up-to-date trajectory FMUs, built if needed."""
    return cmodel.ensure_model_fmus(MODEL, out_dir, params_path, force)
