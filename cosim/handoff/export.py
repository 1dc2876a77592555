"""Hand the coupled system to another tool: as an SSP 1.0 package and as one FMU.

``python -m cosim export SCENARIO --ssp FILE --fmu FILE`` (:func:`export`):

* the SSP package (:func:`export_ssp`) is :func:`cosim.handoff.ssp.write_ssp` of the scenario's
  system: the controller, the plant and the trajectory source, each with its parameters and
  its communication step, no system input;
* the single FMU (:func:`export_fmu`, FMI 2.0 or 3.0 co-simulation) is an FMU container of
  fmu-manipulation-toolbox (``fmucontainer``, from PyPI) holding the same FMUs. Its container
  steps every embedded FMU with one internal step and its SSP import drops the parameters:
  we build it through its Python API instead, with

  - the parameters as the embedded FMUs' start values,
  - the internal step = the grid step (the smallest communication step), sequential
    (Gauss-Seidel, in the system's order) or parallel (Jacobi) as the scenario's coupling,
  - every slower component wrapped in the multi-rate adapter (:mod:`fmus.multirate.build`):
    the part the container lacks. It steps the component with its own step at the start of
    each of its windows, from the inputs at that instant, as our master and ecos do.

  The container's outputs are the recorded variables of :data:`cosim.engine.run.RECORD` that are not
  coupled; the coupled ones are its local variables of the same name (``plant.f_i1``,
  ``ctrl.theta_11_target``). The plant inside still needs a Python with the project's
  dependencies (README: "Hand it to another tool").
"""

from __future__ import annotations

import logging
import shutil
import tempfile
from collections.abc import Sequence
from pathlib import Path

from ..engine.atomic import write_file
from ..engine.master import Component, Connection, _split
from ..engine.scenario import Scenario
from ..engine.ssp import grid_step, write_ssp
from ..engine.validate import check_fmu


class ExportError(ValueError):
    """The scenario cannot be exported as asked; the message says why."""


def scenario_system(sc: Scenario, fmus: dict[str, Path] | None = None):
    """(components, connections) of the scenario's self-contained system (FMI 2.0 FMUs)."""
    from ..engine.run import ensure_fmus, system

    comps, cons, inputs = system(sc, fmus or ensure_fmus(), fmi_version=2)
    assert not inputs, "the system takes no external input"
    return comps, cons


def export_ssp(sc: Scenario, path: Path, fmus: dict[str, Path] | None = None) -> Path:
    """The scenario's system as an SSP 1.0 package at ``path``."""
    from dataclasses import asdict

    comps, cons = scenario_system(sc, fmus)
    return write_ssp(Path(path), sc.name, comps, cons, sc.coupling, sc.end_time_s,
                     scenario=asdict(sc))


def container_outputs(components: Sequence[Component], connections: Sequence[Connection],
                      record: Sequence[str]) -> list[str]:
    """The recorded variables the container exposes as outputs: those not coupled (a coupled
    one is the container's local variable of the same name)."""
    coupled = {c.src for c in connections}
    names = {c.name for c in components}
    return [r for r in record if r not in coupled and _split(r)[0] in names]


def export_fmu(sc: Scenario, path: Path, fmus: dict[str, Path] | None = None,
               fmi_version: int = 2, record: Sequence[str] | None = None) -> Path:
    """The scenario's system as one co-simulation FMU (FMI ``fmi_version``) at ``path``."""
    comps, cons = scenario_system(sc, fmus)
    return container_fmu(Path(path), comps, cons, sc.coupling, fmi_version, record)


def container_fmu(path: Path, components: Sequence[Component],
                  connections: Sequence[Connection], coupling: str = "gauss-seidel",
                  fmi_version: int = 2, record: Sequence[str] | None = None) -> Path:
    """An FMU container of ``components`` (FMI 2.0 CS FMUs) coupled as our master couples
    them: grid step, order, multi-rate steps and parameters (see the module doc)."""
    from fmu_manipulation_toolbox.assembly import AssemblyNode

    from fmus.multirate.build import wrap

    from ..engine.run import RECORD

    path = Path(path)
    record = RECORD if record is None else record
    h = grid_step(components)
    node = AssemblyNode(path.name, step_size=h, mt=False, sequential=coupling == "gauss-seidel",
                        auto_link=False, auto_input=False, auto_output=False,
                        auto_parameter=False, auto_local=False)
    for c in components:  # a damaged FMU is one line here, not a zipfile traceback inside
        check_fmu(c.fmu, f"component {c.name!r}: FMU {c.fmu}")
    with tempfile.TemporaryDirectory(prefix="container-") as tmp:
        work = Path(tmp)
        for c in components:
            # the file's stem names the container's local variables: "<component>.<variable>"
            dest = work / f"{c.name}.fmu"
            if abs(c.step - h) > 1e-12 * h:
                wrap(c.fmu, c.step, dest)
            else:
                shutil.copy2(c.fmu, dest)
            node.add_fmu(dest.name)
            for var, value in c.parameters.items():
                node.add_start_value(dest.name, var, _start(value))
        for con in connections:
            (se, sv), (de, dv) = _split(con.src), _split(con.dst)
            node.add_link(f"{se}.fmu", sv, f"{de}.fmu", dv)
        for ref in container_outputs(components, connections, record):
            comp, var = _split(ref)
            node.add_output(f"{comp}.fmu", var, ref)
        toolbox = logging.getLogger("fmu_manipulation_toolbox")
        level = toolbox.level
        toolbox.setLevel(logging.CRITICAL)  # it logs every unconnected port (the unused load)
        try:
            node.make_fmu(work, fmi_version=fmi_version)
        except Exception as exc:  # the toolbox's own errors: FMUContainerError, AssemblyError
            raise ExportError(f"the FMU container (fmu-manipulation-toolbox) refused the "
                              f"system: {exc}") from exc
        finally:
            toolbox.setLevel(level)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_file(path, lambda tmp: shutil.copyfile(work / path.name, tmp))  # whole or none
    return path


def _start(value) -> str:
    """A start value as the container's text: exact for floats (repr round-trips)."""
    import numpy as np

    if isinstance(value, bool | np.bool_):
        return "true" if value else "false"
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        return repr(float(value))
    return str(value)


def export(sc: Scenario, ssp: Path | None = None, fmu: Path | None = None,
           fmi_version: int = 2, fmus: dict[str, Path] | None = None) -> list[Path]:
    """Write the package and/or the single FMU of a scenario (a single scenario, not a
    family); returns the files written."""
    from ..engine.run import ensure_fmus

    if sc.family:
        raise ExportError(f"scenario {sc.name!r} is a family of {len(sc.family)} runs; export "
                         f"one of them (a file with one k_i_n_per_mm)")
    fmus = fmus or ensure_fmus()
    out = []
    if ssp is None and fmu is None:
        raise ExportError("nothing to write: give --ssp FILE, --fmu FILE or both")
    if fmi_version not in (2, 3):
        raise ExportError(f"FMI version {fmi_version} of the single FMU must be 2 or 3")
    if ssp is not None:
        out.append(export_ssp(sc, ssp, fmus))
    if fmu is not None:
        out.append(export_fmu(sc, fmu, fmus, fmi_version))
    return out


__all__ = ["ExportError", "container_fmu", "container_outputs", "export", "export_fmu",
           "export_ssp", "scenario_system"]
