"""What comes from outside is checked before it runs: SSP packages and FMUs.

A package or an FMU may come from another tool, be damaged on the way, or be hostile. Each
check raises :class:`PackageError`, one line naming the file, the entry or element, what is
wrong and what is allowed; nothing here lets a zipfile, lxml or fmpy exception through.

* The XML (``SystemStructure.ssd``, ``modelDescription.xml``) is parsed with entities left
  unexpanded, no DTD loaded and no network, and a document with a DOCTYPE is refused: SSP and
  FMI need none, and entity expansion (the "billion laughs") or an external entity (a file of
  this machine) is how a document attacks its reader.
* A package is a readable zip whose entry names stay inside it (no absolute path, drive,
  backslash or ``..``); every component's ``source`` is one of its ``.fmu`` entries, so no
  file outside the package is ever opened, and only those entries are extracted.
* An FMU is a readable zip with a well-formed ``modelDescription.xml``, a co-simulation
  interface and a binary for this platform.
"""

from __future__ import annotations

import difflib
import posixpath
import re
import shutil
import zipfile
import zlib
from pathlib import Path
from urllib.parse import unquote, urlparse

from lxml import etree

#: the largest XML document read (a model description of a big FMU is a few MB)
MAX_XML_BYTES = 64 * 2**20
#: the largest FMU extracted from a package (declared size)
MAX_FMU_BYTES = 2 * 2**30
FMU_TYPE = "application/x-fmu-sharedlibrary"


class PackageError(ValueError):
    """An SSP package or an FMU cannot be run as given; the message says where and why, in
    one line (control characters a package's names may hold are shown escaped)."""

    def __init__(self, message: str):
        super().__init__(str(message).translate(_ESCAPED))


_ESCAPED = {c: f"\\x{c:02x}" for c in (*range(32), 127)}


def one_line(text) -> str:
    """``text`` as one line (exception texts of lxml and fmpy have several)."""
    return " ".join(str(text).split())


def _parser() -> etree.XMLParser:
    return etree.XMLParser(resolve_entities=False, load_dtd=False, no_network=True,
                           dtd_validation=False, huge_tree=False)


_DOCTYPE = [s.encode(enc) for s in ("<!DOCTYPE", "<!ENTITY")
            for enc in ("ascii", "utf-16-le", "utf-16-be")]


def parse_xml(data: bytes, where: str) -> etree._Element:
    """The root element of ``data``; ``where`` names the document in the message."""
    if any(s in data for s in _DOCTYPE):
        raise PackageError(f"{where} has a DOCTYPE (entity declarations are refused: they "
                           f"can expand without bound or read local files); allowed: plain "
                           f"XML without a DOCTYPE")
    try:
        tree = etree.ElementTree(etree.fromstring(data, _parser()))
    except etree.XMLSyntaxError as exc:
        said = re.sub(r" \(<string>, line \d+\)$", "", one_line(exc))
        raise PackageError(f"{where} is not well-formed XML: {said}") from None
    if tree.docinfo.doctype:
        raise PackageError(f"{where} has a DOCTYPE; allowed: plain XML without one")
    return tree.getroot()


def entry_problem(name: str) -> str | None:
    """Why a zip entry's name leaves the folder it is extracted into, or None."""
    if "\\" in name or ":" in name:
        return "has a backslash or a drive letter"
    if name.startswith("/"):
        return "is an absolute path"
    if ".." in name.split("/"):
        return "has a '..' part"
    return None


def _open_zip(path: Path, what: str) -> zipfile.ZipFile:
    try:
        zf = zipfile.ZipFile(path)
    except zipfile.BadZipFile as exc:
        raise PackageError(f"{what} is not a readable zip archive ({one_line(exc)}): "
                           f"truncated, damaged or another kind of file") from None
    except OSError as exc:
        raise PackageError(f"{what} cannot be read: {exc.strerror or exc}") from None
    for info in zf.infolist():
        problem = entry_problem(info.filename)
        if problem is not None:
            zf.close()
            raise PackageError(f"{what}: entry {info.filename!r} {problem} (it would be "
                               f"written outside the extraction folder); allowed: relative "
                               f"names inside the archive")
    return zf


def _read_entry(zf: zipfile.ZipFile, name: str, what: str, limit: int = MAX_XML_BYTES) -> bytes:
    info = zf.getinfo(name)
    if info.file_size > limit:
        raise PackageError(f"{what}: entry {name!r} declares {info.file_size} bytes; allowed "
                           f"at most {limit}")
    try:
        return zf.read(info)
    except (zipfile.BadZipFile, zlib.error, EOFError, ValueError, NotImplementedError) as exc:
        raise PackageError(f"{what}: entry {name!r} is damaged ({one_line(exc)})") from None


# -- FMUs --------------------------------------------------------------------------------------

def check_fmu(path: Path, what: str | None = None):
    """The model description of the FMU at ``path`` (fmpy's), after checking that it is an FMU
    this host can run: a zip whose entries are sound, a well-formed modelDescription.xml of
    FMI 2.0 or 3.0 with a co-simulation interface, and a binary for this platform. ``what``
    names the FMU in messages (default: ``FMU <path>``)."""
    import fmpy
    from fmpy import read_model_description

    what = what or f"FMU {path}"
    if not Path(path).is_file():
        raise PackageError(f"{what} does not exist")
    with _open_zip(path, what) as zf:
        names = set(zf.namelist())
        if "modelDescription.xml" not in names:
            raise PackageError(f"{what} has no modelDescription.xml (an FMU is a zip with "
                               f"modelDescription.xml at its root)")
        parse_xml(_read_entry(zf, "modelDescription.xml", what),
                  f"{what}: modelDescription.xml")
        try:
            bad = zf.testzip()  # every entry's checksum: a damaged binary fails here, not later
        except (zipfile.BadZipFile, zlib.error, EOFError, ValueError, NotImplementedError,
                OSError) as exc:
            raise PackageError(f"{what} is damaged ({one_line(exc)})") from None
        if bad is not None:
            raise PackageError(f"{what}: entry {bad!r} is damaged (bad checksum)")
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as exc:  # noqa: BLE001 - fmpy raises plain Exceptions
        raise PackageError(f"{what}: modelDescription.xml is not an FMI model description "
                           f"fmpy reads: {one_line(exc)}") from None
    if md.fmiVersion not in ("2.0",) and not str(md.fmiVersion).startswith("3."):
        raise PackageError(f"{what}: FMI version {md.fmiVersion!r}; allowed 2.0 and 3.x")
    if md.coSimulation is None:
        raise PackageError(f"{what} has no co-simulation interface (allowed: co-simulation "
                           f"FMUs)")
    folder = fmpy.platform if md.fmiVersion == "2.0" else fmpy.platform_tuple
    binary = f"binaries/{folder}/{md.coSimulation.modelIdentifier}" \
             f"{fmpy.sharedLibraryExtension}"
    if binary not in names:
        has = sorted({n.split("/")[1] for n in names
                      if n.startswith("binaries/") and n.count("/") >= 2})
        raise PackageError(f"{what} has no binary for this platform ({binary}); its "
                           f"binaries: {', '.join(has) or 'none'}")
    return md


def fmu_variable(md, name: str, what: str, role: str):
    """The model variable ``name`` of ``md``, or a PackageError naming ``role`` and the
    closest names."""
    for v in md.modelVariables:
        if v.name == name:
            return v
    close = difflib.get_close_matches(name, [v.name for v in md.modelVariables], n=3)
    hint = f"; did you mean {', '.join(map(repr, close))}?" if close else ""
    raise PackageError(f"{what}: {role} {name!r} is no variable of the FMU{hint}")


# -- SSP packages -------------------------------------------------------------------------------

SSD = "SystemStructure.ssd"
_REAL = re.compile(r"^\s*[+-]?((\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?|INF)\s*$|^\s*NaN\s*$")
_INTEGER = re.compile(r"^\s*[+-]?\d+\s*$")
_BOOLEAN = {"true": True, "1": True, "false": False, "0": False}
#: the value elements of an ssv:Parameter, with the FMU variable types each may set
VALUE_TYPES = {"Real": ("Real", "Float64", "Float32"), "Integer": ("Integer", "Int32",
               "Enumeration"), "Boolean": ("Boolean",), "String": ("String",)}
#: what a component or system name may be (it names the results folder; "." splits references)
NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]*$")


def parse_value(tag: str, text: str | None, where: str):
    """A typed SSV value (``Real``, ``Integer``, ``Boolean``, ``String``) from its text."""
    if text is None:
        raise PackageError(f"{where}: <ssv:{tag}> has no value attribute")
    if tag == "Real":
        if not _REAL.match(text):
            raise PackageError(f"{where}: Real value {text!r} is not a number (allowed: an "
                               f"xs:double such as 15.0, 1e-3, INF or NaN)")
        return float(text.strip().replace("INF", "inf"))
    if tag == "Integer":
        if not _INTEGER.match(text):
            raise PackageError(f"{where}: Integer value {text!r} is not an integer")
        return int(text)
    if tag == "Boolean":
        if text.strip() not in _BOOLEAN:
            raise PackageError(f"{where}: Boolean value {text!r}; allowed true, false, 1, 0")
        return _BOOLEAN[text.strip()]
    return text


def source_entry(source: str | None, names: set[str], where: str) -> str:
    """The package entry a component's ``source`` names (a relative URI inside the package),
    or a PackageError: an absolute path, a scheme, a ``..`` or a missing entry."""
    if not source:
        raise PackageError(f"{where} has no source; allowed: an .fmu entry of the package, "
                           f"such as resources/<name>.fmu")
    allowed = f"allowed: an .fmu entry of the package ({', '.join(_fmus(names)) or 'none'})"
    url = urlparse(source)
    if url.scheme or url.netloc or source.startswith("/") or "\\" in source:
        raise PackageError(f"{where}: source {source!r} points outside the package (an "
                           f"absolute path or a URL); {allowed}")
    rel = unquote(url.path)
    if ".." in rel.split("/"):
        raise PackageError(f"{where}: source {source!r} has a '..' part and may leave the "
                           f"package; {allowed}")
    entry = posixpath.normpath(rel)
    if entry not in names:
        raise PackageError(f"{where}: source {source!r} is not an entry of the package; "
                           f"{allowed}")
    if not entry.lower().endswith(".fmu"):
        raise PackageError(f"{where}: source {source!r} is not an FMU; {allowed}")
    return entry


def _fmus(names) -> list[str]:
    return sorted(n for n in names if n.lower().endswith(".fmu"))


def open_package(path: Path) -> tuple[etree._Element, set[str]]:
    """The parsed SystemStructure.ssd of the package at ``path`` and the package's entry
    names, after checking the zip, its entry names and the SSD's well-formedness."""
    what = f"SSP package {path}"
    with _open_zip(path, what) as zf:
        names = set(zf.namelist())
        if SSD not in names:
            raise PackageError(f"{what} has no {SSD} (an SSP package is a zip with {SSD} at "
                               f"its root; it has {', '.join(sorted(names)[:5]) or 'nothing'})")
        root = parse_xml(_read_entry(zf, SSD, what), f"{what}: {SSD}")
    return root, names


def extract_entries(path: Path, entries: set[str], out: Path) -> None:
    """Extract only ``entries`` (checked names) of the package into ``out``."""
    what = f"SSP package {path}"
    with _open_zip(path, what) as zf:
        for entry in sorted(entries):
            info = zf.getinfo(entry)
            if info.file_size > MAX_FMU_BYTES:
                raise PackageError(f"{what}: entry {entry!r} declares {info.file_size} bytes; "
                                   f"allowed at most {MAX_FMU_BYTES}")
            dest = out / entry
            try:
                dest.parent.mkdir(parents=True, exist_ok=True)
                with zf.open(info) as src, open(dest, "wb") as dst:
                    shutil.copyfileobj(src, dst)
            except (zipfile.BadZipFile, zlib.error, EOFError, NotImplementedError) as exc:
                raise PackageError(f"{what}: entry {entry!r} is damaged "
                                   f"({one_line(exc)})") from None
            except OSError as exc:
                raise PackageError(f"{what}: cannot extract entry {entry!r} to {out}: "
                                   f"{exc.strerror or exc}") from None


def where_in_ssd(path: Path, element, label: str) -> str:
    """``SSP package P: SystemStructure.ssd line N: <label>``."""
    line = getattr(element, "sourceline", None)
    return f"SSP package {path}: {SSD}" + (f" line {line}" if line else "") + f": {label}"


def schema_check(root, path: Path) -> None:
    """The SSD against the SSP 1.0 schema (fmpy's copy); the first violation, one line."""
    from fmpy.ssp.ssd import validate_tree

    try:
        validate_tree(root, "SystemStructureDescription.xsd")
    except Exception as exc:  # noqa: BLE001 - fmpy raises a plain Exception with the log
        lines = [ln for ln in str(exc).splitlines()[1:] if ln.strip()] or [str(exc)]
        raise PackageError(f"SSP package {path}: {SSD} does not follow the SSP 1.0 schema: "
                           f"{one_line(lines[0])}") from None


__all__ = ["FMU_TYPE", "NAME", "PackageError", "SSD", "VALUE_TYPES", "check_fmu",
           "entry_problem", "extract_entries", "fmu_variable", "one_line", "open_package",
           "parse_value", "parse_xml", "schema_check", "source_entry", "where_in_ssd"]
