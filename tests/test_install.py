"""A plain install carries what it builds from: the package built as a wheel (what
``pip install .`` does, not editable) into a fresh venv, then ``cosim build`` run from another
folder builds every FMU from the installed copy alone, into the user's cache, not into
site-packages.

Fast and offline: the wheel is built by this venv's setuptools (the dev extra), installed with
``--no-deps --no-index``, and the fresh venv sees this venv's dependencies (numpy, exudyn,
fmpy, pythonfmu) through a path file, which does not carry this checkout's editable install.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("models", "fmus", "controller", "cosim")
#: every FMU (and the multi-rate adapter's library) of ``cosim build``
BUILT = ["Controller_fmi2.fmu", "Controller_fmi3.fmu", "Trajectory_fmi2.fmu",
         "Trajectory_fmi3.fmu", "MultiRate.so", "Plant.fmu", "Plant_fmi3.fmu"]


def _run(cmd, **kw) -> subprocess.CompletedProcess:
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=600, **kw)
    assert res.returncode == 0, f"{' '.join(map(str, cmd))}\n{res.stdout}\n{res.stderr}"
    return res


def _wheel(tmp: Path) -> Path:
    """The project's wheel, built from a copy of what the repository ships (the checkout stays
    clean: no build/lib, no stale files in the wheel)."""
    src = tmp / "src"
    for pkg in PACKAGES:
        shutil.copytree(ROOT / pkg, src / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    for f in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / f, src / f)
    _run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation",
          "--wheel-dir", str(tmp / "wheel"), str(src)])
    (wheel,) = (tmp / "wheel").glob("*.whl")
    return wheel


def test_an_installed_copy_builds_every_fmu_from_any_folder(tmp_path):
    wheel = _wheel(tmp_path)
    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)])
    python = venv / "bin" / "python"
    _run([sys.executable, "-m", "pip", "--python", str(python), "install", "-q", "--no-deps",
          "--no-index", str(wheel)])
    purelib = Path(_run([python, "-c", "import sysconfig; print(sysconfig.get_paths()"
                                       "['purelib'])"]).stdout.strip())
    (purelib / "deps_of_the_test_venv.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")

    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache")
    where = _run([python, "-c", "import controller, cosim, fmus, models; print(*(m.__file__ "
                                "for m in (controller, cosim, fmus, models)))"],
                 cwd=work, env=env).stdout.split()
    assert all(Path(f).is_relative_to(purelib) for f in where), where  # not the checkout

    res = _run([venv / "bin" / "cosim", "build"], cwd=work, env=env)
    out = tmp_path / "cache" / "redundant-pm-cosim" / "fmus"
    paths = [Path(line.split()[-1]) for line in res.stdout.splitlines()]  # the path is last
    assert [p.name for p in paths] == BUILT
    assert all(p.parent == out and p.stat().st_size > 0 for p in paths), paths
    assert not list(purelib.rglob("*.fmu")) and not (purelib / "build").exists()
    assert not list(work.iterdir())
