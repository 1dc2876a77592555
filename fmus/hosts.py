"""The FMU hosts besides fmpy, found once for the tests, the benchmarks and the handoff: the
Rust ``fmi-sim`` (cargo), the ``ecos`` CLI of the ecospy wheel, and the environment a
non-Python host needs to run the plant FMU (:func:`python_host_env`)."""

from __future__ import annotations

import os
import shutil
import stat
import sys
import sysconfig
from pathlib import Path


def python_host_env(base: dict | None = None) -> dict:
    """The environment a non-Python host (ecos, fmi-sim, a C test bench) needs to run the
    plant FMU: libpython preloaded, and this interpreter's home and site-packages, where
    pythonfmu, exudyn, numpy and scipy are; ``base`` (else ``os.environ``) for the rest."""
    libdir, soname = sysconfig.get_config_var("LIBDIR"), sysconfig.get_config_var("INSTSONAME")
    env = dict(os.environ if base is None else base)
    env.update(LD_PRELOAD=os.path.join(libdir, soname), PYTHONHOME=sys.base_prefix,
               PYTHONPATH=sysconfig.get_paths()["purelib"])
    return env


def fmi_sim() -> str | None:
    """The ``fmi-sim`` binary: on PATH, else in cargo's bin ($CARGO_HOME, else ~/.cargo);
    None if it is not installed (``cargo install fmi-sim --version 0.7.0 --locked``)."""
    found = shutil.which("fmi-sim")
    cargo = Path(os.environ.get("CARGO_HOME", Path.home() / ".cargo")) / "bin" / "fmi-sim"
    return found or (str(cargo) if cargo.exists() else None)


def ecos(dest: str | Path) -> str | None:
    """The ecos CLI of the ecospy wheel, copied into the folder ``dest`` with its exec bit
    (the wheel ships it without one); None if ecospy is not installed."""
    try:
        import ecospy
    except ImportError:
        return None
    src = Path(ecospy.__file__).parent / "binaries" / "ecos"
    if not src.exists():
        return None
    exe = Path(dest) / "ecos"
    shutil.copy2(src, exe)
    exe.chmod(exe.stat().st_mode | stat.S_IXUSR)
    return str(exe)
