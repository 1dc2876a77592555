"""The FMU hosts besides fmpy, found once for the tests, the benchmarks and the handoff: the
Rust ``fmi-sim`` (cargo), the ``ecos`` CLI of the ecospy wheel, and the environment a
non-Python host needs to run the plant FMU (:func:`python_host_env`), and :func:`run_ecos`,
which fails where ecos does not: on an FMU that could not instantiate."""

from __future__ import annotations

import os
import shutil
import stat
import subprocess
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


#: how the slim plant's lines on stderr begin when it cannot instantiate (no Python, another
#: Python, an import failed: fmus/plant/shim/slim_needs.h)
SLIM_FAILED = "Plant FMU (slim): "


class HostRunFailed(RuntimeError):
    """A host's run failed; the message holds its exit status and what the FMUs said."""


def run_ecos(cmd: list[str], **kw) -> subprocess.CompletedProcess:
    """Run the ecos CLI (``cmd``: the binary, then its arguments; ``kw`` for subprocess.run)
    and raise HostRunFailed if it exits non-zero or an FMU said it could not instantiate.
    ecos 0.7.2 does not stop at a failed fmi2Instantiate: it shows no logger message, runs
    on with that FMU's variables 0.0 and exits 0 (or, at the package's own step, dies of
    SIGFPE after its first rows); only the FMU's own line on stderr tells."""
    res = subprocess.run(cmd, capture_output=True, text=True, **kw)
    said = [ln for ln in res.stderr.splitlines() if ln.startswith(SLIM_FAILED)]
    if res.returncode != 0 or said:
        raise HostRunFailed(f"ecos exited with {res.returncode}"
                            + (f"; an FMU failed: {said[0]}" if said else "")
                            + f"\n{res.stderr[-2000:]}")
    return res
