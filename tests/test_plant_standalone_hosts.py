"""The self-contained plant on hosts without our Python (fmus/plant/standalone):

* a host with no Python at all: every Python installation and libpython hidden in a private
  mount namespace, the environment only PATH and HOME. fmi-sim runs the single FMU of fig13c
  to 6 s equal to fmpy's run of the same FMU (1e-6 N), and ecos runs the exported SSP of a
  Jacobi copy of fig13c equal to ``cosim run`` of it (1e-3 N);
* fmpy under a Python of another minor version (3.12 or 3.13, from pyenv) runs the single FMU
  and the plant FMU equal to this Python's results (1e-9).
"""

from __future__ import annotations

import csv
import dataclasses
import glob
import os
import shlex
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from test_handoff import read_ecos_csv

from cosim.engine.run import RECORD, ensure_fmus, run_scenario
from cosim.engine.scenario import load_scenario
from fmus.hosts import SLIM_FAILED, HostRunFailed, ecos, fmi_sim, run_ecos
from models.signals import INTERNAL

FORCES = [f"plant.{n}" for n in INTERNAL]
STEP = 0.01  # the hosts' communication step and output interval


@pytest.fixture(scope="module")
def fmus() -> dict[str, Path]:
    """The system's FMUs with the self-contained plant."""
    from fmus.plant.standalone.build import ensure_standalone_plant_fmu

    return {**ensure_fmus(), "plant": ensure_standalone_plant_fmu()}


def _python_places() -> tuple[list[str], list[str]]:
    """(folders, files) that make a Python on this machine: installations, venvs, libpython."""
    home = Path.home()
    dirs = {sys.prefix, sys.base_prefix, str(home / ".pyenv"), str(home / ".local/lib"),
            *glob.glob("/usr/lib/python3*"), *glob.glob("/usr/local/lib/python3*"),
            *glob.glob("/usr/lib/python2*"), *glob.glob("/opt/python*")}
    files = {*glob.glob("/usr/lib/*/libpython*"), *glob.glob("/usr/lib/libpython*"),
             *glob.glob("/usr/local/lib/libpython*"), *glob.glob("/usr/bin/python*"),
             *glob.glob("/usr/local/bin/python*")}
    dirs = sorted(os.path.realpath(d) for d in dirs if os.path.isdir(d))
    outer = [d for d in dirs if not any(d.startswith(o + "/") for o in dirs)]
    files = {os.path.realpath(f) for f in files if os.path.exists(f)}  # links: their targets
    return outer, sorted(f for f in files if not any(f.startswith(o + "/") for o in outer))


def without_python(cmd: list[str], cwd: Path, timeout: float = 600):
    """Run ``cmd`` in a private mount namespace where every Python is hidden (tmpfs over the
    folders, /dev/null over the files), with the environment PATH and HOME only."""
    if shutil.which("unshare") is None:
        pytest.skip("unshare (util-linux) is not installed")
    probe = subprocess.run(["unshare", "-m", "true"], capture_output=True, text=True)
    if probe.returncode != 0:
        pytest.skip(f"no private mount namespace here (unshare -m: {probe.stderr.strip()}; "
                    f"it needs root or user namespaces)")
    dirs, files = _python_places()
    script = "\n".join([
        "set -e",
        "mount --make-rprivate /",
        *(f"mount -t tmpfs tmpfs {shlex.quote(d)}" for d in dirs),
        *(f"mount --bind /dev/null {shlex.quote(f)}" for f in files if os.path.isfile(f)),
        # the check that there is no Python left to find
        "for p in python python3 python3.11 python3.12; do "
        "if command -v $p >/dev/null 2>&1 && $p -c 1 >/dev/null 2>&1; then "
        "echo \"a Python is still visible: $p\" >&2; exit 97; fi; done",
        'exec env -i PATH="$HOST_PATH" HOME="$HOME" "$@"',
    ])
    env = {"HOST_PATH": "/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin",
           "HOME": str(Path.home()), "PATH": os.environ["PATH"]}
    res = subprocess.run(["unshare", "-m", "bash", "-c", script, "hide", *cmd], cwd=cwd,
                         env=env, capture_output=True, text=True, timeout=timeout)
    assert res.returncode != 97, res.stderr
    return res


def test_fmi_sim_without_python_runs_the_single_fmu_of_fig13c_as_fmpy(fmus, tmp_path):
    from fmpy import simulate_fmu

    from cosim.handoff.export import export_fmu

    exe = fmi_sim()
    if exe is None:
        pytest.skip("fmi-sim is not installed: run bash .ci/run once, or apt-get install "
                    "libclang-dev && cargo install fmi-sim --version 0.7.0 --locked")
    sc = load_scenario("fig13c")
    fmu = export_fmu(sc, tmp_path / "fig13c.fmu", fmus)
    local = tmp_path / "fmi-sim"
    local.mkdir()
    shutil.copy2(exe, local / "fmi-sim")  # the host, outside the hidden folders
    out = tmp_path / "out.csv"
    res = without_python([str(local / "fmi-sim"), "--model", str(fmu), "-o", str(out),
                          "co-simulation", "--step", repr(STEP), "-s", "0", "-f",
                          repr(sc.end_time_s)], tmp_path)
    assert res.returncode == 0 and out.exists(), res.stderr[-3000:]
    with out.open() as fh:
        rows = list(csv.DictReader(fh))
    ref = simulate_fmu(str(fmu), stop_time=sc.end_time_s, step_size=STEP,
                       output_interval=STEP, output=list(RECORD))
    assert len(rows) >= len(ref) and float(rows[-1]["time"]) >= sc.end_time_s - 1e-9
    theirs = {col: np.array([float(r[col]) for r in rows[:len(ref)]]) for col in rows[0]}
    assert np.abs(theirs["time"] - ref["time"]).max() < 1e-9
    for col in FORCES:
        assert col in theirs, f"{col} is not an output of the single FMU"
        assert np.abs(theirs[col] - ref[col]).max() <= 1e-6, col
    for col in RECORD:  # the other outputs too, at fmi-sim's 17 digits
        assert np.abs(theirs[col] - ref[col]).max() <= 1e-9, col
    assert np.ptp(ref["plant.f_i1"]) > 1.0  # the internal force control really acted


def test_ecos_without_python_runs_the_jacobi_package_of_fig13c_as_cosim_run(fmus, tmp_path,
                                                                             ecos_cli):
    from cosim.handoff.export import export_ssp

    exe = ecos_cli
    import ecospy

    for f in (Path(ecospy.__file__).parent / "binaries").iterdir():  # its libraries too
        if f.is_file() and not (tmp_path / f.name).exists():
            shutil.copy2(f, tmp_path / f.name)
    sc = dataclasses.replace(load_scenario("fig13c"), coupling="jacobi")
    path = export_ssp(sc, tmp_path / "fig13c.ssp", fmus)
    out = tmp_path / "fig13c.csv"
    n = round(sc.end_time_s / STEP)
    res = without_python([exe, "simulate", "--path", str(path), "--stepSize", repr(STEP),
                          "--stopTime", repr(sc.end_time_s), "--noParallel", "--parameterSet",
                          "scenario"], tmp_path)
    # rows at 0 .. 5.99 s (ecos sums its steps: it may take one more, to 6.0 s)
    assert out.exists() and len(out.read_text().splitlines()) >= n + 1, (
        f"exit {res.returncode}\n{res.stdout[-2000:]}\n{res.stderr[-3000:]}")
    theirs = {k: v[:n] for k, v in read_ecos_csv(out).items()}
    mine = run_scenario(sc, tmp_path / "ours", ensure_fmus(), progress=False).series
    assert np.abs(theirs["time"] - mine["time"][:n]).max() < 1e-9
    for col in FORCES:
        assert np.abs(theirs[col] - mine[col][:n]).max() <= 1e-3, col
    assert np.ptp(mine["plant.f_i1"][:n]) > 1.0


OTHER_MINORS = ("3.12", "3.13")
OTHER_RUN = textwrap.dedent("""
    # the single FMU and the plant FMU in this (other) Python's fmpy; columns to an .npz
    import json, sys
    import numpy as np
    from fmpy import simulate_fmu
    single, plant, out, record, outputs = sys.argv[1:6]
    res = {}
    r = simulate_fmu(single, stop_time=0.4, step_size=0.01, output_interval=0.01,
                     output=json.loads(record))
    res.update({"single:" + n: r[n] for n in r.dtype.names})
    r = simulate_fmu(plant, stop_time=0.3, output_interval=0.02, output=json.loads(outputs),
                     start_values={"z0_m": 0.09, "eta0_rad": 0.1})
    res.update({"plant:" + n: r[n] for n in r.dtype.names})
    np.savez(out, **res)
    print(sys.version.split()[0])
""")


def _other_python() -> str | None:
    """An interpreter of another minor version than this one: pyenv's, else on PATH."""
    roots = [os.environ.get("PYENV_ROOT", ""), str(Path.home() / ".pyenv")]
    for minor in OTHER_MINORS:
        if minor == f"{sys.version_info.major}.{sys.version_info.minor}":
            continue
        for root in filter(None, roots):
            found = sorted(glob.glob(f"{root}/versions/{minor}.*/bin/python{minor}"))
            if found:
                return found[-1]
        if shutil.which(f"python{minor}"):
            return shutil.which(f"python{minor}")
    return None


@pytest.fixture(scope="module")
def other_python(tmp_path_factory) -> str:
    """A venv of another Python minor version with fmpy (this one's version) and numpy,
    kept under build/hosts/ (made once: ~30 s with pip's cache)."""
    from importlib.metadata import version

    from fmus.buildtools import DEFAULT_OUT

    exe = _other_python()
    if exe is None:
        pytest.skip(f"no Python {' or '.join(OTHER_MINORS)} here (pyenv install 3.12)")
    minor = subprocess.run([exe, "-c", "import sys; print(*sys.version_info[:2], sep='.')"],
                           capture_output=True, text=True, check=True).stdout.strip()
    venv = DEFAULT_OUT.parent / "hosts" / f"python{minor}"
    python = venv / "bin" / "python"
    if not python.exists():
        subprocess.run([exe, "-m", "venv", "--clear", str(venv)], check=True)
        res = subprocess.run([str(python), "-m", "pip", "install", "-q",
                              f"fmpy=={version('fmpy')}", "numpy"], capture_output=True,
                             text=True)
        if res.returncode != 0:
            shutil.rmtree(venv, ignore_errors=True)
            raise AssertionError(f"pip install fmpy numpy in Python {minor}:\n"
                                 f"{res.stdout[-1500:]}{res.stderr[-1500:]}")
    return str(python)


def test_fmpy_of_another_python_runs_the_single_fmu_and_the_plant_as_this_one(fmus, tmp_path,
                                                                              other_python):
    import json

    from fmpy import simulate_fmu

    from cosim.handoff.export import export_fmu
    from models.signals import JOINTS, POSE

    sc = dataclasses.replace(load_scenario("fig13c"), end_time_s=0.4, move_time_s=0.4)
    single = export_fmu(sc, tmp_path / "single.fmu", fmus)
    outputs = [*JOINTS, *INTERNAL, *POSE]
    out = tmp_path / "other.npz"
    res = subprocess.run([other_python, "-c", OTHER_RUN, str(single), str(fmus["plant"]),
                          str(out), json.dumps(list(RECORD)), json.dumps(outputs)],
                         capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    assert not res.stdout.strip().startswith("3.11")
    other = np.load(out)
    ours_single = simulate_fmu(str(single), stop_time=0.4, step_size=0.01, output_interval=0.01,
                               output=list(RECORD))
    ours_plant = simulate_fmu(str(fmus["plant"]), stop_time=0.3, output_interval=0.02,
                              output=outputs, start_values={"z0_m": 0.09, "eta0_rad": 0.1})
    for prefix, ref in (("single:", ours_single), ("plant:", ours_plant)):
        for col in ref.dtype.names:
            assert np.abs(other[prefix + col] - ref[col]).max() <= 1e-9, prefix + col
    assert np.ptp(ours_plant["z"]) > 1e-4 and np.ptp(ours_single["plant.f_i1"]) > 0.1


SLIM_SAYS = r"Plant FMU \(slim\): (this process has no Python|this process runs Python 3\.1[2-9])"


def test_the_slim_plant_on_a_host_without_its_python_says_what_is_missing(tmp_path,
                                                                          other_python):
    """fmi-sim and ecos with neither libpython nor the venv given, fmpy under another Python:
    each instantiation fails with the message (on the host's logger and on stderr) of what is
    missing and what to do, instead of running on with the plant's variables 0.0."""
    import re

    from cosim.handoff.export import export_ssp

    slim = ensure_fmus()
    bare = {"PATH": "/usr/bin:/bin", "HOME": str(Path.home())}
    said = {}
    exe = fmi_sim()
    if exe is not None:
        res = subprocess.run([exe, "--model", str(slim["plant"]), "-o", str(tmp_path / "o.csv"),
                              "co-simulation", "-s", "0", "-f", "0.04", "--step", "0.02"],
                             env=bare, capture_output=True, text=True, timeout=120)
        said["fmi-sim"] = (res.returncode != 0, res.stderr)
    ecos_exe = ecos(tmp_path)
    if ecos_exe is not None:
        sc = dataclasses.replace(load_scenario("fig13c"), end_time_s=0.05, move_time_s=0.05)
        path = export_ssp(sc, tmp_path / "slim.ssp", slim)
        # ecos itself runs on with the plant's variables 0.0 (exit 0 at a step below the
        # package's hints, SIGFPE at them): run_ecos fails on the plant's line on stderr
        for step in ("0.002", "0.01"):
            with pytest.raises(HostRunFailed, match=re.escape(SLIM_FAILED)) as failed:
                run_ecos([ecos_exe, "simulate", "--path", str(path), "--stepSize", step,
                          "--stopTime", "0.05", "--noParallel"], env=bare, cwd=tmp_path,
                         timeout=120)
            said[f"ecos, step {step} s"] = (True, str(failed.value))
    code = f"from fmpy import simulate_fmu; simulate_fmu({str(slim['plant'])!r}, stop_time=0.04)"
    res = subprocess.run([other_python, "-c", code], capture_output=True, text=True,
                         timeout=120, cwd=tmp_path)
    said["fmpy (other Python)"] = (res.returncode != 0, res.stderr)
    assert said, "no host to try"
    for host, (failed, text) in said.items():
        assert failed, f"{host} ran the slim plant without its Python"
        assert re.search(SLIM_SAYS, text), f"{host} said:\n{text[-2000:]}"
        assert "Plant_standalone.fmu" in text and "requirements.txt" in text, host


ONLY_REQUIREMENTS = textwrap.dedent("""
    # fmpy on the FMI 3.0 slim plant with the installed pythonfmu (FMI 2.0) hidden: the
    # environment holds what the FMU's requirements.txt lists (exudyn, numpy, pythonfmu3)
    import importlib.abc, importlib.machinery, site, sys
    SITE = tuple(site.getsitepackages())
    class Hidden(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path, target=None):
            if name.split(".")[0] != "pythonfmu":
                return None
            spec = importlib.machinery.PathFinder.find_spec(name, path)
            if spec is not None and (spec.origin or "").startswith(SITE):
                raise ModuleNotFoundError(f"No module named {name!r} (hidden)")
            return spec
    sys.meta_path.insert(0, Hidden())
    from fmpy import simulate_fmu
    r = simulate_fmu(sys.argv[1], stop_time=0.06, output_interval=0.02, output=["f_i1"])
    print(r["f_i1"][-1])
""")


def test_the_fmi3_slim_plant_carries_what_its_requirements_do_not_list(tmp_path):
    from fmus.plant.build import ensure_plant_fmu

    fmu = ensure_plant_fmu(fmi_version=3)
    res = subprocess.run([sys.executable, "-c", ONLY_REQUIREMENTS, str(fmu)],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    assert abs(float(res.stdout.split()[-1])) > 1.0  # a real internal force
