"""Build the multi-rate adapter and wrap an FMU in it.

:func:`ensure_adapter` compiles ``multirate.c`` (beside this module) once (the freshness
rule of :mod:`fmus.buildtools`: source, FMI headers, compiler); :func:`wrap` makes an FMI 2.0
co-simulation FMU of it around an FMI 2.0 co-simulation FMU and its communication step::

    modelDescription.xml           the inner FMU's, with the adapter's identifier and GUID
    binaries/linux64/MultiRate.so
    resources/multirate.txt        inner identifier, inner GUID, step H, the adapter's GUID,
                                   the value references of the held inputs
    resources/inner/               the inner FMU, unpacked

The adapter exists for the FMU container (:mod:`cosim.handoff.export`), which steps every embedded
FMU with one internal step.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import zipfile
from pathlib import Path

from lxml import etree

from ..buildtools import DEFAULT_OUT, BuildError, ensure_fresh, files_hash, zip_dir
from ..cmodel import CFLAGS, GLUE_DIR, compiler

SOURCE = Path(__file__).resolve().parent / "multirate.c"
IDENTIFIER = "MultiRate"
HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")


def _inputs() -> list[Path]:
    return [SOURCE, *(GLUE_DIR / "fmi" / h for h in HEADERS), Path(__file__)]


def ensure_adapter(out_dir: str | Path | None = None, force: bool = False) -> Path:
    """The adapter's shared library, compiled when missing or out of date."""
    out = Path(out_dir) if out_dir is not None else DEFAULT_OUT
    lib = out / f"{IDENTIFIER}.so"
    digest = files_hash(_inputs(), extra=compiler() + "\0" + " ".join(CFLAGS))

    def build(tmp: Path) -> None:
        target = tmp / lib.name
        cmd = [compiler(), *CFLAGS, "-shared", f"-I{GLUE_DIR / 'fmi'}", str(SOURCE), "-o",
               str(target), "-ldl", "-lm"]
        res = subprocess.run(cmd, capture_output=True, text=True)
        if res.returncode != 0:
            raise BuildError(f"C compiler failed ({res.returncode}): {' '.join(cmd)}\n"
                             f"{res.stdout}{res.stderr}")
        os.replace(target, lib)

    ensure_fresh(out, IDENTIFIER, digest, [lib], build, force)
    return lib


def adapter_guid(inner_guid: str, step: float, hold=()) -> str:
    held = "".join(f"\0{vr}" for vr in hold)  # none: the GUID of an adapter without
    d = hashlib.sha256(f"{inner_guid}\0{step!r}{held}".encode()).hexdigest()
    return f"{{{d[:8]}-{d[8:12]}-{d[12:16]}-{d[16:20]}-{d[20:32]}}}"


def wrap(fmu: str | Path, step: float, dest: str | Path, out_dir: str | Path | None = None,
         hold: tuple[str, ...] = ()) -> Path:
    """``dest``: an FMU that steps ``fmu`` (FMI 2.0 CS) every ``step`` seconds, whatever the
    importer's step that divides it. The Real inputs ``hold`` (names), set in Initialization
    Mode, reach ``fmu`` at its first step unless set again before it (multirate.c)."""
    fmu, dest = Path(fmu), Path(dest)
    lib = ensure_adapter(out_dir)
    with zipfile.ZipFile(fmu) as z:
        root = etree.fromstring(z.read("modelDescription.xml"))
        if root.get("fmiVersion") != "2.0" or root.find("CoSimulation") is None:
            raise BuildError(f"{fmu.name}: the multi-rate adapter holds FMI 2.0 co-simulation "
                             f"FMUs only")
        inner_id = root.find("CoSimulation").get("modelIdentifier")
        inner_guid = root.get("guid")
        with tempfile.TemporaryDirectory(prefix="multirate-") as tmp:
            work = Path(tmp)
            z.extractall(work / "resources" / "inner")
            vrs = {v.get("name"): v.get("valueReference")
                   for v in root.find("ModelVariables") if v.find("Real") is not None}
            missing = [n for n in hold if n not in vrs]
            if missing:
                raise BuildError(f"{fmu.name}: no Real variables {missing} to hold")
            guid = adapter_guid(inner_guid, step, [vrs[n] for n in hold])
            (work / "resources" / "multirate.txt").write_text(
                " ".join([inner_id, inner_guid, repr(step), guid, *(vrs[n] for n in hold)])
                + "\n", encoding="utf-8")
            root.set("guid", guid)
            root.set("description", f"{root.get('description') or inner_id} (stepped every "
                                    f"{step:g} s by the multi-rate adapter)")
            cs = root.find("CoSimulation")
            cs.set("modelIdentifier", IDENTIFIER)
            cs.set("canGetAndSetFMUstate", "false")
            cs.set("canSerializeFMUstate", "false")
            for files in cs.findall("SourceFiles"):
                cs.remove(files)
            (work / "modelDescription.xml").write_bytes(
                etree.tostring(root, xml_declaration=True, encoding="UTF-8"))
            (work / "binaries" / "linux64").mkdir(parents=True)
            shutil.copy2(lib, work / "binaries" / "linux64" / f"{IDENTIFIER}.so")
            dest.parent.mkdir(parents=True, exist_ok=True)
            zip_dir(work, dest)
    return dest
