"""Build the controller FMUs (FMI 2.0 and 3.0 co-simulation) from controller/*.c.

:func:`ensure_controller_fmus` is what the co-simulation calls: it rebuilds only when the
FMUs are missing or the hash of the C sources, the generators and the parameter file
changed, under a file lock so that parallel workers never see a half-written FMU.

Layout of each FMU (``build/fmus/Controller_fmi2.fmu``, ``Controller_fmi3.fmu``)::

    modelDescription.xml
    binaries/linux64/Controller.so        (FMI 2)  | binaries/x86_64-linux/Controller.so
    sources/*.c *.h variables.h           (FMI 2 lists them in modelDescription.xml;
    sources/buildDescription.xml           FMI 3 describes the build here)
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import shutil
import subprocess
import tempfile
import zipfile
from pathlib import Path

from models.parameters import DEFAULT_PARAMS, load_params

from .controller import describe
from .controller.variables import variables_header

ROOT = Path(__file__).resolve().parents[1]
CONTROLLER = ROOT / "controller"
DEFAULT_OUT = ROOT / "build" / "fmus"
FMI_HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h",
               "fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")
MODEL_HEADERS = ("config.h", "model.h", "cosimulation.h")
PLATFORM = {2: "linux64", 3: "x86_64-linux"}
CFLAGS = ("-std=c99", "-O2", "-fPIC", "-Wall", "-Wextra", "-Werror", "-fvisibility=hidden")


class BuildError(RuntimeError):
    """The C compiler failed or is missing; the message carries its command and output."""


def compiler() -> str:
    """The machine's C compiler: $CC, else cc, else gcc."""
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not cc:
        raise BuildError("no C compiler found: set CC or install gcc (apt-get install gcc)")
    return cc


def _inputs() -> list[Path]:
    files = [CONTROLLER / f for f in (*describe.C_SOURCES, *describe.GLUE.values(),
                                      *MODEL_HEADERS)]
    files += [CONTROLLER / "fmi" / h for h in FMI_HEADERS]
    gen = ROOT / "fmus" / "controller"
    files += [gen / "variables.py", gen / "describe.py", Path(__file__)]
    return files


def source_hash(params_path: str | Path | None = None) -> str:
    """SHA-256 over the C sources, the generators, the parameter file and the compiler."""
    h = hashlib.sha256()
    for f in [*_inputs(), Path(params_path or DEFAULT_PARAMS)]:
        h.update(f.name.encode() + b"\0" + f.read_bytes() + b"\0")
    h.update(compiler().encode() + b"\0" + " ".join(CFLAGS).encode())
    return h.hexdigest()


def _token(digest: str) -> str:
    d = digest[:32]
    return f"{{{d[:8]}-{d[8:12]}-{d[12:16]}-{d[16:20]}-{d[20:32]}}}"


def write_sources(dest: Path, fmi_version: int, params_path=None, token: str | None = None
                  ) -> list[Path]:
    """Copy the C sources of one FMI version plus the generated variables.h into dest."""
    p = load_params(params_path)
    token = token or _token(source_hash(params_path))
    dest.mkdir(parents=True, exist_ok=True)
    names = [*describe.C_SOURCES, describe.GLUE[fmi_version], *MODEL_HEADERS]
    for n in names:
        shutil.copy2(CONTROLLER / n, dest / n)
    for hdr in FMI_HEADERS:
        if hdr.startswith(f"fmi{fmi_version}"):
            shutil.copy2(CONTROLLER / "fmi" / hdr, dest / hdr)
    (dest / "variables.h").write_text(variables_header(p, token), encoding="utf-8")
    return [dest / n for n in (*describe.C_SOURCES, describe.GLUE[fmi_version])]


def compile_shared(sources: list[Path], include: Path, out: Path) -> Path:
    """cc -std=c99 -O2 -fPIC -shared -Wall -Wextra -Werror ... -lm; BuildError on failure."""
    cmd = [compiler(), *CFLAGS, "-shared", f"-I{include}", *map(str, sources), "-o", str(out),
           "-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise BuildError(f"C compiler failed ({res.returncode}): {' '.join(cmd)}\n"
                         f"{res.stdout}{res.stderr}")
    return out


def _zip_dir(src: Path, fmu: Path) -> None:
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
        for f in sorted(src.rglob("*")):
            if f.is_file():
                z.write(f, f.relative_to(src).as_posix())


def _build_one(work: Path, fmi_version: int, params_path, token: str) -> Path:
    p = load_params(params_path)
    root = work / f"fmi{fmi_version}"
    srcs = write_sources(root / "sources", fmi_version, params_path, token)
    if fmi_version == 2:
        md = describe.model_description_fmi2(p, token)
    else:
        md = describe.model_description_fmi3(p, token)
        (root / "sources" / "buildDescription.xml").write_text(
            describe.build_description_fmi3(), encoding="utf-8")
    (root / "modelDescription.xml").write_text(md, encoding="utf-8")
    bindir = root / "binaries" / PLATFORM[fmi_version]
    bindir.mkdir(parents=True)
    compile_shared(srcs, root / "sources", bindir / f"{describe.MODEL_IDENTIFIER}.so")
    fmu = work / f"{describe.MODEL_IDENTIFIER}_fmi{fmi_version}.fmu"
    _zip_dir(root, fmu)
    return fmu


def ensure_controller_fmus(out_dir: str | Path | None = None,
                           params_path: str | Path | None = None,
                           force: bool = False) -> dict[str, Path]:
    """Paths {"fmi2": ..., "fmi3": ...} of up-to-date controller FMUs, built if needed."""
    out = Path(out_dir) if out_dir is not None else DEFAULT_OUT
    out.mkdir(parents=True, exist_ok=True)
    digest = source_hash(params_path)
    paths = {f"fmi{v}": out / f"{describe.MODEL_IDENTIFIER}_fmi{v}.fmu" for v in (2, 3)}
    stamp = out / f"{describe.MODEL_IDENTIFIER}.stamp.json"
    with open(out / ".controller.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            old = json.loads(stamp.read_text()) if stamp.exists() else {}
        except json.JSONDecodeError:
            old = {}
        if not force and old.get("hash") == digest and all(p.exists() for p in paths.values()):
            return paths
        with tempfile.TemporaryDirectory(dir=out, prefix=".build-") as tmp:
            token = _token(digest)
            for v in (2, 3):
                fmu = _build_one(Path(tmp), v, params_path, token)
                os.replace(fmu, paths[f"fmi{v}"])
        stamp.write_text(json.dumps({"hash": digest, "token": token,
                                     "params": str(params_path or DEFAULT_PARAMS)}, indent=1))
    return paths


def build_driver(fmi_version: int, out_dir: str | Path, extra_flags: tuple[str, ...] = ("-g",)
                 ) -> Path:
    """Compile controller/tests/driver_fmi{2,3}.c with the model and the glue, statically.

    Used by the memory-check test and the benchmark: no shared library, no importer.
    """
    out = Path(out_dir)
    src = out / f"sources_fmi{fmi_version}"
    srcs = write_sources(src, fmi_version)
    driver = CONTROLLER / "tests" / f"driver_fmi{fmi_version}.c"
    exe = out / f"driver_fmi{fmi_version}"
    flags = [f for f in CFLAGS if f not in ("-fPIC", "-fvisibility=hidden")]
    cmd = [compiler(), *flags, *extra_flags, f"-I{src}", *map(str, srcs), str(driver), "-o",
           str(exe), "-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise BuildError(f"C compiler failed ({res.returncode}): {' '.join(cmd)}\n"
                         f"{res.stdout}{res.stderr}")
    return exe
