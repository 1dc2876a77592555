"""Build the controller FMUs (FMI 2.0 and 3.0 co-simulation) from this package's C (the law:
``model.c``, ``config.h``) and the FMI glue shared by the C models (``fmus/cglue/``), through
:mod:`fmus.cmodel`.

:func:`ensure_controller_fmus` rebuilds only when the FMUs are missing or the hash of the C
sources, the generators, the parameter file and the compiler changed (the freshness rule of
:func:`fmus.buildtools.ensure_fresh`, shared with the other FMUs).
"""

from __future__ import annotations

from pathlib import Path

from fmus import cmodel

from .variables import MODEL

CONTROLLER = MODEL.source_dir

__all__ = ["CONTROLLER", "build_driver", "ensure_controller_fmus"]


def ensure_controller_fmus(out_dir: str | Path | None = None,
                           params_path: str | Path | None = None,
                           force: bool = False) -> dict[str, Path]:
    """Paths {"fmi2": ..., "fmi3": ...} of up-to-date controller FMUs, built if needed."""
    return cmodel.ensure_model_fmus(MODEL, out_dir, params_path, force)


def build_driver(fmi_version: int, out_dir: str | Path, extra_flags: tuple[str, ...] = ("-g",)
                 ) -> Path:
    """Compile tests/driver_fmi{2,3}.c of this package with the model and the glue, statically.

    Used by the memory-check test and the benchmark: no shared library, no importer.
    """
    driver = CONTROLLER / "tests" / f"driver_fmi{fmi_version}.c"
    return cmodel.build_driver(MODEL, driver, fmi_version, out_dir, extra_flags)
