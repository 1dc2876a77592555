"""Build every FMU of the system: :func:`ensure_fmus` (the controller's and the trajectory
source's FMI 2.0 and 3.0, the plant's), each by its own build module under the one freshness
rule of :mod:`fmus.buildtools`. ``python -m fmus build`` is its command line.
"""

from __future__ import annotations

from pathlib import Path

from .buildtools import DEFAULT_OUT, BuildError

__all__ = ["DEFAULT_OUT", "BuildError", "ensure_fmus"]


def ensure_fmus(out_dir: str | Path | None = None, force: bool = False,
                plant: tuple[int, ...] = (2,)) -> dict[str, Path]:
    """Up-to-date FMUs of the system, built where needed: {"fmi2", "fmi3"} (the controller),
    {"trajectory_fmi2", "trajectory_fmi3"} (the trajectory source) and the plant's of the FMI
    versions in ``plant``: "plant" (2.0), "plant_fmi3"."""
    from controller.build import ensure_controller_fmus

    from .trajectory.build import ensure_trajectory_fmus

    out = Path(out_dir) if out_dir is not None else DEFAULT_OUT
    fmus = dict(ensure_controller_fmus(out, force=force))
    fmus |= {f"trajectory_{k}": v for k, v in ensure_trajectory_fmus(out, force=force).items()}
    if plant:
        from .plant.build import ensure_plant_fmu

        for v in plant:
            fmus[plant_key(v)] = ensure_plant_fmu(out, force=force, fmi_version=v)
    return fmus


def plant_key(fmi_version: int) -> str:
    """The name of the plant FMU of that FMI version among :func:`ensure_fmus`'s."""
    return "plant" if fmi_version == 2 else f"plant_fmi{fmi_version}"
