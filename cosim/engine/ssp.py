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
(``component.variable`` names, as written before) are read too. A package from elsewhere is
checked before anything runs (:func:`check_package`, :mod:`cosim.engine.validate`): what the master
would get wrong or ignore is refused in one line naming the package, the element and what is
allowed, and only the components' FMUs are extracted.
"""

from __future__ import annotations

import json
import re
import shutil
import tempfile
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from lxml import etree

from .atomic import write_file
from .master import INPUTS, Component, Connection, _split
from .validate import (
    FMU_TYPE,
    SSD,
    VALUE_TYPES,
    PackageError,
    check_fmu,
    extract_entries,
    fmu_variable,
    one_line,
    open_package,
    parse_value,
    schema_check,
    source_entry,
    where_in_ssd,
)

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
    folder: Path | None = None  # where read_ssp extracted the FMUs


def grid_step(components: Sequence[Component]) -> float:
    """The master's grid step: the smallest communication step."""
    return min(c.step for c in components)


def write_ssp(path: Path, name: str, components: Sequence[Component],
              connections: Sequence[Connection], coupling: str = "jacobi",
              stop_time: float = 1.0, initial: str = "fmu", scenario: dict | None = None
              ) -> Path:
    """Write the system (FMUs included) as an SSP 1.0 package at ``path``; ``scenario`` (the
    fields of the scenario it comes from) travels in our annotation, for the run's metrics."""
    path = Path(path)
    mds = {c.name: check_fmu(c.fmu, f"component {c.name!r}: FMU {c.fmu}") for c in components}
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
    def write(tmp):  # under a temporary name until whole: a full disk leaves no half package
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
            zf.writestr("SystemStructure.ssd", etree.tostring(root, pretty_print=True,
                                                              xml_declaration=True,
                                                              encoding="UTF-8"))
            for c in components:
                zf.write(c.fmu, f"resources/{c.name}.fmu")

    return write_file(path, write)


def _parse_value(p, where: str = "") -> float | int | bool | str:
    """The typed value of an ``ssv:Parameter``: exactly one of Real, Integer, Boolean, String,
    its text of that type (PackageError naming the parameter and the value otherwise)."""
    where = where or f"parameter {p.get('name')!r}"
    values = [el for el in p if isinstance(el.tag, str) and etree.QName(el).namespace == NS["ssv"]]
    tags = [etree.QName(el).localname for el in values]
    if len(values) != 1 or tags[0] not in VALUE_TYPES:
        raise PackageError(f"{where}: value elements {tags or 'none'}; allowed exactly one of "
                           f"{', '.join(f'ssv:{t}' for t in VALUE_TYPES)}")
    return parse_value(tags[0], values[0].get("value"), where)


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
    """Read a package written by :func:`write_ssp` (or by another tool, of the same shape),
    checked before anything runs (:func:`check_package`): PackageError, one line naming the
    package, the entry or element and what is allowed. Only the components' FMUs are
    extracted, into ``extract_to`` (default: a new temporary folder)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"SSP package {path} does not exist")
    root, names = open_package(path)
    system, sources = check_package(root, names, path)
    out = Path(extract_to or tempfile.mkdtemp(prefix="ssp_"))
    try:
        extract_entries(path, set(sources.values()), out)
        back = _system_of(root, system, sources, out)
        _check_against_fmus(back, sources, path, out)
    except BaseException:
        if extract_to is None:
            shutil.rmtree(out, ignore_errors=True)
        raise
    return back


def _system_of(root, system, sources, out: Path) -> SspSystem:
    """The SspSystem of a checked SSD whose FMUs are extracted in ``out``."""
    params: dict[str, dict[str, object]] = {}
    for p in system.findall("ssd:ParameterBindings//ssv:Parameter", NS):  # older packages
        comp, var = _split(p.get("name"))
        params.setdefault(comp, {})[var] = _parse_value(p)
    components = []
    for ce in system.findall("ssd:Elements/ssd:Component", NS):
        name = ce.get("name")
        own = {p.get("name"): _parse_value(p)
               for p in ce.findall("ssd:ParameterBindings//ssv:Parameter", NS)}
        components.append(Component(name, out / sources[name], _step(ce),
                                    {**params.get(name, {}), **own}))
    connections = [Connection(f"{c.get('startElement') or INPUTS}.{c.get('startConnector')}",
                              f"{c.get('endElement')}.{c.get('endConnector')}")
                   for c in system.findall("ssd:Connections/ssd:Connection", NS)]
    inputs = [c.get("name") for c in system.findall("ssd:Connectors/ssd:Connector", NS)
              if c.get("kind") == "input"]
    exp = root.find("ssd:DefaultExperiment", NS)
    settings = _settings(exp) if exp is not None else None
    stop = float(exp.get("stopTime"))
    get = settings.get if settings is not None else (lambda key: None)
    scenario = json.loads(get("scenario")) if get("scenario") else None
    return SspSystem(system.get("name"), components, connections, inputs,
                     get("coupling") or "jacobi", stop, get("initial") or "fmu", scenario,
                     out)


#: what the system's name may be (it names the results folder, as a scenario's name does)
_SYSTEM_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
#: what a component's name may be ("." separates it from the variable in references)
_COMPONENT_NAME = re.compile(r"^[^.\s/\\]+$")
_NUMBER = re.compile(r"^\s*[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?\s*$")
#: parts of SSP 1.0 this reader does not run: refused by name rather than silently ignored
_UNSUPPORTED = {"ssd:Elements/ssd:System": "a nested system",
                "ssd:Elements/ssd:SignalDictionaryReference": "a signal dictionary reference",
                "ssd:SignalDictionaries": "signal dictionaries",
                ".//ssd:ParameterMapping": "a parameter mapping"}
_ALLOWED_HERE = "allowed: components (FMUs) with inline ParameterValues, and connections"


def check_package(root, names: set[str], path: Path):
    """Check a package's parsed SSD before anything is extracted or run; returns (the System
    element, component name -> its FMU entry). Every failure is a PackageError naming the
    package, the element (and its line) and what is allowed."""
    if root.tag != _q("ssd", "SystemStructureDescription"):
        raise PackageError(f"SSP package {path}: {SSD} has root element "
                           f"{etree.QName(root).localname!r} in namespace "
                           f"{etree.QName(root).namespace!r}; allowed: SSP 1.0's "
                           f"SystemStructureDescription ({NS['ssd']})")
    if root.get("version") != "1.0":
        raise PackageError(where_in_ssd(path, root, f"version {root.get('version')!r}; "
                                                    f"allowed '1.0' (SSP 1.0)"))
    system = root.find("ssd:System", NS)
    if system is None:
        raise PackageError(where_in_ssd(path, root, "no System element"))
    if not _SYSTEM_NAME.match(system.get("name") or ""):
        raise PackageError(where_in_ssd(path, system, f"system name {system.get('name')!r}; "
                                        f"allowed letters, digits, '_', '-' and '.', not "
                                        f"starting with '.' (it names the results folder)"))
    for xpath, what in _UNSUPPORTED.items():
        el = system.find(xpath, NS)
        if el is not None:
            raise PackageError(where_in_ssd(path, el, f"{what} is not supported; "
                                                      f"{_ALLOWED_HERE}"))
    sources, steps = {}, {}
    for ce in system.findall("ssd:Elements/ssd:Component", NS):
        name, where = _checked_component(ce, sources, path)
        sources[name] = source_entry(ce.get("source"), names, where)
        steps[name] = _checked_step(ce, where)
        _checked_parameters(ce, where, path)
    if not sources:
        raise PackageError(where_in_ssd(path, system, "the system has no component; "
                                        + _ALLOWED_HERE))
    for p in system.findall("ssd:ParameterBindings//ssv:Parameter", NS):  # older packages
        comp, _, var = (p.get("name") or "").partition(".")
        where = where_in_ssd(path, p, f"system parameter {p.get('name')!r}")
        if comp not in sources or not var:
            raise PackageError(f"{where}: allowed names 'component.variable' of the "
                               f"components {sorted(sources)}")
        _parse_value(p, where)
    _checked_bindings(system, path, "the system")
    _checked_connections(system, sources, path)
    _checked_experiment(root, steps, path)
    schema_check(root, path)
    return system, sources


def _checked_component(ce, seen, path: Path) -> tuple[str, str]:
    name = ce.get("name") or ""
    where = where_in_ssd(path, ce, f"component {name!r}")
    if not _COMPONENT_NAME.match(name) or name == INPUTS or name in seen:
        raise PackageError(f"{where}: the name must be unique, not {INPUTS!r}, and without "
                           f"'.' or spaces")
    if ce.get("type") not in (None, FMU_TYPE):
        raise PackageError(f"{where}: type {ce.get('type')!r}; allowed {FMU_TYPE!r} (an FMU)")
    if ce.get("implementation") not in (None, "any", "CoSimulation"):
        raise PackageError(f"{where}: implementation {ce.get('implementation')!r}; allowed "
                           f"'CoSimulation' (or none)")
    _checked_bindings(ce, path, f"component {name!r}")
    return name, where


def _checked_bindings(element, path: Path, owner: str) -> None:
    for b in element.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
        for attr in ("source", "prefix"):
            if b.get(attr) is not None:
                raise PackageError(where_in_ssd(path, b, f"{owner}: ParameterBinding {attr}="
                                   f"{b.get(attr)!r} is not supported; allowed: the "
                                   f"parameters inline (ParameterValues/ParameterSet)"))


def _checked_step(ce, where: str) -> float:
    settings = _settings(ce)
    hint = ce.find(f"ssd:Annotations/ssc:Annotation[@type='{OSP_ANNOTATION}']/osp:StepSizeHint",
                   NS)
    text = settings.get("step") if settings is not None else \
        hint.get("value") if hint is not None else None
    if text is None:
        raise PackageError(f"{where} has no communication step; allowed: the {ANNOTATION} "
                           f"annotation's step or the {OSP_ANNOTATION} StepSizeHint value")
    if not _NUMBER.match(text) or not float(text) > 0:
        raise PackageError(f"{where}: communication step {text!r}; allowed a positive number "
                           f"of seconds")
    return float(text)


def _checked_parameters(ce, where: str, path: Path) -> None:
    seen = set()
    for p in ce.findall("ssd:ParameterBindings//ssv:Parameter", NS):
        name = p.get("name")
        label = where_in_ssd(path, p, f"component {ce.get('name')!r} parameter {name!r}")
        if not name or name in seen:
            raise PackageError(f"{label}: a parameter needs a name, given once")
        seen.add(name)
        _parse_value(p, label)


def _checked_connections(system, sources, path: Path) -> None:
    inputs = {c.get("name") for c in system.findall("ssd:Connectors/ssd:Connector", NS)
              if c.get("kind") == "input"}
    connectors = {ce.get("name"): {x.get("name") for x in ce.findall(
        "ssd:Connectors/ssd:Connector", NS)} for ce in system.findall(
        "ssd:Elements/ssd:Component", NS)}  # no XPath built from the package's names
    fed = set()
    for c in system.findall("ssd:Connections/ssd:Connection", NS):
        ends = [(c.get("startElement"), c.get("startConnector"), "start"),
                (c.get("endElement"), c.get("endConnector"), "end")]
        label = where_in_ssd(path, c, "connection " + " -> ".join(
            f"{e or '<system>'}.{n}" for e, n, _ in ends))
        for el, conn, side in ends:
            if el is None:
                if side == "end" or conn not in inputs:
                    raise PackageError(f"{label}: the system's {side} connector {conn!r} is "
                                       f"not one of its input connectors {sorted(inputs)}; "
                                       f"allowed: connections between components, or from "
                                       f"a system input")
            elif el not in sources:
                raise PackageError(f"{label}: {side}Element {el!r} is no component; the "
                                   f"components: {sorted(sources)}")
            else:
                if conn not in connectors[el]:
                    raise PackageError(f"{label}: component {el!r} declares no connector "
                                       f"{conn!r} (allowed: its Connectors)")
        extra = [etree.QName(x).localname for x in c if isinstance(x.tag, str)
                 and etree.QName(x).localname not in ("Annotations", "ConnectionGeometry")]
        if extra:
            raise PackageError(f"{label}: {extra[0]} is not supported (it would be ignored); "
                               f"allowed: plain connections")
        dst = (c.get("endElement"), c.get("endConnector"))
        if dst in fed:
            raise PackageError(f"{label}: {dst[0]}.{dst[1]} is fed by a second connection; "
                               f"allowed one per input")
        fed.add(dst)


def _checked_experiment(root, steps: dict[str, float], path: Path) -> None:
    from .master import COUPLINGS, _grid

    exp = root.find("ssd:DefaultExperiment", NS)
    if exp is None or exp.get("stopTime") is None:
        raise PackageError(where_in_ssd(path, root if exp is None else exp, "no "
                           "DefaultExperiment stopTime; allowed: a positive number of seconds"))
    where = where_in_ssd(path, exp, "DefaultExperiment")
    stop = exp.get("stopTime")
    if not _NUMBER.match(stop) or not float(stop) > 0:
        raise PackageError(f"{where}: stopTime {stop!r}; allowed a positive number of seconds")
    start = exp.get("startTime", "0")
    if not _NUMBER.match(start) or float(start) != 0.0:
        raise PackageError(f"{where}: startTime {start!r}; allowed 0 (runs start at 0 s)")
    try:
        _grid([Component(n, Path(), h) for n, h in steps.items()], float(stop))
    except ValueError as exc:
        raise PackageError(f"{where}: {exc}") from None
    settings = _settings(exp)
    get = settings.get if settings is not None else (lambda key: None)
    for key, allowed in (("coupling", COUPLINGS), ("initial", ("fmu", "zero"))):
        if get(key) is not None and get(key) not in allowed:
            raise PackageError(f"{where}: {ANNOTATION} {key} {get(key)!r}; allowed "
                               f"{', '.join(allowed)}")
    if get("scenario") is not None:
        _checked_scenario(get("scenario"), f"{where}: {ANNOTATION} scenario")


def _checked_scenario(text: str, where: str) -> None:
    """The scenario a package carries must be one (it names the plot, drives the metrics)."""
    from dataclasses import asdict

    from models.parameters import load_params

    from .scenario import _NAME, Scenario, ScenarioError, _check_whole

    try:
        fields = json.loads(text)
        if not isinstance(fields, dict):
            raise TypeError(f"a JSON {type(fields).__name__}, not an object")
        for key in ("start", "target", "wrench", "family"):
            if key in fields:
                fields[key] = tuple(fields[key])
        sc = Scenario(**fields)
        if not isinstance(sc.name, str) or not _NAME.match(sc.name):
            raise ValueError(f"name {sc.name!r} must be letters, digits, '_', '-', '.'")
        _check_whole(where, asdict(sc), {}, load_params())
    except ScenarioError as exc:
        raise PackageError(one_line(exc)) from None
    except (ValueError, TypeError, KeyError, IndexError) as exc:
        raise PackageError(f"{where} is not a scenario ({one_line(exc)}); allowed: the "
                           f"fields of a scenario as cosim export writes them") from None


def _check_against_fmus(back: SspSystem, sources, path: Path, out: Path) -> None:
    """Every extracted FMU sound, every parameter and connector one of its variables, each
    parameter's value of the variable's type."""
    mds = {}
    for c in back.components:
        what = f"SSP package {path}: {sources[c.name]} (component {c.name!r})"
        mds[c.name] = (check_fmu(out / sources[c.name], what), what)
    for c in back.components:
        md, what = mds[c.name]
        for var, value in c.parameters.items():
            v = fmu_variable(md, var, what, "parameter")
            tag = _tag_of(value)
            ok = {"Real": ("Real", "Integer"), "Integer": ("Integer",),
                  "Boolean": ("Boolean",), "String": ("String",)}
            kind = next((k for k, types in VALUE_TYPES.items() if v.type in types), v.type)
            if tag not in ok.get(kind, ()):
                raise PackageError(f"{what}: parameter {var!r} is given as {tag} {value!r}; "
                                   f"the FMU's variable is {v.type}")
            if v.causality in ("output", "independent", "calculatedParameter"):
                raise PackageError(f"{what}: parameter {var!r} sets a variable of causality "
                                   f"{v.causality!r}; allowed parameters and inputs")
    for con in back.connections:
        for ref, role in ((con.src, "connection start"), (con.dst, "connection end")):
            comp, var = _split(ref)
            if comp != INPUTS:
                md, what = mds[comp]
                fmu_variable(md, var, what, f"{role} {con.src} -> {con.dst}: variable")


def _tag_of(value) -> str:
    if isinstance(value, bool):
        return "Boolean"
    return {int: "Integer", float: "Real"}.get(type(value), "String")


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
    if system.folder is not None:
        shutil.rmtree(system.folder, ignore_errors=True)
    elif system.components:
        shutil.rmtree(Path(system.components[0].fmu).parent.parent, ignore_errors=True)


__all__ = ["ANNOTATION", "NS", "OMS_ANNOTATION", "OSP_ANNOTATION", "PARAMETER_SET",
           "PackageError", "SspSystem", "check_package", "cleanup", "grid_step", "read_ssp",
           "ssp_parameter_set", "write_ssp"]
