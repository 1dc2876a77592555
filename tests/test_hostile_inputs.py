"""Broken and hostile inputs (issue 24): a package from another tool, a damaged download, an
attacker's package, a full disk. Each is one line starting ``error:`` with exit 2, naming the
package, the entry or element and what is allowed; no traceback, no file read outside the
package, no zip entry written outside its folder, and no result that looks complete when it
is not.

The broken packages are made here from one sound package (0.2 s of fig13c, exported once);
the full disk is a tiny tmpfs in a private mount namespace (skipped, with the reason, where
one cannot be made)."""

from __future__ import annotations

import dataclasses
import errno
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
import hostile_packages as hp  # noqa: E402

from cosim.__main__ import main  # noqa: E402
from cosim.engine.atomic import WriteError, staged_folder  # noqa: E402
from cosim.engine.master import Component, CosimError, Master  # noqa: E402
from cosim.engine.run import ensure_fmus  # noqa: E402
from cosim.engine.scenario import load_scenario  # noqa: E402
from cosim.engine.ssp import write_ssp  # noqa: E402
from cosim.engine.validate import PackageError, check_fmu  # noqa: E402
from cosim.handoff.export import container_fmu, export_ssp  # noqa: E402
from cosim.study.store import read_record  # noqa: E402

END = 0.2


@pytest.fixture(scope="module")
def fmus():
    return ensure_fmus()


@pytest.fixture(scope="module")
def package(fmus, tmp_path_factory) -> Path:
    """The sound package every broken one is made from: 0.2 s of fig13c."""
    sc = dataclasses.replace(load_scenario("fig13c"), end_time_s=END, move_time_s=END)
    return export_ssp(sc, tmp_path_factory.mktemp("good") / "fig13c.ssp", fmus)


_OPENED: list[str] | None = None


def _audit(event, args):
    if _OPENED is not None and event == "open" and isinstance(args[0], str | bytes):
        _OPENED.append(os.fsdecode(args[0]))


@pytest.fixture(scope="module")
def opened():
    """A recorder of every file this process opens while ``opened.watch()`` is on."""
    sys.addaudithook(_audit)  # audit hooks cannot be removed: it records only when asked

    class Watch:
        def __enter__(self):
            global _OPENED
            _OPENED = []
            return _OPENED

        def __exit__(self, *exc):
            global _OPENED
            _OPENED = None

    return Watch()


def _run_package(path: Path, results: Path, capsys) -> tuple[int, str]:
    code = main(["--results", str(results), "--no-progress", "run", "--ssp", str(path)])
    return code, capsys.readouterr().err


def _one_error_line(err: str) -> str:
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    return err


#: each broken package and what its one line must say
REFUSED = {
    "truncated": ["is not a readable zip archive", "truncated, damaged or another kind"],
    "not_a_zip": ["is not a readable zip archive"],
    "no_ssd": ["has no SystemStructure.ssd", "an SSP package is a zip with"],
    "malformed_xml": ["SystemStructure.ssd is not well-formed XML", "tag mismatch",
                      "and Element, line "],
    "non_numeric_real": ["component 'ctrl' parameter 'k_i1_n_per_mm'",
                         "Real value '15 N/mm' is not a number", "allowed: an xs:double"],
    "entity_expansion": ["SystemStructure.ssd has a DOCTYPE", "allowed: plain XML"],
    "external_entity": ["SystemStructure.ssd has a DOCTYPE"],
    "source_dotdot": ["component 'ctrl'", "has a '..' part", "allowed: an .fmu entry of the "
                      "package (resources/ctrl.fmu, resources/plant.fmu, resources/traj.fmu)"],
    "source_absolute": ["source '/etc/passwd' points outside the package"],
    "source_url": ["source 'file:///etc/passwd' points outside the package"],
    "missing_fmu": ["component 'ctrl'", "source 'resources/ctrl.fmu' is not an entry of the "
                    "package", "(resources/plant.fmu, resources/traj.fmu)"],
    "fmu_not_a_zip": ["resources/ctrl.fmu (component 'ctrl') is not a readable zip archive"],
    "fmu_truncated": ["resources/plant.fmu (component 'plant') is not a readable zip"],
    "fmu_without_model_description": ["resources/traj.fmu (component 'traj') has no "
                                      "modelDescription.xml"],
    "zip_slip": [f"entry {hp.SLIP!r} has a '..' part", "allowed: relative names"],
    "fmu_zip_slip": [f"resources/ctrl.fmu (component 'ctrl'): entry {hp.SLIP!r} has a '..' "
                     "part"],
    "unknown_connector": ["resources/ctrl.fmu (component 'ctrl')", "connection end "
                          "traj.x_target -> ctrl.x_targett: variable 'x_targett' is no "
                          "variable of the FMU; did you mean 'x_target'"],
    "undeclared_connection_end": ["connection trajectory.x_target -> ctrl.x_target",
                                  "startElement 'trajectory' is no component"],
    # what another tool's package may hold that the master would otherwise get wrong
    "duplicate_component": ["component 'ctrl': the name must be unique"],
    "stop_off_the_grid": ["DefaultExperiment: stop time 0.205 s is not a multiple of the grid "
                          "step 0.01 s"],
    "enumeration_value": ["parameter 'k_i1_n_per_mm': value elements ['Enumeration']; allowed "
                          "exactly one of ssv:Real, ssv:Integer, ssv:Boolean, ssv:String"],
    "boolean_yes": ["parameter 'feedback': Boolean value 'yes'; allowed true, false, 1, 0"],
    "real_for_a_boolean": ["resources/ctrl.fmu (component 'ctrl'): parameter 'feedback' is "
                           "given as Real 0.5; the FMU's variable is Boolean"],
    "unknown_parameter": ["parameter 'k_i1_n_per_mmm' is no variable of the FMU; did you "
                          "mean 'k_i1_n_per_mm'"],
    "parameter_file": ["ParameterBinding source='resources/p.ssv' is not supported; allowed: "
                       "the parameters inline"],
    "linear_transformation": ["LinearTransformation is not supported (it would be ignored)"],
    "no_step": ["component 'plant' has no communication step; allowed:"],
    "system_name_escapes": ["system name '../../escape'; allowed letters, digits"],
    "scenario_name_escapes": ["scenario is not a scenario (name '../../x' must be"],
}


@pytest.mark.parametrize("kind", sorted(REFUSED))
def test_a_broken_package_is_refused_in_one_line_before_anything_runs(
        kind, package, tmp_path, capsys, opened, monkeypatch):
    deep = tmp_path / "a" / "b" / "c" / "d"
    deep.mkdir(parents=True)
    monkeypatch.chdir(deep)  # where an escaping zip entry would land, relative to here
    bad = hp.PACKAGES[kind](package, tmp_path / f"{kind}.ssp")
    with opened as files:
        code, err = _run_package(bad, tmp_path / "results", capsys)
    assert code == 2, err
    _one_error_line(err)
    assert f"SSP package {bad}" in err, err
    for text in REFUSED[kind]:
        assert text in err, err
    # named by its entry in the package, not by the temporary folder it is extracted into
    assert str(Path(tempfile.gettempdir()) / "ssp_") not in err
    assert not (tmp_path / "results").exists()  # nothing ran, nothing was written
    assert str(bad) in files and hp.OUTSIDE not in files  # never read (it is only named)
    slipped = [p / Path(hp.SLIP).name for p in (Path("/"), Path(tempfile.gettempdir()),
                                                tmp_path, *deep.parents)]
    assert not any(p.exists() for p in slipped)


@pytest.mark.parametrize("kind", ["source_dotdot", "source_absolute", "source_url"])
def test_a_source_outside_the_package_is_never_opened_even_when_it_is_an_fmu(
        kind, package, fmus, tmp_path, capsys, opened):
    """The outside file is a sound FMU: an importer that followed the path would run it."""
    outside = tmp_path / "outside" / "ctrl.fmu"
    outside.parent.mkdir()
    shutil.copy(fmus["fmi2"], outside)
    bad = hp.PACKAGES[kind](package, tmp_path / f"{kind}.ssp", target=str(outside))
    with opened as files:
        code, err = _run_package(bad, tmp_path / "results", capsys)
    assert code == 2, err
    assert "component 'ctrl'" in _one_error_line(err) and "source" in err
    assert str(bad) in files  # the recorder works
    assert str(outside) not in files


@pytest.mark.parametrize("kind,said", [
    ("nan_parameter", "k_i1_n_per_mm = nan is not allowed: it must be in (0, 1e+06]"),
    ("out_of_range_parameter", "payload_mass_kg = -5.0: is out of range; allowed [0, 2.5]")])
def test_a_value_the_fmu_refuses_is_one_line_and_a_record_of_the_failure(
        kind, said, package, tmp_path, capsys):
    bad = hp.PACKAGES[kind](package, tmp_path / f"{kind}.ssp")
    code, err = _run_package(bad, tmp_path / "results", capsys)
    assert code == 2
    assert said in _one_error_line(err) and "at t = 0 s: initialize failed" in err
    run = tmp_path / "results" / "fig13c_ssp"
    assert not (run / "timeseries.csv").exists()  # nothing was computed
    assert said in json.loads((run / "run.json").read_text())["error"]


def test_a_damaged_fmu_is_one_line_naming_it_wherever_it_is_loaded(fmus, tmp_path):
    bad = hp.fmu_variants(fmus["fmi2"], tmp_path)
    said = {"truncated": "is not a readable zip archive", "not a zip": "is not a readable zip",
            "no modelDescription.xml": "has no modelDescription.xml",
            "entity": "modelDescription.xml has a DOCTYPE"}
    for what, path in bad.items():
        with pytest.raises(PackageError) as e:
            check_fmu(path)
        assert said[what] in str(e.value) and str(path) in str(e.value), (what, e.value)
        assert "\n" not in str(e.value)
        comps = [Component("ctrl", path, 0.02)]
        with pytest.raises(CosimError, match=f"component 'ctrl': FMU file {re.escape(str(path))}"
                                             f".*{said[what]}"):
            Master(comps, []).run(0.02)
        for export in (write_ssp, container_fmu):  # the package and the single FMU
            with pytest.raises(PackageError, match=f"component 'ctrl': FMU "
                                                   f"{re.escape(str(path))}"):
                export(tmp_path / "p.out", *(["p"] if export is write_ssp else []), comps, [])
            assert not (tmp_path / "p.out").exists()


def test_a_failed_write_keeps_the_earlier_run_and_only_whole_files(tmp_path):
    final = tmp_path / "run"
    final.mkdir()
    (final / "run.json").write_text("earlier")
    with pytest.raises(WriteError) as e:
        with staged_folder(final, "run 'x'") as stage:
            (stage / "timeseries.csv").write_text("whole")
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(stage / "x.png"))
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(f"cannot write run 'x' into {tmp_path}: ")
    assert f"{final / 'x.png'}: No space left on device" in msg
    assert f"the earlier {final} is unchanged" in msg
    assert f"(timeseries.csv) are in {final}.incomplete" in msg
    assert (final / "run.json").read_text() == "earlier"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run", "run.incomplete"]


# -- a full disk -------------------------------------------------------------------------------

def _private_tmpfs(disk: Path, size: str, body: str) -> subprocess.CompletedProcess:
    """Run the shell ``body`` with a tmpfs of ``size`` mounted at ``disk`` in a private mount
    namespace (the mount vanishes with it: ``body`` copies out what is to be looked at);
    skip, with the reason, where the namespace or the mount cannot be made."""
    if shutil.which("unshare") is None:
        pytest.skip("no unshare (util-linux) to make a private mount namespace")
    cmd = ["unshare", "--mount", "--propagation", "private"]
    if os.geteuid() != 0:
        cmd.append("--map-root-user")
    disk.mkdir(parents=True, exist_ok=True)
    mount = f"mount -t tmpfs -o size={size} tmpfs {shlex.quote(str(disk))}"
    probe = subprocess.run(cmd + ["sh", "-c", mount], capture_output=True, text=True)
    if probe.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs in a private mount namespace here: "
                    f"{probe.stderr.strip()}")
    return subprocess.run(cmd + ["sh", "-c", f"{mount} || exit 99\n{body}"],
                          capture_output=True, text=True, timeout=300)


def _cosim(*args: str) -> str:
    return " ".join(shlex.quote(a) for a in (sys.executable, "-m", "cosim", *args))


def test_a_run_on_a_full_disk_is_one_line_and_leaves_nothing_that_looks_complete(
        fmus, tmp_path):
    toml = tmp_path / "hostile13c.toml"
    text = Path(load_scenario("fig13c").source).read_text()
    toml.write_text(text.replace('name = "fig13c"', 'name = "hostile13c"')
                    .replace("move_time_s = 3.0", f"move_time_s = {END}")
                    .replace("end_time_s = 6.0", f"end_time_s = {END}"))
    disk, full, roomy = tmp_path / "disk", tmp_path / "full", tmp_path / "roomy"
    q = shlex.quote
    run = _cosim("--results", str(disk), "--no-progress", "run", str(toml))
    body = f"""
mkdir -p {q(str(disk))}/hostile13c && printf earlier > {q(str(disk))}/hostile13c/run.json
{run} > {q(str(tmp_path))}/out1 2> {q(str(tmp_path))}/err1; echo $? > {q(str(tmp_path))}/rc1
mkdir {q(str(full))} && cp -a {q(str(disk))}/. {q(str(full))}/
mount -o remount,size=4m {q(str(disk))}
{run} > {q(str(tmp_path))}/out2 2> {q(str(tmp_path))}/err2; echo $? > {q(str(tmp_path))}/rc2
mkdir {q(str(roomy))} && cp -a {q(str(disk))}/. {q(str(roomy))}/
"""
    res = _private_tmpfs(disk, "32k", body)  # the run's plot alone is ~80 kB
    assert res.returncode == 0, res.stderr
    rc1, err1 = (tmp_path / "rc1").read_text().strip(), (tmp_path / "err1").read_text()
    assert rc1 == "2", err1
    _one_error_line(err1)
    run_dir = disk / "hostile13c"
    assert f"cannot write run 'hostile13c' into {disk}: {run_dir}/" in err1
    assert "No space left on device" in err1 and f"the earlier {run_dir} is unchanged" in err1
    # the earlier result untouched, no half file, no staging folder left behind
    assert sorted(p.name for p in full.iterdir()) == ["hostile13c"]
    assert [p.name for p in (full / "hostile13c").iterdir()] == ["run.json"]
    assert (full / "hostile13c" / "run.json").read_text() == "earlier"
    # with room, the same command replaces it whole
    assert (tmp_path / "rc2").read_text().strip() == "0", (tmp_path / "err2").read_text()
    assert sorted(p.name for p in roomy.iterdir()) == ["hostile13c"]
    assert sorted(p.name for p in (roomy / "hostile13c").iterdir()) == [
        "hostile13c.png", "report.html", "run.json", "timeseries.csv"]
    assert json.loads((roomy / "hostile13c" / "run.json").read_text())["error"] == ""


STUDY = """name = "t"
runner = "loop-model"
[fixed]
sample_period_s = 0.02
servo_tau_s = 0.035
delay = 1
samples = 400
[grid]
k_side_n_per_mm = [2.0, 3.5]
k_i_n_per_mm = [5.0, 10.0, 15.0]
"""


def test_a_study_on_a_full_disk_keeps_its_points_whole_and_resumes(tmp_path):
    study = tmp_path / "t.toml"
    study.write_text(STUDY)
    disk, kept = tmp_path / "disk", tmp_path / "kept"
    q = shlex.quote
    run = _cosim("--results", str(disk), "--no-progress", "study", str(study), "--workers", "1")
    body = f"""
{run} > {q(str(tmp_path))}/out1 2> {q(str(tmp_path))}/err1; echo $? > {q(str(tmp_path))}/rc1
mkdir {q(str(kept))} && cp -a {q(str(disk))}/studies/t/points/. {q(str(kept))}/
mount -o remount,size=4m {q(str(disk))}
{run} > {q(str(tmp_path))}/out2 2> {q(str(tmp_path))}/err2; echo $? > {q(str(tmp_path))}/rc2
"""
    res = _private_tmpfs(disk, "32k", body)  # study.json and about three points
    assert res.returncode == 0, res.stderr
    err1 = (tmp_path / "err1").read_text()
    assert (tmp_path / "rc1").read_text().strip() == "2", err1
    _one_error_line(err1)
    assert "error: study 't': cannot write " in err1 and "No space left on device" in err1
    assert "run the study again when there is room" in err1
    records = sorted(kept.glob("*.json"))
    assert 1 <= len(records) < 6 and f"the {len(records)} point(s) stored" in err1
    assert not list(kept.glob(".*"))  # no temporary file left
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a damaged point file would warn
        assert all(read_record(f)["status"] == "ok" for f in records)
    out2 = (tmp_path / "out2").read_text()
    assert (tmp_path / "rc2").read_text().strip() == "0", (tmp_path / "err2").read_text()
    assert f"{6 - len(records)} points run (0 failed), 6 of 6 finished" in out2
