"""Build the self-contained plant FMU (``Plant_standalone.fmu``, FMI 2.0, and
``Plant_standalone_fmi3.fmu``): the slim FMU of :mod:`fmus.plant.build` (its model
description, its sources under resources/) with

* its binary replaced by the plant-process library (``fmi2_plant.c`` or ``fmi3_plant.c`` with
  ``plant_process.c``, C99): no Python is linked into the host;
* ``resources/plant_server.py`` (:mod:`.server`) and ``resources/python/``, the Python it runs
  on (:mod:`.runtime`), the sources byte-compiled;
* no requirements.txt (nothing is to be installed), written with fixed times and in a fixed
  order (the same sources give the same bytes).
"""

from __future__ import annotations

import shutil
import tempfile
import zipfile
from pathlib import Path

from ...buildtools import (
    DEFAULT_OUT,
    compile_shared,
    compiler,
    ensure_fresh,
    files_hash,
    zip_entry,
)
from ...cmodel import GLUE_DIR

HERE = Path(__file__).parent
#: the plant process's script (run by the FMU's own Python, never imported)
SERVER = HERE / "server.py"
NAMES = {2: "Plant_standalone.fmu", 3: "Plant_standalone_fmi3.fmu"}
PLATFORM = {2: "linux64", 3: "x86_64-linux"}
C_SOURCES = {2: ("fmi2_plant.c", "plant_process.c"), 3: ("fmi3_plant.c", "plant_process.c")}


def _sources(fmi_version: int) -> list[Path]:
    from .. import build as slim

    own = [HERE / n for n in (*C_SOURCES[fmi_version], "plant_process.h", "server.py",
                              "runtime.py", "build.py")]
    return [*slim._sources(), *own]


def source_hash(fmi_version: int = 2) -> str:
    from .. import build as slim
    from .runtime import runtime_key

    extra = f"standalone {slim.source_hash(fmi_version)} {runtime_key()} {compiler()}"
    return files_hash(_sources(fmi_version), extra=extra, root=slim.SOURCE_ROOT)


def ensure_standalone_plant_fmu(out_dir: str | Path | None = None, force: bool = False,
                                fmi_version: int = 2) -> Path:
    """Path of an up-to-date self-contained plant FMU in ``out_dir`` (build/fmus)."""
    out = Path(out_dir) if out_dir is not None else DEFAULT_OUT
    target = out / NAMES[fmi_version]

    def make(tmp: Path) -> None:
        build(tmp, fmi_version, runtime_cache=out).replace(target)

    ensure_fresh(out, target.stem, source_hash(fmi_version), [target], make, force)
    return target


def build(out_dir, fmi_version: int = 2, runtime_cache: Path | None = None) -> Path:
    """Build the self-contained plant FMU of that FMI version into ``out_dir``."""
    from .. import build as slim
    from .runtime import compile_tree, ensure_runtime

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    runtime = ensure_runtime(Path(runtime_cache) if runtime_cache else DEFAULT_OUT)
    platform = PLATFORM[fmi_version]
    with tempfile.TemporaryDirectory(prefix="plant_standalone_") as tmp:
        tmp = Path(tmp)
        fmu = slim.build(tmp / "slim", fmi_version)
        lib = compile_shared([HERE / n for n in C_SOURCES[fmi_version]],
                             [GLUE_DIR / "fmi", HERE, HERE.parent / "shim"], tmp / "Plant.so",
                             libs=("-ldl",))
        tree = tmp / "tree"
        with zipfile.ZipFile(fmu) as z:
            z.extractall(tree)
        shutil.rmtree(tree / "binaries")
        (tree / "binaries" / platform).mkdir(parents=True)
        shutil.copy(lib, tree / "binaries" / platform / "Plant.so")
        res = tree / "resources"
        (res / "requirements.txt").unlink(missing_ok=True)
        shutil.copy(SERVER, res / "plant_server.py")
        compile_tree(res)
        entries = sorted(p for p in tree.rglob("*") if p.is_file())
        path = out_dir / NAMES[fmi_version]
        with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
            for f in entries:
                z.writestr(zip_entry(f.relative_to(tree).as_posix()), f.read_bytes())
            for f in sorted(p for p in runtime.rglob("*") if p.is_file()):
                rel = f.relative_to(runtime).as_posix()
                z.writestr(zip_entry(f"resources/python/{rel}", rel == "bin/python3"),
                           f.read_bytes())
    return path
