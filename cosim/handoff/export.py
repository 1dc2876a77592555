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

  The container's outputs are the recorded variables of :data:`cosim.engine.run.RECORD`:
  the coupled ones (``plant.f_i1``) too (:func:`finish_container`; the other coupled
  variables, ``ctrl.theta_11_target``, are its local variables of the same name). Its default
  experiment is the scenario's.

The plant in both is the self-contained plant FMU (:mod:`fmus.plant.standalone`) when
written by :func:`export` (``cosim export``): no Python is needed on the importing side.
``--slim`` writes the slim plant instead, which needs a Python 3.11 with exudyn, numpy and
pythonfmu in the importing process (fmus/plant/README.md).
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
    fields = asdict(sc)
    fields["source"] = Path(sc.source).name  # the file's name, not where it was exported
    return write_ssp(Path(path), sc.name, comps, cons, sc.coupling, sc.end_time_s,
                     scenario=fields)


def container_outputs(components: Sequence[Component], connections: Sequence[Connection],
                      record: Sequence[str]) -> list[str]:
    """The recorded variables the container exposes as outputs: those not coupled (a coupled
    one is the container's local variable of the same name)."""
    coupled = {c.src for c in connections}
    names = {c.name for c in components}
    return [r for r in record if r not in coupled and _split(r)[0] in names]


def export_fmu(sc: Scenario, path: Path, fmus: dict[str, Path] | None = None,
               fmi_version: int = 2, record: Sequence[str] | None = None) -> Path:
    """The scenario's system as one co-simulation FMU (FMI ``fmi_version``) at ``path``; its
    default experiment is the scenario's (0 .. end time, in grid steps)."""
    comps, cons = scenario_system(sc, fmus)
    description = (f"the closed loop of scenario {sc.name}: the controller, the Exudyn plant "
                   f"and the trajectory source ({sc.coupling}), as one FMU container")
    return container_fmu(Path(path), comps, cons, sc.coupling, fmi_version, record,
                         stop_time=sc.end_time_s, description=description)


def container_fmu(path: Path, components: Sequence[Component],
                  connections: Sequence[Connection], coupling: str = "gauss-seidel",
                  fmi_version: int = 2, record: Sequence[str] | None = None,
                  stop_time: float | None = None, description: str | None = None) -> Path:
    """An FMU container of ``components`` (FMI 2.0 CS FMUs) coupled as our master couples
    them: grid step, order, multi-rate steps and parameters (see the module doc). Every
    recorded variable is an output (:func:`finish_container`)."""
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
    held = held_inputs(components, connections)
    with tempfile.TemporaryDirectory(prefix="container-") as tmp:
        work = Path(tmp)
        for c in components:
            # the file's stem names the container's local variables: "<component>.<variable>"
            dest = work / f"{c.name}.fmu"
            if abs(c.step - h) > 1e-12 * h or held[c.name]:
                wrap(c.fmu, c.step, dest, hold=held[c.name])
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
        finish_container(work / path.name, components, record, stop_time, description,
                         connections)
        path.parent.mkdir(parents=True, exist_ok=True)
        write_file(path, lambda tmp: shutil.copyfile(work / path.name, tmp))  # whole or none
    return path


#: components whose outputs at the start are their start state's, whatever their inputs
#: (no feedthrough in Initialization Mode): the plant's measurement, pose and angles
NO_INITIAL_FEEDTHROUGH = ("plant",)


def initialization_order(components: Sequence[Component],
                         connections: Sequence[Connection]) -> list[str]:
    """The order in which the container initializes its FMUs: each one gets its inputs from
    those before it, leaves Initialization Mode and gives its outputs to those after it. The
    links into a component of :data:`NO_INITIAL_FEEDTHROUGH` make no dependency, so the
    loop controller -> plant -> controller is cut before the plant, not (as the toolbox cuts
    a loop) before its first component: the controller's first sample then sees the plant's
    start measurement, as in our master and ecos, which pass the values on in
    Initialization Mode. Between independent components, the system's order decides."""
    names = [c.name for c in components]
    before = {n: set() for n in names}
    for con in connections:
        (src, _), (dst, _) = _split(con.src), _split(con.dst)
        if src in before and dst in before and src != dst and dst not in NO_INITIAL_FEEDTHROUGH:
            before[dst].add(src)
    order: list[str] = []
    while len(order) < len(names):
        ready = [n for n in names if n not in order and before[n] <= set(order)]
        if not ready:
            raise ExportError(f"the components {sorted(set(names) - set(order))} depend on "
                              f"each other in initialization mode (a loop of links)")
        order.append(ready[0])
    return order


def held_inputs(components: Sequence[Component], connections: Sequence[Connection]
                ) -> dict[str, tuple[str, ...]]:
    """Per component, its inputs fed by a component initialized after it: the container
    sets them from its local variables, still 0, before the component leaves Initialization
    Mode; the multi-rate adapter holds them until the first step (the plant's joint targets)."""
    order = initialization_order(components, connections)
    held: dict[str, list[str]] = {c.name: [] for c in components}
    for con in connections:
        (src, _), (dst, var) = _split(con.src), _split(con.dst)
        if src in held and dst in held and order.index(src) > order.index(dst):
            held[dst].append(var)
    return {name: tuple(v) for name, v in held.items()}


def _set_initialization_order(txt: str, order: Sequence[str]) -> str:
    """container.txt with its initialization order line replaced by ``order`` (names)."""
    lines = txt.split("\n")
    head = lines.index("# NB of embedded FMU's")
    at = lines.index("# Initialization order of the embedded FMU's")
    n = sum(map(int, lines[head + 1].split()))  # co-simulation and model-exchange FMUs
    # each FMU: "<file> <FMI version> <event mode>", its identifier, its GUID
    files = [ln.split()[0] for ln in lines[head + 2:head + 2 + 3 * n:3]]
    rank = {Path(f).stem: i for i, f in enumerate(files)}
    if sorted(rank) != sorted(order):
        raise ExportError(f"the container lists the FMUs {files}, not {list(order)}")
    lines[at + 1] = " ".join(str(rank[n]) for n in order)
    return "\n".join(lines)


def finish_container(fmu: Path, components: Sequence[Component], record: Sequence[str],
                     stop_time: float | None = None, description: str | None = None,
                     connections: Sequence[Connection] = ()) -> None:
    """The container's model description completed, in place:

    * every recorded variable an output, the coupled ones too (the container declares them
      local: a host that records outputs, Simulink or fmpy by default, would not show the
      internal forces or the joint targets), with their initial unknowns;
    * the unit of each variable that has one in its component's FMU, with the definitions;
    * the default experiment's stop time ``stop_time`` (the scenario's), a description;
    * nothing of the machine or the moment: no generation time, no user name as author,
      the GUID (instantiation token) a hash of the rest, every zip entry at a fixed time;
    * with ``connections``, the initialization order of :func:`initialization_order`.
    """
    import hashlib
    import uuid
    import zipfile

    from fmpy import read_model_description
    from lxml import etree

    from fmus.buildtools import zip_entry
    from fmus.plant.build import add_units

    units = {}
    for c in components:
        for v in read_model_description(str(c.fmu)).modelVariables:
            if getattr(v, "unit", None):
                units[f"{c.name}.{v.name}"] = v.unit
    with zipfile.ZipFile(fmu) as z:
        entries = {n: z.read(n) for n in z.namelist()}
    if connections:
        txt = "resources/container.txt"
        entries[txt] = _set_initialization_order(
            entries[txt].decode(), initialization_order(components, connections)).encode()
    root = etree.fromstring(entries["modelDescription.xml"])
    v2 = root.get("fmiVersion") == "2.0"
    variables = list(root.find("ModelVariables"))
    wanted = set(record)
    exposed = []  # FMI 2.0: 1-based indices; 3.0: value references
    for k, el in enumerate(variables):
        name = el.get("name")
        if name in wanted and el.get("causality") == "local":
            el.set("causality", "output")
            exposed.append(str(k + 1) if v2 else el.get("valueReference"))
    structure = root.find("ModelStructure")
    if v2:
        for tag in ("Outputs", "InitialUnknowns"):
            block = structure.find(tag)
            if block is None:
                block = etree.SubElement(structure, tag)
            have = [u.get("index") for u in block] + exposed
            for u in list(block):
                block.remove(u)
            for index in sorted(set(have), key=int):
                etree.SubElement(block, "Unknown", index=index)
    else:
        outs = [e for e in structure if e.tag == "Output"]
        inits = [e for e in structure if e.tag == "InitialUnknown"]
        for vr in exposed:
            out = etree.Element("Output", valueReference=vr)
            (outs[-1].addnext(out) if outs else structure.insert(0, out))
            outs.append(out)
            init = etree.Element("InitialUnknown", valueReference=vr)
            (inits[-1].addnext(init) if inits else structure.append(init))
            inits.append(init)
    add_units(root, units)
    experiment = root.find("DefaultExperiment")
    if stop_time is not None and experiment is not None:
        experiment.set("stopTime", repr(float(stop_time)))
    root.attrib.pop("generationDateAndTime", None)
    root.set("author", "redundant-pm-cosim")
    if description:
        root.set("description", description)
    key = "guid" if v2 else "instantiationToken"
    root.set(key, "")
    digest = hashlib.sha256(etree.tostring(root))
    for name in sorted(entries):
        if name != "modelDescription.xml":
            digest.update(name.encode() + entries[name])
    root.set(key, "{" + str(uuid.UUID(digest.hexdigest()[:32])) + "}")
    entries["modelDescription.xml"] = etree.tostring(root, xml_declaration=True,
                                                     encoding="UTF-8")
    tmp = fmu.with_suffix(".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for name in sorted(entries):
            z.writestr(zip_entry(name, name.endswith("/bin/python3")), entries[name])
    tmp.replace(fmu)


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
           fmi_version: int = 2, fmus: dict[str, Path] | None = None,
           slim: bool = False) -> list[Path]:
    """Write the package and/or the single FMU of a scenario (a single scenario, not a
    family); returns the files written. The plant in them is the self-contained plant FMU
    (fmus/plant/standalone: it carries its Python, any FMI host on Linux x86_64 runs it);
    ``slim`` keeps the slim one of ``fmus`` (0.4 MB instead of 38 MB; the importing process
    must provide Python 3.11 with exudyn, numpy and pythonfmu: fmus/plant/README.md)."""
    from ..engine.run import ensure_fmus

    if sc.family:
        raise ExportError(f"scenario {sc.name!r} is a family of {len(sc.family)} runs; export "
                         f"one of them (a file with one k_i_n_per_mm)")
    fmus = dict(fmus or ensure_fmus())
    if not slim:
        from fmus.plant.standalone.build import ensure_standalone_plant_fmu

        fmus["plant"] = ensure_standalone_plant_fmu()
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
