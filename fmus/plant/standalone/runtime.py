"""The Python the self-contained plant FMU carries: a pruned, relocatable copy of the building
interpreter (CPython with a shared libpython) with exudyn, numpy and pythonfmu/pythonfmu3's
Python parts, and every shared library they load that is not glibc's.

    python/bin/python3                      the interpreter (runs with PYTHONHOME=python/)
    python/lib/libpython3.X.so.1.0, lib*.so the libraries, found through LD_LIBRARY_PATH
                                            (and the run paths, $ORIGIN-relative)
    python/lib/python3.X/                   the standard library (no tests, no GUI, no
                                            ensurepip, no static library), lib-dynload
    python/lib/python3.X/site-packages/     exudyn (its baseline module), numpy, pythonfmu(3)

The plant process is started with that environment by the FMU's library only (the host's
environment is untouched). What is left out of the standard library and of the packages is in
:data:`STDLIB_SKIP`, :data:`DYNLOAD_SKIP` and :data:`PACKAGES`; the plant's own modules are
checked to import with it in tests/test_plant_standalone.py. No file names the building
machine's paths (:func:`neutralise_build_paths`).
"""

from __future__ import annotations

import fnmatch
import hashlib
import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

#: top-level entries of the standard library left out
STDLIB_SKIP = ("test", "idlelib", "tkinter", "turtledemo", "turtle.py", "lib2to3", "ensurepip",
               "pydoc_data", "distutils", "site-packages", "sqlite3", "curses", "venv",
               "msilib", "dbm", "config-3.*", "__pycache__", "__phello__", "xmlrpc",
               "wsgiref", "pydoc.py", "doctest.py", "asyncio", "multiprocessing")
#: anywhere below: test folders and caches
TREE_SKIP = ("tests", "test", "__pycache__", "*.pyc", "idle_test")
#: extension modules left out: tests, GUI, terminal, and those that need OpenSSL, sqlite,
#: liblzma, libbz2, libuuid (their Python modules fall back or are not used by the plant)
DYNLOAD_SKIP = ("_test*", "_ctypes_test*", "_tkinter*", "xxlimited*", "_xxtestfuzz*",
                "_curses*", "readline*", "nis*", "spwd*", "ossaudiodev*", "audioop*",
                "_sqlite3*", "_ssl*", "_hashlib*", "_lzma*", "_bz2*", "_uuid*", "_dbm*",
                "_gdbm*", "_crypt*", "_xxsubinterpreters*", "_asyncio*", "_multiprocessing*",
                "_posixshmem*")
#: the packages carried, each with what is left out of it
PACKAGES = {
    "numpy": ("tests", "f2py", "_pyinstaller", "include", "*.pyi", "*.pxd", "*.h", "*.c",
              "doc", "typing"),
    "numpy.libs": (),
    "exudyn": ("exudynCPPfast*", "*.pyi", "tests"),  # exudyn loads the baseline module
    "exudyn.libs": (),
    "pythonfmu": ("resources", "tests"),  # the Python slave classes only
    "pythonfmu3": ("resources", "tests", "pythonfmu-export"),
}
#: libraries every Linux has (glibc): never carried
SYSTEM = ("linux-vdso", "ld-linux", "libc.so", "libm.so", "libpthread.so", "libdl.so",
          "librt.so", "libutil.so", "libresolv.so")


def _skip(name: str, patterns) -> bool:
    return any(fnmatch.fnmatch(name, p) for p in patterns)


def _copy_tree(src: Path, dst: Path, skip=()) -> None:
    def ignore(folder, names):
        return [n for n in names if _skip(n, (*skip, *TREE_SKIP))]

    shutil.copytree(src, dst, ignore=ignore, symlinks=False)


def _site_packages() -> Path:
    import numpy

    return Path(numpy.__file__).resolve().parents[1]


def _elf_files(root: Path) -> list[Path]:
    out = []
    for f in sorted(root.rglob("*")):
        if f.is_file() and not f.is_symlink():
            with open(f, "rb") as fh:
                if fh.read(4) == b"\x7fELF":
                    out.append(f)
    return out


def _needed(elf: Path, env: dict) -> dict[str, Path]:
    """The libraries ``elf`` loads (ldd), by name -> resolved path."""
    res = subprocess.run(["ldd", str(elf)], capture_output=True, text=True, env=env)
    libs = {}
    for line in res.stdout.splitlines():
        m = re.match(r"\s*(\S+) => (\S+) \(", line)
        if m and m.group(2) != "not":
            libs[m.group(1)] = Path(m.group(2))
    return libs


def interpreter() -> tuple[Path, Path, str]:
    """(the interpreter's executable, its libpython, 'python3.X') of the running Python."""
    exe = Path(getattr(sys, "_base_executable", sys.executable)).resolve()
    libdir = Path(sysconfig.get_config_var("LIBDIR"))
    soname = sysconfig.get_config_var("INSTSONAME")
    lib = libdir / soname if soname else None
    if not sysconfig.get_config_var("Py_ENABLE_SHARED") or lib is None or not lib.exists():
        raise RuntimeError(f"the self-contained plant FMU needs a CPython built with a shared "
                           f"libpython (--enable-shared); {exe} has none")
    return exe, lib, f"python{sys.version_info.major}.{sys.version_info.minor}"


def build_runtime(dest: Path) -> Path:
    """Write the runtime into ``dest`` (which must not exist) and return it."""
    exe, libpython, pyname = interpreter()
    stdlib = Path(sysconfig.get_paths()["stdlib"])
    dest.mkdir(parents=True)
    (dest / "bin").mkdir()
    shutil.copy(exe, dest / "bin" / "python3")
    lib = dest / "lib"
    lib.mkdir()
    shutil.copy(libpython, lib / libpython.name)
    _copy_tree(stdlib, lib / pyname, skip=STDLIB_SKIP)
    dynload = lib / pyname / "lib-dynload"
    for f in list(dynload.iterdir()):
        if _skip(f.name, DYNLOAD_SKIP):
            f.unlink()
    site = lib / pyname / "site-packages"
    site.mkdir()
    src = _site_packages()
    for name, skip in PACKAGES.items():
        if (src / name).exists():
            _copy_tree(src / name, site / name, skip=skip)
    # every library an ELF file loads that is neither glibc's nor carried already
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "LD_LIBRARY_PATH": str(lib)}
    carried = {f.name for f in _elf_files(dest)}
    todo = _elf_files(dest)
    while todo:
        elf = todo.pop()
        for name, path in _needed(elf, env).items():
            if name in carried or _skip(name, [f"{s}*" for s in SYSTEM]):
                continue
            shutil.copy(path.resolve(), lib / name)
            carried.add(name)
            todo.append(lib / name)
    # libpython's debug symbols out (~17 MB; the wheels' libraries are left as they are:
    # auditwheel's patched ones break when stripped)
    if shutil.which("strip"):
        subprocess.run(["strip", "--strip-debug", str(lib / libpython.name)], check=True)
    neutralise_build_paths(dest, sys.base_prefix)
    compile_tree(dest)
    for f in dest.rglob("*"):
        if f.is_file():
            f.chmod(0o755 if f == dest / "bin" / "python3" else 0o644)
    return dest


def compile_tree(root: Path) -> None:
    """Byte-compile every module under ``root`` (unchecked-hash .pyc: valid wherever the FMU
    is unpacked, whatever the files' times; the same bytes on every build); the .pyc name
    their source relative to ``root``, no machine path (Python shows the real path in
    tracebacks)."""
    import compileall
    import py_compile

    ok = compileall.compile_dir(str(root), quiet=2, stripdir=str(root),
                                invalidation_mode=py_compile.PycInvalidationMode.UNCHECKED_HASH,
                                workers=1)
    if not ok:
        raise RuntimeError(f"byte-compiling {root} failed")


def runtime_key() -> str:
    """What the runtime is made of: the interpreter, the carried packages' versions and this
    file; a runtime folder is reused while the key holds."""
    from importlib.metadata import version

    exe, libpython, _ = interpreter()
    h = hashlib.sha256(Path(__file__).read_bytes())
    h.update(f"{sys.version} {exe} {libpython.stat().st_size}".encode())
    for d in ("exudyn", "numpy", "pythonfmu", "pythonfmu3"):
        h.update(f"{d}=={version(d)}".encode())
    return h.hexdigest()[:16]


def ensure_runtime(cache: Path) -> Path:
    """The runtime folder under ``cache`` (``plant-python-<key>``), built if missing."""
    import fcntl
    import tempfile

    cache.mkdir(parents=True, exist_ok=True)
    target = cache / f"plant-python-{runtime_key()}"
    with open(cache / ".plant-python.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not target.exists():
            with tempfile.TemporaryDirectory(dir=cache, prefix=".plant-python-") as tmp:
                build_runtime(Path(tmp) / "python").rename(target)
            for old in cache.glob("plant-python-*"):  # the runtimes of other keys
                if old != target:
                    shutil.rmtree(old, ignore_errors=True)
    return target


# ---- no path of the building machine in the runtime ---------------------------------------
#: what the build prefix is replaced with where the runtime's files name it: CPython's
#: default prefix (only a fallback: the plant process runs with PYTHONHOME set)
NEUTRAL_PREFIX = "/usr/local"


def _elf_runpath(data: bytearray) -> tuple[int, int] | None:
    """(file offset, length) of the DT_RUNPATH or DT_RPATH string of an ELF64
    little-endian file, or None."""
    import struct

    if data[:4] != b"\x7fELF" or data[4] != 2 or data[5] != 1:
        return None
    phoff, = struct.unpack_from("<Q", data, 0x20)
    phentsize, phnum = struct.unpack_from("<HH", data, 0x36)
    loads, dynamic = [], None
    for k in range(phnum):
        p_type, _, p_offset, p_vaddr, _, p_filesz = struct.unpack_from(
            "<IIQQQQ", data, phoff + k * phentsize)
        if p_type == 1:
            loads.append((p_vaddr, p_offset, p_filesz))
        elif p_type == 2:
            dynamic = (p_offset, p_filesz)
    if dynamic is None:
        return None
    tags = {}
    for k in range(dynamic[1] // 16):
        tag, val = struct.unpack_from("<qQ", data, dynamic[0] + 16 * k)
        if tag == 0:
            break
        tags.setdefault(tag, val)
    path = tags.get(29, tags.get(15))  # DT_RUNPATH, else DT_RPATH
    if path is None or 5 not in tags:
        return None
    strtab = next(off + tags[5] - va for va, off, size in loads if va <= tags[5] < va + size)
    start = strtab + path
    return start, data.index(b"\0", start) - start


def _neutral(prefix: str) -> str:
    """:data:`NEUTRAL_PREFIX` in place of ``prefix``'s folder, as long as ``prefix``, its last
    component kept where it was: the linker merges a string into the tail of a longer one
    (pyenv's prefix ends with PY_VERSION, and libpython's version string is that tail)."""
    head, tail = prefix.rsplit("/", 1)
    if len(head) < len(NEUTRAL_PREFIX):
        raise RuntimeError(f"the build prefix {prefix} is too short to be replaced in place")
    return NEUTRAL_PREFIX + "/" * (len(head) - len(NEUTRAL_PREFIX)) + "/" + tail


def neutralise_build_paths(dest: Path, prefix: str) -> None:
    """Take the building machine's paths (``prefix``: the interpreter's base prefix) out of
    the runtime ``dest``: an absolute run path of an ELF file becomes ``$ORIGIN``-relative
    (its libraries are in ``lib/``; empty where that does not fit in place), libpython's
    compiled-in prefix (a fallback only: the plant process runs with PYTHONHOME) and the
    build configuration (``_sysconfigdata``) name :data:`NEUTRAL_PREFIX`. Raises if a file
    still names ``prefix``, or if the interpreter then reports another version than this
    one. (A run path's string is not a tail of another: the names beside it in the dynamic
    string table are libraries, symbols and versions.)"""
    lib = dest / "lib"
    for f in _elf_files(dest):
        data = bytearray(f.read_bytes())
        found = _elf_runpath(data)
        if found is None:
            continue
        start, n = found
        old = data[start:start + n].decode()
        keep = [e for e in old.split(":") if e and not e.startswith("/")]
        rel = os.path.relpath(lib, f.parent)
        new = ":".join(["$ORIGIN" if rel == "." else f"$ORIGIN/{rel}", *keep])
        if len(new) > n:
            new = ":".join(keep) if len(":".join(keep)) <= n else ""
        if new != old:
            data[start:start + n] = new.encode().ljust(n, b"\0")
        marker = b"\0" + prefix.encode() + b"\0"  # a compiled-in C string: the prefix itself
        if marker in data:
            i = data.index(marker) + 1
            data[i:i + len(prefix)] = _neutral(prefix).encode()
        f.write_bytes(bytes(data))
    for f in lib.glob("python3.*/_sysconfigdata_*.py"):
        f.write_text(f.read_text().replace(prefix, NEUTRAL_PREFIX))
    left = [str(f.relative_to(dest)) for f in sorted(dest.rglob("*"))
            if f.is_file() and prefix.encode() in f.read_bytes()]
    if left:
        raise RuntimeError(f"the runtime still names the build prefix {prefix}: {left[:5]}")
    env = {"PATH": "/usr/bin:/bin", "PYTHONHOME": str(dest), "LD_LIBRARY_PATH": str(lib)}
    res = subprocess.run([str(dest / "bin" / "python3"), "-I", "-B", "-c",
                          "import sys; print(sys.version)"], env=env, capture_output=True,
                         text=True)
    if res.stdout.strip() != sys.version:
        raise RuntimeError(f"the runtime's interpreter broke when its build paths were "
                           f"replaced: {res.stdout.strip()!r} {res.stderr[-500:]}")
