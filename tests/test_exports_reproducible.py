"""The exported artefacts depend on the sources only: ``cosim export --slim`` in two clones
of the repository (at different paths, built afresh in each) writes byte-identical SSP
packages and single FMUs, and no artefact holds the path of the clone it was made in (the
self-contained plant FMU neither, nor that of the Python it was made from)."""

from __future__ import annotations

import io
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]  # the checkout


def _clone(dest: Path) -> Path:
    """The repository's tracked files (as a fresh clone has them) at ``dest``."""
    files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True,
                           check=True).stdout.decode().split("\0")
    for f in filter(None, files):
        if (ROOT / f).is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / f, dest / f)
    return dest


def _members(data: bytes, name: str = ""):
    """(name, bytes) of every entry of a zip, and of the zips inside it."""
    with zipfile.ZipFile(io.BytesIO(data)) as z:
        for n in z.namelist():
            b = z.read(n)
            yield f"{name}/{n}", b
            if n.endswith((".fmu", ".ssp")):
                yield from _members(b, f"{name}/{n}")


def _no_path_of(where: Path, data: bytes, what: str) -> None:
    needle = str(where).encode()
    found = [n for n, b in _members(data) if needle in b]
    assert not found, f"{what}: {len(found)} entries name {where}, e.g. {found[:3]}"


def test_exports_from_two_clones_are_byte_identical(tmp_path):
    outs = []
    for name in ("a", "clone_b"):
        repo = _clone(tmp_path / name / "repo")
        env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
        env["PYTHONPATH"] = str(repo)  # its own sources, not this checkout's
        res = subprocess.run([sys.executable, "-m", "cosim", "export", "fig13c", "--ssp",
                              "out.ssp", "--fmu", "out.fmu", "--slim"], cwd=repo, env=env,
                             capture_output=True, text=True, timeout=600)
        assert res.returncode == 0, res.stderr[-3000:]
        assert (repo / "build" / "fmus").is_dir()  # built in the clone
        ssp, fmu = (repo / "out.ssp").read_bytes(), (repo / "out.fmu").read_bytes()
        for data, what in ((ssp, "SSP"), (fmu, "single FMU")):
            _no_path_of(repo, data, what)
        outs.append((ssp, fmu))
    assert outs[0][0] == outs[1][0], "the SSP packages differ"
    assert outs[0][1] == outs[1][1], "the single FMUs differ"


def test_the_self_contained_plant_fmu_holds_no_path_of_its_checkout_or_its_python():
    """Neither the checkout nor the building interpreter's prefix or venv: the carried
    interpreter's run paths are $ORIGIN-relative, its compiled-in prefix and build
    configuration neutral (fmus/plant/standalone/runtime.py)."""
    from fmus.plant.standalone.build import ensure_standalone_plant_fmu

    for v in (2, 3):
        fmu = ensure_standalone_plant_fmu(fmi_version=v)
        for where in (ROOT, Path(sys.base_prefix), Path(sys.prefix)):
            _no_path_of(where, fmu.read_bytes(), fmu.name)
