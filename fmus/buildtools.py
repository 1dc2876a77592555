"""What every FMU build uses: the one freshness rule, the C compiler, zipping.

An FMU is rebuilt when it is missing or when the hash of what it is built from changed
(sources, generators, parameter files, tool versions): the hash is kept in a stamp file
beside the FMUs, and the build runs under a file lock in a temporary folder, so parallel
workers never see a half-written FMU. Each FMU has its own build module
(:mod:`controller.build`, :mod:`fmus.plant.build`); ``python -m fmus build`` builds all.
Every build reads its sources from its own package (``Path(__file__)``), so an installed copy
builds like the checkout; :data:`DEFAULT_OUT` is where the FMUs go.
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
from collections.abc import Callable, Iterable
from pathlib import Path


def default_out() -> Path:
    """Where built FMUs go: ``build/fmus/`` of the checkout when the packages run from one
    (the folder beside ``pyproject.toml``), else, for an installed copy, the user's cache
    (``$XDG_CACHE_HOME/redundant-pm-cosim/fmus``, by default ``~/.cache/...``): never into
    site-packages. The sources are read from the packages themselves either way."""
    checkout = Path(__file__).resolve().parents[1]
    if (checkout / "pyproject.toml").is_file() and (checkout / "fmus").is_dir():
        return checkout / "build" / "fmus"
    cache = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(cache) / "redundant-pm-cosim" / "fmus"


DEFAULT_OUT = default_out()


class BuildError(RuntimeError):
    """A build tool failed or is missing; the message carries its command and output."""


def files_hash(files: Iterable[Path], extra: str = "", root: Path | None = None) -> str:
    """SHA-256 over the files' names (relative to ``root``, else the bare name) and bytes."""
    h = hashlib.sha256()
    for f in files:
        name = f.relative_to(root).as_posix() if root is not None else f.name
        h.update(name.encode() + b"\0" + f.read_bytes() + b"\0")
    h.update(extra.encode())
    return h.hexdigest()


def zip_dir(src: Path, fmu: Path) -> None:
    """Zip the contents of ``src`` (sorted, relative paths) into ``fmu``."""
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
        for f in sorted(src.rglob("*")):
            if f.is_file():
                z.write(f, f.relative_to(src).as_posix())


def ensure_fresh(out: Path, name: str, digest: str, targets: list[Path],
                 build: Callable[[Path], None], force: bool = False,
                 info: dict | None = None) -> bool:
    """Run ``build(tmp_dir)`` (which must put ``targets`` in place) unless the stamp
    ``<out>/<name>.stamp.json`` holds ``digest`` and every target exists. True if it built."""
    out.mkdir(parents=True, exist_ok=True)
    stamp = out / f"{name}.stamp.json"
    with open(out / f".{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        try:
            old = json.loads(stamp.read_text()) if stamp.exists() else {}
        except json.JSONDecodeError:
            old = {}
        if not force and old.get("hash") == digest and all(t.exists() for t in targets):
            return False
        with tempfile.TemporaryDirectory(dir=out, prefix=f".build-{name}-") as tmp:
            build(Path(tmp))
        stamp.write_text(json.dumps({"hash": digest, **(info or {})}, indent=1))
    return True


# -std=c99 also means -ffp-contract=off: no fused multiply-add, the same rounding as numpy
CFLAGS = ("-std=c99", "-O2", "-fPIC", "-Wall", "-Wextra", "-Werror", "-fvisibility=hidden")


def compiler() -> str:
    """The machine's C compiler: $CC, else cc, else gcc."""
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not cc:
        raise BuildError("no C compiler found: set CC or install gcc (apt-get install gcc)")
    return cc


def compile_shared(sources: list[Path], include: Path | list[Path], out: Path,
                   libs: tuple[str, ...] = ("-lm",)) -> Path:
    """cc -std=c99 -O2 -fPIC -shared -Wall -Wextra -Werror ... -lm; BuildError on failure."""
    includes = [include] if isinstance(include, Path) else list(include)
    cmd = [compiler(), *CFLAGS, "-shared", *(f"-I{i}" for i in includes), *map(str, sources),
           "-o", str(out), *libs]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise BuildError(f"C compiler failed ({res.returncode}): {' '.join(cmd)}\n"
                         f"{res.stdout}{res.stderr}")
    return out
