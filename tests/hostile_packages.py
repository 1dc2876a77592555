"""Broken and hostile SSP packages and FMUs, each made from a sound package (an exported
scenario): what a package from another tool, a damaged download or an attacker hands us.

``PACKAGES[name](good, dest)`` writes the variant of the package ``good`` to ``dest``;
``FMUS[name](good_fmu, dest)`` a variant of one FMU. ``tests/test_hostile_inputs.py`` runs
each through ``cosim run --ssp``; the module also serves to try them by hand.
"""

from __future__ import annotations

import re
import zipfile
from pathlib import Path

from lxml import etree

SSD = "SystemStructure.ssd"
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
#: a file outside every package that a hostile one points at; never read
OUTSIDE = "/etc/passwd"


def _entries(good: Path) -> dict[str, bytes]:
    with zipfile.ZipFile(good) as zf:
        return {n: zf.read(n) for n in zf.namelist()}


def _write(dest: Path, entries: dict[str, bytes]) -> Path:
    with zipfile.ZipFile(dest, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in entries.items():
            zf.writestr(name, data)
    return dest


def _with_ssd(good: Path, dest: Path, edit) -> Path:
    """The package with its SSD edited: ``edit(root)`` changes the parsed tree in place."""
    entries = _entries(good)
    root = etree.fromstring(entries[SSD])
    edit(root)
    entries[SSD] = etree.tostring(root, xml_declaration=True, encoding="UTF-8")
    return _write(dest, entries)


def _with_ssd_text(good: Path, dest: Path, edit) -> Path:
    entries = _entries(good)
    entries[SSD] = edit(entries[SSD].decode()).encode()
    return _write(dest, entries)


def component(root, name: str):
    return root.find(f"ssd:System/ssd:Elements/ssd:Component[@name='{name}']", NS)


def parameter(root, comp: str, var: str):
    return component(root, comp).find(
        f"ssd:ParameterBindings//ssv:Parameter[@name='{var}']", NS)[0]


def truncated(good: Path, dest: Path) -> Path:
    data = good.read_bytes()
    dest.write_bytes(data[: len(data) // 2])
    return dest


def not_a_zip(good: Path, dest: Path) -> Path:
    dest.write_text("<html>404 Not Found</html>\n")
    return dest


def no_ssd(good: Path, dest: Path) -> Path:
    entries = _entries(good)
    del entries[SSD]
    return _write(dest, entries)


def malformed_xml(good: Path, dest: Path) -> Path:
    return _with_ssd_text(good, dest, lambda t: t.replace("</ssd:Elements>", "</ssd:Element>"))


def non_numeric_real(good: Path, dest: Path) -> Path:
    return _with_ssd(good, dest,
                     lambda root: parameter(root, "ctrl", "k_i1_n_per_mm").set("value", "15 N/mm"))


def nan_parameter(good: Path, dest: Path) -> Path:
    return _with_ssd(good, dest,
                     lambda root: parameter(root, "ctrl", "k_i1_n_per_mm").set("value", "NaN"))


def out_of_range_parameter(good: Path, dest: Path) -> Path:
    return _with_ssd(good, dest,
                     lambda root: parameter(root, "plant", "payload_mass_kg").set("value", "-5.0"))


def entity_expansion(good: Path, dest: Path) -> Path:
    """The "billion laughs": ten levels of ten references each."""
    lol = ['<!ENTITY lol0 "lol">'] + [
        f'<!ENTITY lol{i} "{("&lol" + str(i - 1) + ";") * 10}">' for i in range(1, 10)]
    dtd = "<!DOCTYPE ssd:SystemStructureDescription [" + "".join(lol) + "]>"

    def edit(text):
        head, _, rest = text.partition("?>")
        return head + "?>" + dtd + re.sub(r'(<ssd:System name=")[^"]*"', r'\1&lol9;"', rest,
                                          count=1)

    return _with_ssd_text(good, dest, edit)


def external_entity(good: Path, dest: Path) -> Path:
    dtd = f'<!DOCTYPE ssd:SystemStructureDescription [<!ENTITY xxe SYSTEM "file://{OUTSIDE}">]>'

    def edit(text):
        head, _, rest = text.partition("?>")
        return head + "?>" + dtd + rest.replace("<ssd:System ", "<!-- &xxe; --><ssd:System ", 1)
    return _with_ssd_text(good, dest, edit)


def source_dotdot(good: Path, dest: Path, target: str = OUTSIDE) -> Path:
    return _with_ssd(good, dest, lambda root: component(root, "ctrl").set(
        "source", "../../../.." + target))


def source_absolute(good: Path, dest: Path, target: str = OUTSIDE) -> Path:
    return _with_ssd(good, dest, lambda root: component(root, "ctrl").set("source", target))


def source_url(good: Path, dest: Path, target: str = OUTSIDE) -> Path:
    return _with_ssd(good, dest, lambda root: component(root, "ctrl").set(
        "source", "file://" + target))


def missing_fmu(good: Path, dest: Path) -> Path:
    entries = _entries(good)
    del entries["resources/ctrl.fmu"]
    return _write(dest, entries)


def fmu_not_a_zip(good: Path, dest: Path) -> Path:
    entries = _entries(good)
    entries["resources/ctrl.fmu"] = b"MZ\x90\x00 not a zip at all"
    return _write(dest, entries)


def fmu_truncated(good: Path, dest: Path) -> Path:
    entries = _entries(good)
    data = entries["resources/plant.fmu"]
    entries["resources/plant.fmu"] = data[: len(data) // 2]
    return _write(dest, entries)


def fmu_without_model_description(good: Path, dest: Path) -> Path:
    entries = _entries(good)
    entries["resources/traj.fmu"] = _without_md(entries["resources/traj.fmu"])
    return _write(dest, entries)


def _without_md(fmu: bytes) -> bytes:
    import io

    src, out = zipfile.ZipFile(io.BytesIO(fmu)), io.BytesIO()
    with zipfile.ZipFile(out, "w") as zf:
        for n in src.namelist():
            if n != "modelDescription.xml":
                zf.writestr(n, src.read(n))
    return out.getvalue()


def _with_entity_md(fmu: bytes) -> bytes:
    import io

    src, out = zipfile.ZipFile(io.BytesIO(fmu)), io.BytesIO()
    with zipfile.ZipFile(out, "w") as zf:
        for n in src.namelist():
            data = src.read(n)
            if n == "modelDescription.xml":
                head, _, rest = data.decode().partition("?>")
                data = (head + "?>" + f'<!DOCTYPE x [<!ENTITY e SYSTEM "file://{OUTSIDE}">]>'
                        + rest).encode()
            zf.writestr(n, data)
    return out.getvalue()


#: the entry that tries to leave the extraction folder (to the folder the run starts in)
SLIP = "../../../../zip_slip_was_here.txt"


def zip_slip(good: Path, dest: Path) -> Path:
    entries = _entries(good)
    entries[SLIP] = b"written outside the package's folder\n"
    return _write(dest, entries)


def fmu_zip_slip(good: Path, dest: Path) -> Path:
    """A component FMU with an entry that would leave the folder it is extracted into."""
    import io

    entries = _entries(good)
    src, out = zipfile.ZipFile(io.BytesIO(entries["resources/ctrl.fmu"])), io.BytesIO()
    with zipfile.ZipFile(out, "w") as zf:
        for n in src.namelist():
            zf.writestr(n, src.read(n))
        zf.writestr(SLIP, b"written outside the FMU's folder\n")
    entries["resources/ctrl.fmu"] = out.getvalue()
    return _write(dest, entries)


def unknown_connector(good: Path, dest: Path) -> Path:
    """A connection to a connector the component declares but its FMU does not have."""
    def edit(root):
        con = root.find("ssd:System/ssd:Elements/ssd:Component[@name='ctrl']/ssd:Connectors/"
                        "ssd:Connector[@name='x_target']", NS)
        con.set("name", "x_targett")
        link = root.find("ssd:System/ssd:Connections/ssd:Connection[@endConnector='x_target']",
                         NS)
        link.set("endConnector", "x_targett")
    return _with_ssd(good, dest, edit)


def undeclared_connection_end(good: Path, dest: Path) -> Path:
    """A connection from a component that is not in the system."""
    def edit(root):
        link = root.find("ssd:System/ssd:Connections/ssd:Connection[@endConnector='x_target']",
                         NS)
        link.set("startElement", "trajectory")
    return _with_ssd(good, dest, edit)


SETTINGS = "{https://github.com/redundant-pm-cosim/ssp-annotations}Settings"


def _experiment_settings(root):
    return root.find(f"ssd:DefaultExperiment//{SETTINGS}", NS)


def duplicate_component(good: Path, dest: Path) -> Path:
    return _with_ssd(good, dest, lambda root: component(root, "traj").set("name", "ctrl"))


def stop_off_the_grid(good: Path, dest: Path) -> Path:
    return _with_ssd(good, dest, lambda root: root.find("ssd:DefaultExperiment", NS).set(
        "stopTime", "0.205"))


def enumeration_value(good: Path, dest: Path) -> Path:
    def edit(root):
        parameter(root, "ctrl", "k_i1_n_per_mm").tag = f"{{{NS['ssv']}}}Enumeration"
    return _with_ssd(good, dest, edit)


def boolean_yes(good: Path, dest: Path) -> Path:
    return _with_ssd(good, dest,
                     lambda root: parameter(root, "ctrl", "feedback").set("value", "yes"))


def real_for_a_boolean(good: Path, dest: Path) -> Path:
    def edit(root):
        el = parameter(root, "ctrl", "feedback")
        el.tag = f"{{{NS['ssv']}}}Real"
        el.set("value", "0.5")
    return _with_ssd(good, dest, edit)


def unknown_parameter(good: Path, dest: Path) -> Path:
    return _with_ssd(good, dest, lambda root: parameter(
        root, "ctrl", "k_i1_n_per_mm").getparent().set("name", "k_i1_n_per_mmm"))


def parameter_file(good: Path, dest: Path) -> Path:
    return _with_ssd(good, dest, lambda root: component(root, "ctrl").find(
        "ssd:ParameterBindings/ssd:ParameterBinding", NS).set("source", "resources/p.ssv"))


def linear_transformation(good: Path, dest: Path) -> Path:
    def edit(root):
        link = root.find("ssd:System/ssd:Connections/ssd:Connection", NS)
        etree.SubElement(link, "{http://ssp-standard.org/SSP1/SystemStructureCommon}"
                               "LinearTransformation", factor="2")
    return _with_ssd(good, dest, edit)


def no_step(good: Path, dest: Path) -> Path:
    def edit(root):
        annotations = component(root, "plant").find("ssd:Annotations", NS)
        annotations.getparent().remove(annotations)
    return _with_ssd(good, dest, edit)


def system_name_escapes(good: Path, dest: Path) -> Path:
    return _with_ssd(good, dest, lambda root: root.find("ssd:System", NS).set(
        "name", "../../escape"))


def scenario_name_escapes(good: Path, dest: Path) -> Path:
    def edit(root):
        s = _experiment_settings(root)
        s.set("scenario", re.sub(r'"name": "[^"]*"', '"name": "../../x"', s.get("scenario")))
    return _with_ssd(good, dest, edit)


PACKAGES = {f.__name__: f for f in (
    truncated, not_a_zip, no_ssd, malformed_xml, non_numeric_real, nan_parameter,
    out_of_range_parameter, entity_expansion, external_entity, source_dotdot, source_absolute,
    source_url, missing_fmu, fmu_not_a_zip, fmu_truncated, fmu_without_model_description,
    zip_slip, fmu_zip_slip, unknown_connector, undeclared_connection_end, duplicate_component,
    stop_off_the_grid, enumeration_value, boolean_yes, real_for_a_boolean, unknown_parameter,
    parameter_file, linear_transformation, no_step, system_name_escapes,
    scenario_name_escapes)}


def fmu_variants(good_fmu: Path, folder: Path) -> dict[str, Path]:
    """A truncated FMU, one that is no zip, one without modelDescription.xml and one whose
    modelDescription.xml declares an external entity."""
    data = good_fmu.read_bytes()
    out = {"truncated": data[: len(data) // 2], "not a zip": b"\x7fELF not a zip",
           "no modelDescription.xml": _without_md(data), "entity": _with_entity_md(data)}
    paths = {}
    for i, (what, blob) in enumerate(out.items()):
        paths[what] = folder / f"bad{i}.fmu"
        paths[what].write_bytes(blob)
    return paths
