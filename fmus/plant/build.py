"""Build the plant FMU: :func:`ensure_plant_fmu` (the shared freshness rule of
:func:`fmus.buildtools.ensure_fresh`: a hash of every file the FMU carries) and :func:`build`.

The FMU (pythonfmu, FMI 2.0 co-simulation) carries its Python under resources/: the packages
``models`` (the foundation, the plant and their parameter files) and ``fmus.plant``, and a
requirements.txt with the pinned versions of what it does not carry: exudyn, numpy and
pythonfmu, which the importing process must provide. In a Python host (fmpy) that is the
running interpreter (``pythonfmu deploy -f Plant.fmu`` installs them into it). A non-Python
host (the Rust ``fmi-sim``, ecos) loads libpython through the FMU's binary; give it the venv:

    LD_PRELOAD=$(python -c 'import sysconfig,os; print(os.path.join(
        sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("INSTSONAME")))') \\
    PYTHONHOME=$(python -c 'import sys; print(sys.base_prefix)') \\
    PYTHONPATH=$(python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])') \\
    fmi-sim --model build/fmus/Plant.fmu ...

(:func:`fmus.hosts.python_host_env` gives that environment.)

Its binary (Linux x86_64) is the status shim (shim/shim2.c) in front of pythonfmu's library:
pythonfmu can return only OK, Discard or Fatal; the shim returns the status the slave logged.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import zipfile
from dataclasses import dataclass
from importlib.util import find_spec
from pathlib import Path

from ..buildtools import DEFAULT_OUT, compile_shared, compiler, ensure_fresh, files_hash, zip_entry
from ..cmodel import GLUE_DIR

HERE = Path(__file__).resolve().parent
#: the models package the FMU carries: the installed copy or the checkout's, wherever it runs
MODELS = Path(find_spec("models").submodule_search_locations[0]).resolve()  # not imported
#: the files' names in the hash are relative to this (the folder holding both packages)
SOURCE_ROOT = Path(os.path.commonpath([MODELS.parent, HERE]))
#: what the FMU carries of the fmus package
RUNTIME = ("__init__.py", "plant_fmu.py", "plant_slave.py", "safe_slave.py", "variables.py",
           "plant_fmu3.py", "safe_slave3.py")
#: the parts of the models package the FMU leaves out (products, not model)
NOT_SHIPPED = ("__pycache__", "*.pyc", "figures")


@dataclass(frozen=True)
class Flavour:
    """How one FMI version of the plant FMU is made."""

    fmu_name: str
    script: Path  # the slave script the Python FMU library loads
    builder: str  # module of the pythonfmu builder
    tool: str  # the pythonfmu distribution (pinned in requirements.txt)
    platform: str  # binaries/<platform>/
    shim: Path  # the status shim in front of the library (Linux)
    inner: str  # the library's name beside the shim
    other_platform: str  # binaries/<this>/ the shim does not cover: dropped
    capabilities: dict


FLAVOURS = {
    2: Flavour("Plant.fmu", HERE / "plant_slave.py", "pythonfmu.builder", "pythonfmu",
               "linux64", HERE / "shim" / "shim2.c", "pythonfmu-export.so", "win64",
               {"needsExecutionTool": False, "canHandleVariableCommunicationStepSize": True,
                "canGetAndSetFMUstate": True, "canSerializeFMUstate": True}),
    3: Flavour("Plant_fmi3.fmu", HERE / "plant_fmu3.py", "pythonfmu3.builder", "pythonfmu3",
               "x86_64-linux", HERE / "shim" / "shim3.c", "pythonfmu3-export.so",
               "x86_64-windows",
               {"needsExecutionTool": False, "canHandleVariableCommunicationStepSize": True,
                "canGetAndSetFMUState": True, "canSerializeFMUState": True}),
}
#: the Python packages a host must have besides the pythonfmu of the flavour, pinned
REQUIREMENTS = ("exudyn", "numpy")


def _stage(tmp: Path, flavour: Flavour) -> list[Path]:
    """Copy the sources the FMU imports (no caches, no build outputs) into tmp, with the
    pinned requirements (``pythonfmu deploy`` installs them on a target)."""
    from importlib.metadata import version

    models = tmp / "models"
    shutil.copytree(MODELS, models,  # the foundation and the plant, not the figures
                    ignore=shutil.ignore_patterns(*NOT_SHIPPED))
    fmus = tmp / "fmus"
    (fmus / "plant").mkdir(parents=True)
    (fmus / "__init__.py").write_text('"""Plant FMU runtime (subset of the fmus package)."""\n')
    for name in RUNTIME:
        shutil.copy2(HERE / name, fmus / "plant" / name)
    extra = []
    if flavour.tool == "pythonfmu3":  # the plant's code shared with FMI 2.0 imports pythonfmu
        import pythonfmu

        dep = tmp / "pythonfmu"  # its Python files, as pythonfmu carries itself in Plant.fmu
        dep.mkdir()
        for f in sorted(Path(pythonfmu.__file__).parent.glob("*.py")):
            shutil.copy2(f, dep)
        extra.append(dep)
    req = tmp / "requirements.txt"
    req.write_text("".join(f"{d}=={version(d)}\n" for d in (*REQUIREMENTS, flavour.tool)))
    return [models, fmus, *extra, req]


def _sources() -> list[Path]:
    """Every file the FMU is built from, in a fixed order."""
    models = MODELS
    skip = {"figures", "__pycache__"}
    files = sorted(f for f in models.rglob("*") if f.is_file() and f.suffix != ".pyc"
                   and not skip & set(f.relative_to(models).parts))
    shims = [*(f.shim for f in FLAVOURS.values()),
             *(HERE / "shim" / h for h in ("slim_needs.h", "fmi3_cs_only.h"))]
    return [*files, *(HERE / n for n in RUNTIME), *shims, Path(__file__)]


def source_hash(fmi_version: int = 2) -> str:
    """SHA-256 over the shipped sources, the shims and the build script, the versions of the
    pinned requirements and the compiler."""
    from importlib.metadata import version

    tools = (*REQUIREMENTS, "pythonfmu", FLAVOURS[fmi_version].tool)  # FMI 3 carries both
    pins = " ".join(f"{d}=={version(d)}" for d in tools)
    return files_hash(_sources(), extra=f"fmi{fmi_version} {pins} {compiler()}", root=SOURCE_ROOT)


def ensure_plant_fmu(out_dir: str | Path | None = None, force: bool = False,
                     fmi_version: int = 2) -> Path:
    """Path of an up-to-date plant FMU (``Plant.fmu``, FMI 2.0, or ``Plant_fmi3.fmu``) in
    ``out_dir`` (build/fmus), built if needed."""
    out = Path(out_dir) if out_dir is not None else DEFAULT_OUT
    target = out / FLAVOURS[fmi_version].fmu_name

    def make(tmp: Path) -> None:
        build(tmp, fmi_version).replace(target)

    ensure_fresh(out, target.stem, source_hash(fmi_version), [target], make, force)
    return target


def _installed_tool(tool: str) -> None:
    """Make ``import pythonfmu`` (or pythonfmu3) the installed one. A slim plant FMU run in
    this process puts its resources first on sys.path, and they carry a copy of the tool's
    Python files without its libraries: a build after such a run would make an FMU without
    binaries (and the copy is gone with the unpacked FMU)."""
    import sys

    def whole(folder: Path) -> bool:
        return (folder / "resources" / "binaries").is_dir()

    mod = sys.modules.get(tool)
    if mod is None or whole(Path(mod.__file__).parent):
        return
    # the tool's modules, and ours built on its classes (the builder checks the subclass)
    ours = {f"fmus.plant.{Path(n).stem}" for n in RUNTIME if n not in ("__init__.py",
                                                                       "variables.py")}
    ours |= {f.script.stem for f in FLAVOURS.values()}
    for name in [n for n in sys.modules
                 if n == tool or n.startswith(f"{tool}.") or n in ours]:
        del sys.modules[name]
    sys.path[:] = [p for p in sys.path
                   if not (Path(p, tool, "__init__.py").exists() and not whole(Path(p, tool)))
                   and not (p and not Path(p).exists())]


def build(out_dir, fmi_version: int = 2) -> Path:
    """Build the plant FMU of that FMI version into ``out_dir`` and return its path."""
    import importlib

    flavour = FLAVOURS[fmi_version]
    _installed_tool(flavour.tool)
    builder = importlib.import_module(flavour.builder).FmuBuilder
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="plant_fmu_") as tmp:
        files = _stage(Path(tmp), flavour)
        made = Path(builder.build_FMU(flavour.script, dest=Path(tmp) / "fmu",
                                      project_files=files, **flavour.capabilities))
        shim = compile_shared([flavour.shim], [GLUE_DIR / "fmi"],
                              Path(tmp) / "shim.so", libs=("-ldl",))
        path = out_dir / flavour.fmu_name
        _finish(made, shim.read_bytes(), flavour, source_hash(fmi_version))
        shutil.move(made, path)
    return path


def _finish(fmu: Path, shim: bytes, flavour: Flavour, digest: str) -> None:
    """pythonfmu's FMU made whole: the model description completed (:func:`_describe`), the
    status shim installed as the FMU's library with pythonfmu's library beside it, the
    unshimmed Windows binary dropped, written in a fixed order with fixed times."""
    with zipfile.ZipFile(fmu) as z:
        entries = {n: z.read(n) for n in z.namelist()}
    entries["modelDescription.xml"] = _describe(entries["modelDescription.xml"], digest)
    lib = f"binaries/{flavour.platform}/Plant.so"
    entries[f"binaries/{flavour.platform}/{flavour.inner}"] = entries.pop(lib)
    entries[lib] = shim
    drop = f"binaries/{flavour.other_platform}/"
    entries = {n: d for n, d in entries.items() if not n.startswith(drop)}
    tmp = fmu.with_suffix(".tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for name in sorted(entries):
            z.writestr(zip_entry(name), entries[name])
    tmp.replace(fmu)


def add_units(root, units: dict[str, str]) -> None:
    """Give the variables named in ``units`` their unit, with the UnitDefinitions, in the
    model description ``root`` (lxml): in FMI 2.0 on their Real element, in FMI 3.0 through a
    Float64Type of TypeDefinitions (fmi-sim 0.7 refuses a unit on the Float64 variable)."""
    from lxml import etree

    v2 = root.get("fmiVersion") == "2.0"
    used = set()
    for el in root.find("ModelVariables"):
        unit = units.get(el.get("name"))
        if unit is None:
            continue
        if v2 and el.find("Real") is not None:
            el.find("Real").set("unit", unit)
        elif not v2 and el.tag == "Float64" and el.get("declaredType") is None:
            el.set("declaredType", f"Float64_{unit}")
        else:
            continue
        used.add(unit)
    if not used:
        return
    anchor = root.find("CoSimulation")
    defs = root.find("UnitDefinitions")
    if defs is None:
        defs = etree.Element("UnitDefinitions")
        anchor.addnext(defs)
    have = {u.get("name") for u in defs}
    for u in sorted(used - have):
        etree.SubElement(defs, "Unit", name=u)
    if not v2:
        types = root.find("TypeDefinitions")
        if types is None:
            types = etree.Element("TypeDefinitions")
            defs.addnext(types)
        have = {t.get("name") for t in types}
        for u in sorted(used):
            if f"Float64_{u}" not in have:
                etree.SubElement(types, "Float64Type", name=f"Float64_{u}", unit=u)


def _describe(xml: bytes, digest: str) -> bytes:
    """pythonfmu's model description completed: in FMI 2.0 ModelStructure/InitialUnknowns
    (it requires every output with initial="calculated" there); the unit of every physical
    variable (the table's) with their UnitDefinitions; the GUID (instantiation token) from
    the source hash and no generation time (the same sources, the same bytes)."""
    from lxml import etree

    from ..cmodel import token
    from . import variables as table

    root = etree.fromstring(xml)
    v2 = root.get("fmiVersion") == "2.0"
    root.attrib.pop("generationDateAndTime", None)
    root.set("guid" if v2 else "instantiationToken", token(digest))
    add_units(root, {v.name: v.unit for v in table.VARIABLES if v.unit})
    structure = root.find("ModelStructure")
    if v2 and structure is not None and structure.find("InitialUnknowns") is None:
        outputs = structure.find("Outputs")
        if outputs is None:
            raise RuntimeError("modelDescription.xml has no <Outputs>")
        initial = etree.Element("InitialUnknowns")
        for u in outputs:
            etree.SubElement(initial, "Unknown", index=u.get("index"))
        outputs.addnext(initial)
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)
