"""The coupled system as an SSP 1.0 package: a handoff file other engines run.

``write_ssp`` puts the FMUs under ``resources/`` and writes ``SystemStructure.ssd``:

* the components in the coupling order, each with its connected connectors and its own
  ``ParameterBindings`` (a ParameterSet named :data:`PARAMETER_SET`, variable names as in the
  FMU): ecos applies those (``--parameterSet scenario``), not a system-level set;
* the connections; a system that still takes external inputs (the master's ``inputs``
  pseudo-component) gets them as system input connectors;
* what SSP 1.0 has no element for, in annotations:
  - :data:`ANNOTATION` (ours): each component's communication step, and on the default
    experiment the coupling order, the initial values and the scenario (for the metrics);
  - ``com.opensimulationplatform``: ``<osp:StepSizeHint value=.../>`` per component, the step
    OSP engines (ecos, libcosim) take for a multi-rate run;
  - ``org.openmodelica``: OMSimulator's simulation information, the fixed-step master with
    the grid step on the system and the result file on the default experiment;
* the default experiment (start and stop time).

``read_ssp`` reads such a package back into the :class:`~cosim.engine.master.Master`'s terms (the
file validates against the SSP 1.0 schema); packages with a system-level ParameterSet
(``component.variable`` names, as written before) are read too.
"""

from __future__ import annotations

import json
import math
import shutil
import tempfile
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from lxml import etree

from ..engine.master import INPUTS, Component, Connection, _split

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "rpc": "https://github.com/redundant-pm-cosim/ssp-annotations",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
    "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
}
ANNOTATION = "org.redundant-pm-cosim.cosim"
OSP_ANNOTATION = "com.opensimulationplatform"
OMS_ANNOTATION = "org.openmodelica"
#: the name of every component's ParameterSet (ecos: ``--parameterSet scenario``)
PARAMETER_SET = "scenario"


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _sub(parent, prefix: str, tag: str, **attrib):
    return etree.SubElement(parent, _q(prefix, tag), {k: str(v) for k, v in attrib.items()})


def _type_tag(var) -> str:
    return {"Float64": "Real", "Float32": "Real", "Int32": "Integer"}.get(var.type, var.type)


def _value_element(parent, value):
    if isinstance(value, bool | np.bool_):
        _sub(parent, "ssv", "Boolean", value=str(bool(value)).lower())
    elif isinstance(value, int | np.integer):
        _sub(parent, "ssv", "Integer", value=int(value))
    elif isinstance(value, float | np.floating):
        _sub(parent, "ssv", "Real", value=repr(float(value)))
    else:
        _sub(parent, "ssv", "String", value=value)


def _annotation(annotations, kind: str):
    return _sub(annotations, "ssc", "Annotation", type=kind)


def _parameter_bindings(parent, values: dict) -> None:
    binding = _sub(_sub(parent, "ssd", "ParameterBindings"), "ssd", "ParameterBinding")
    pset = _sub(_sub(binding, "ssd", "ParameterValues"), "ssv", "ParameterSet",
                version="1.0", name=PARAMETER_SET)
    plist = _sub(pset, "ssv", "Parameters")
    for var, value in values.items():
        _value_element(_sub(plist, "ssv", "Parameter", name=var), value)


@dataclass(frozen=True)
class SspSystem:
    name: str
    components: list[Component]
    connections: list[Connection]
    inputs: list[str]  # names of the system's input connectors
    coupling: str
    stop_time: float
    initial: str = "fmu"  # the connections' initial values (Master's ``initial``)
    scenario: dict | None = None  # the scenario the package was exported from, if any


def grid_step(components: Sequence[Component]) -> float:
    """The master's grid step: the smallest communication step."""
    return min(c.step for c in components)


def write_ssp(path: Path, name: str, components: Sequence[Component],
              connections: Sequence[Connection], coupling: str = "jacobi",
              stop_time: float = 1.0, initial: str = "fmu", scenario: dict | None = None
              ) -> Path:
    """Write the system (FMUs included) as an SSP 1.0 package at ``path``; ``scenario`` (the
    fields of the scenario it comes from) travels in our annotation, for the run's metrics."""
    from fmpy import read_model_description

    path = Path(path)
    mds = {c.name: read_model_description(str(c.fmu)) for c in components}
    variables = {n: {v.name: v for v in md.modelVariables} for n, md in mds.items()}
    for c in components:
        unknown = sorted(set(c.parameters) - set(variables[c.name]))
        if unknown:
            raise ValueError(f"component {c.name!r}: {Path(c.fmu).name} has no variable "
                             f"{', '.join(map(repr, unknown))}")
    root = etree.Element(_q("ssd", "SystemStructureDescription"), nsmap=NS,
                         version="1.0", name=name)
    system = _sub(root, "ssd", "System", name=name)
    inputs = sorted({_split(c.src)[1] for c in connections if _split(c.src)[0] == INPUTS})
    if inputs:
        cons = _sub(system, "ssd", "Connectors")
        for var in inputs:
            _sub(_sub(cons, "ssd", "Connector", name=var, kind="input"), "ssc", "Real")
    elements = _sub(system, "ssd", "Elements")
    for c in components:
        ce = _sub(elements, "ssd", "Component", name=c.name, source=f"resources/{c.name}.fmu",
                  type="application/x-fmu-sharedlibrary")
        used = [(_split(x.dst)[1], "input") for x in connections if _split(x.dst)[0] == c.name]
        used += [(_split(x.src)[1], "output") for x in connections if _split(x.src)[0] == c.name]
        if used:
            cons = _sub(ce, "ssd", "Connectors")
            for var, kind in dict.fromkeys(used):
                v = variables[c.name][var]
                kind = "parameter" if v.causality == "parameter" else kind
                _sub(_sub(cons, "ssd", "Connector", name=var, kind=kind), "ssc", _type_tag(v))
        if c.parameters:
            _parameter_bindings(ce, dict(c.parameters))
        annotations = _sub(ce, "ssd", "Annotations")
        _sub(_annotation(annotations, ANNOTATION), "rpc", "Settings", step=repr(float(c.step)))
        _sub(_annotation(annotations, OSP_ANNOTATION), "osp", "StepSizeHint",
             value=repr(float(c.step)))
    links = _sub(system, "ssd", "Connections")
    for x in connections:
        (se, sc), (ee, ec) = _split(x.src), _split(x.dst)
        attrs = {"startConnector": sc, "endElement": ee, "endConnector": ec}
        if se != INPUTS:
            attrs = {"startElement": se, **attrs}
        _sub(links, "ssd", "Connection", **attrs)
    oms = _sub(_annotation(_sub(system, "ssd", "Annotations"), OMS_ANNOTATION), "oms",
               "Annotations")
    _sub(_sub(oms, "oms", "SimulationInformation"), "oms", "FixedStepMaster",
         description="oms-ma", stepSize=repr(grid_step(components)))
    experiment = _sub(root, "ssd", "DefaultExperiment", startTime="0.0",
                      stopTime=repr(float(stop_time)))
    annotations = _sub(experiment, "ssd", "Annotations")
    settings = {"coupling": coupling, "initial": initial}
    if scenario is not None:
        settings["scenario"] = json.dumps(scenario, sort_keys=True, default=float)
    _sub(_annotation(annotations, ANNOTATION), "rpc", "Settings", **settings)
    oms = _sub(_annotation(annotations, OMS_ANNOTATION), "oms", "Annotations")
    _sub(oms, "oms", "SimulationInformation", resultFile=f"{name}_res.csv",
         loggingInterval="0.0", bufferSize="10")
    from fmus.buildtools import zip_entry  # fixed times: the same system, the same bytes

    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr(zip_entry("SystemStructure.ssd"),
                    etree.tostring(root, pretty_print=True, xml_declaration=True,
                                   encoding="UTF-8"))
        for c in components:
            zf.writestr(zip_entry(f"resources/{c.name}.fmu"), Path(c.fmu).read_bytes())
    return path


def _parse_value(p) -> float | int | bool | str:
    for tag, conv in (("Real", float), ("Integer", int),
                      ("Boolean", lambda s: s.strip().lower() in ("true", "1")), ("String", str)):
        el = p.find(f"ssv:{tag}", NS)
        if el is not None:
            return conv(el.get("value"))
    raise ValueError(f"parameter {p.get('name')!r} has no supported value element")


def _settings(element):
    return element.find(f"ssd:Annotations/ssc:Annotation[@type='{ANNOTATION}']/rpc:Settings",
                        NS)


def _step(ce) -> float:
    """A component's step: ours, else the OSP step-size hint."""
    settings = _settings(ce)
    if settings is not None:
        return float(settings.get("step"))
    hint = ce.find(f"ssd:Annotations/ssc:Annotation[@type='{OSP_ANNOTATION}']/osp:StepSizeHint",
                   NS)
    if hint is not None:
        return float(hint.get("value"))
    raise ValueError(f"component {ce.get('name')!r} has no communication step: neither the "
                     f"{ANNOTATION} nor the {OSP_ANNOTATION} step-size annotation")


def read_ssp(path: Path, extract_to: Path | None = None) -> SspSystem:
    """Read a package written by :func:`write_ssp` (validated against the SSP 1.0 schema)."""
    from fmpy.ssp.ssd import read_ssd

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"SSP package {path} does not exist")
    read_ssd(str(path), validate=True)  # fmpy's schema check: raises naming line and column
    out = Path(extract_to or tempfile.mkdtemp(prefix="ssp_"))
    with zipfile.ZipFile(path) as zf:
        root = etree.fromstring(zf.read("SystemStructure.ssd"))
        zf.extractall(out)
    system = root.find("ssd:System", NS)
    params: dict[str, dict[str, object]] = {}
    for p in system.findall("ssd:ParameterBindings//ssv:Parameter", NS):  # older packages
        comp, var = _split(p.get("name"))
        params.setdefault(comp, {})[var] = _parse_value(p)
    components = []
    for ce in system.findall("ssd:Elements/ssd:Component", NS):
        name = ce.get("name")
        own = {p.get("name"): _parse_value(p)
               for p in ce.findall("ssd:ParameterBindings//ssv:Parameter", NS)}
        components.append(Component(name, out / ce.get("source"), _step(ce),
                                    {**params.get(name, {}), **own}))
    connections = [Connection(f"{c.get('startElement') or INPUTS}.{c.get('startConnector')}",
                              f"{c.get('endElement')}.{c.get('endConnector')}")
                   for c in system.findall("ssd:Connections/ssd:Connection", NS)]
    inputs = [c.get("name") for c in system.findall("ssd:Connectors/ssd:Connector", NS)
              if c.get("kind") == "input"]
    exp = root.find("ssd:DefaultExperiment", NS)
    settings = _settings(exp) if exp is not None else None
    stop = float(exp.get("stopTime")) if exp is not None and exp.get("stopTime") else math.nan
    get = settings.get if settings is not None else (lambda key: None)
    scenario = json.loads(get("scenario")) if get("scenario") else None
    return SspSystem(system.get("name"), components, connections, inputs,
                     get("coupling") or "jacobi", stop, get("initial") or "fmu", scenario)


def ssp_parameter_set(path: Path):
    """The package's parameters as one ParameterSet for fmpy's SSP simulation
    (``parameter_set=``): the components' own sets, named ``component.variable``.

    Values are converted to their types: fmpy's ``set_value`` turns a Boolean into
    ``value != 0.0``, which is true for every string, so "false" would arrive as true.
    """
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    ssd = read_ssd(str(path))
    conv = {"Real": float, "Integer": int,
            "Boolean": lambda v: str(v).strip().lower() in ("true", "1")}
    out = ParameterSet(name=PARAMETER_SET)
    for binding in ssd.system.parameterBindings:  # older packages: names already prefixed
        for pset in binding.parameterValues:
            for par in pset.parameters:
                out.parameters.append(_typed(Parameter(name=par.name), par, conv))
    for comp in ssd.system.elements:
        for binding in getattr(comp, "parameterBindings", []):
            for pset in binding.parameterValues:
                for par in pset.parameters:
                    out.parameters.append(_typed(Parameter(name=f"{comp.name}.{par.name}"),
                                                 par, conv))
    return out


def _typed(new, par, conv):
    new.type, new.value = par.type, conv.get(par.type, str)(par.value)
    return new


def cleanup(system: SspSystem) -> None:
    """Remove the folder :func:`read_ssp` extracted the FMUs into."""
    if system.components:
        shutil.rmtree(Path(system.components[0].fmu).parent.parent, ignore_errors=True)


__all__ = ["ANNOTATION", "NS", "OMS_ANNOTATION", "OSP_ANNOTATION", "PARAMETER_SET",
           "SspSystem", "cleanup", "grid_step", "read_ssp", "ssp_parameter_set", "write_ssp"]
