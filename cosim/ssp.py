"""The coupled system as an SSP 1.0 package: a handoff file other tools can open.

``write_ssp`` puts the FMUs under ``resources/`` and writes ``SystemStructure.ssd`` with
the components, their connected connectors, the connections, the external inputs as system
connectors and the parameter values as one system-level ParameterSet (names
``component.variable``, the SSP convention fmpy's SSP simulation applies). Two things SSP 1.0
has no element for travel in annotations of type :data:`ANNOTATION`: each component's
communication step and the coupling order. ``read_ssp`` reads such a package back into the
:class:`~cosim.master.Master`'s terms; the file validates against the SSP 1.0 schema.
"""

from __future__ import annotations

import shutil
import tempfile
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from lxml import etree

from .master import INPUTS, Component, Connection, _split

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "rpc": "https://github.com/redundant-pm-cosim/ssp-annotations",
}
ANNOTATION = "org.redundant-pm-cosim.cosim"


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _sub(parent, prefix: str, tag: str, **attrib):
    return etree.SubElement(parent, _q(prefix, tag), {k: str(v) for k, v in attrib.items()})


def _type_tag(var) -> str:
    return {"Float64": "Real", "Float32": "Real", "Int32": "Integer"}.get(var.type, var.type)


def _value_element(parent, value):
    if isinstance(value, bool):
        _sub(parent, "ssv", "Boolean", value=str(value).lower())
    elif isinstance(value, int | np.integer):
        _sub(parent, "ssv", "Integer", value=int(value))
    elif isinstance(value, float | np.floating):
        _sub(parent, "ssv", "Real", value=repr(float(value)))
    else:
        _sub(parent, "ssv", "String", value=value)


def _annotate(parent, **values) -> None:
    ann = _sub(_sub(parent, "ssd", "Annotations"), "ssc", "Annotation", type=ANNOTATION)
    _sub(ann, "rpc", "Settings", **values)


@dataclass(frozen=True)
class SspSystem:
    name: str
    components: list[Component]
    connections: list[Connection]
    inputs: list[str]  # names of the system's input connectors
    coupling: str
    stop_time: float


def write_ssp(path: Path, name: str, components: Sequence[Component],
              connections: Sequence[Connection], coupling: str = "jacobi",
              stop_time: float = 1.0) -> Path:
    """Write the system (FMUs included) as an SSP 1.0 package at ``path``."""
    from fmpy import read_model_description

    path = Path(path)
    mds = {c.name: read_model_description(str(c.fmu)) for c in components}
    variables = {n: {v.name: v for v in md.modelVariables} for n, md in mds.items()}
    root = etree.Element(_q("ssd", "SystemStructureDescription"), nsmap=NS,
                         version="1.0", name=name)
    system = _sub(root, "ssd", "System", name=name)
    inputs = sorted({_split(c.src)[1] for c in connections if _split(c.src)[0] == INPUTS})
    if inputs:
        cons = _sub(system, "ssd", "Connectors")
        for var in inputs:
            _sub(_sub(cons, "ssd", "Connector", name=var, kind="input"), "ssc", "Real")
    params = _sub(_sub(system, "ssd", "ParameterBindings"), "ssd", "ParameterBinding")
    pset = _sub(_sub(params, "ssd", "ParameterValues"), "ssv", "ParameterSet",
                version="1.0", name="parameters")
    plist = _sub(pset, "ssv", "Parameters")
    for c in components:
        for var, value in c.parameters.items():
            _value_element(_sub(plist, "ssv", "Parameter", name=f"{c.name}.{var}"), value)
    elements = _sub(system, "ssd", "Elements")
    for c in components:
        ce = _sub(elements, "ssd", "Component", name=c.name, source=f"resources/{c.name}.fmu",
                  type="application/x-fmu-sharedlibrary")
        used = [(_split(x.dst)[1], "input") for x in connections if _split(x.dst)[0] == c.name]
        used += [(_split(x.src)[1], "output") for x in connections if _split(x.src)[0] == c.name]
        if used:
            cons = _sub(ce, "ssd", "Connectors")
            for var, kind in dict.fromkeys(used):
                _sub(_sub(cons, "ssd", "Connector", name=var, kind=kind), "ssc",
                     _type_tag(variables[c.name][var]))
        _annotate(ce, step=repr(float(c.step)))
    links = _sub(system, "ssd", "Connections")
    for x in connections:
        (se, sc), (ee, ec) = _split(x.src), _split(x.dst)
        attrs = {"startConnector": sc, "endElement": ee, "endConnector": ec}
        if se != INPUTS:
            attrs = {"startElement": se, **attrs}
        _sub(links, "ssd", "Connection", **attrs)
    experiment = _sub(root, "ssd", "DefaultExperiment", startTime="0.0", stopTime=repr(stop_time))
    _annotate(experiment, coupling=coupling)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
        zf.writestr("SystemStructure.ssd", etree.tostring(root, pretty_print=True,
                                                          xml_declaration=True,
                                                          encoding="UTF-8"))
        for c in components:
            zf.write(c.fmu, f"resources/{c.name}.fmu")
    return path


def _parse_value(p) -> float | int | bool | str:
    for tag, conv in (("Real", float), ("Integer", int),
                      ("Boolean", lambda s: s.strip().lower() in ("true", "1")), ("String", str)):
        el = p.find(f"ssv:{tag}", NS)
        if el is not None:
            return conv(el.get("value"))
    raise ValueError(f"parameter {p.get('name')!r} has no supported value element")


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
    for p in system.findall(".//ssd:ParameterBindings//ssv:Parameter", NS):
        comp, var = _split(p.get("name"))
        params.setdefault(comp, {})[var] = _parse_value(p)
    components = []
    for ce in system.findall("ssd:Elements/ssd:Component", NS):
        settings = ce.find(f"ssd:Annotations/ssc:Annotation[@type='{ANNOTATION}']/rpc:Settings",
                           NS)
        if settings is None:
            raise ValueError(f"component {ce.get('name')!r} lacks the {ANNOTATION} annotation "
                             f"with its communication step")
        components.append(Component(ce.get("name"), out / ce.get("source"),
                                    float(settings.get("step")),
                                    params.get(ce.get("name"), {})))
    connections = [Connection(f"{c.get('startElement') or INPUTS}.{c.get('startConnector')}",
                              f"{c.get('endElement')}.{c.get('endConnector')}")
                   for c in system.findall("ssd:Connections/ssd:Connection", NS)]
    inputs = [c.get("name") for c in system.findall("ssd:Connectors/ssd:Connector", NS)
              if c.get("kind") == "input"]
    exp = root.find("ssd:DefaultExperiment", NS)
    settings = exp.find(f"ssd:Annotations/ssc:Annotation[@type='{ANNOTATION}']/rpc:Settings", NS)
    return SspSystem(system.get("name"), components, connections, inputs,
                     settings.get("coupling"), float(exp.get("stopTime")))


def ssp_parameter_set(path: Path):
    """The package's ParameterSet as fmpy's SSP simulation takes it (``parameter_set=``).

    Values are converted to their types: fmpy's ``set_value`` turns a Boolean into
    ``value != 0.0``, which is true for every string, so "false" would arrive as true.
    """
    from fmpy.ssp.ssd import read_ssd

    pset = read_ssd(str(path)).system.parameterBindings[0].parameterValues[0]
    conv = {"Real": float, "Integer": int,
            "Boolean": lambda v: str(v).strip().lower() in ("true", "1")}
    for par in pset.parameters:
        par.value = conv.get(par.type, str)(par.value)
    return pset


def cleanup(system: SspSystem) -> None:
    """Remove the folder :func:`read_ssp` extracted the FMUs into."""
    if system.components:
        shutil.rmtree(Path(system.components[0].fmu).parent.parent, ignore_errors=True)


__all__ = ["ANNOTATION", "SspSystem", "cleanup", "read_ssp", "ssp_parameter_set", "write_ssp"]
