"""One name per study in every command: ``cosim report NAME`` finds the folder that
``cosim study NAME`` writes, for every name the study command takes (the file's stem, the
study's name, which is its folder's, and the file), without running a study."""

from functools import cache
from pathlib import Path

import pytest

import cosim.report.html
import cosim.study.study
from cosim.__main__ import main
from cosim.study.study import STUDIES, study_path

FILES = sorted(STUDIES.glob("*.toml"))
_load_file = cache(cosim.study.study.load_study)  # checking a study's points takes up to 1.7 s


def load_study(name):
    """The study, its file found by the commands' own resolver, checked once per file."""
    return _load_file(study_path(name).resolve())


@pytest.fixture(autouse=True)
def _studies_checked_once(monkeypatch):
    monkeypatch.setattr(cosim.study.study, "load_study", load_study)


class _Ran(Exception):
    """Raised in place of running the study: the folder it would have written is known."""


def _names(f: Path) -> list[str]:
    return sorted({f.stem, load_study(f).name, str(f)})


def _study_writes(name: str, results: Path, monkeypatch) -> Path:
    seen = []

    def run_study(study, out_dir, *args, **kwargs):
        seen.append(Path(out_dir))
        raise _Ran

    monkeypatch.setattr(cosim.study.study, "run_study", run_study)
    with pytest.raises(_Ran):
        main(["--results", str(results), "--no-progress", "study", name])
    return seen[0]


@pytest.mark.parametrize("f", FILES, ids=[f.stem for f in FILES])
def test_report_takes_every_name_study_takes(f, tmp_path, monkeypatch, capsys):
    reported = []
    monkeypatch.setattr(cosim.report.html, "study_report",
                        lambda d, *a, **k: reported.append(Path(d)) or Path(d) / "report.html")
    for name in _names(f):
        folder = _study_writes(name, tmp_path, monkeypatch)
        assert folder == tmp_path / "studies" / load_study(f).name
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "study.json").write_text("{}")  # a finished study, as far as report looks
        assert main(["--results", str(tmp_path), "report", name]) == 0, name
        assert reported[-1] == folder, name
        assert f"report: {folder / 'report.html'}" in capsys.readouterr().out


def test_the_stability_map_by_its_file_name_and_by_its_folder_name(tmp_path, monkeypatch):
    assert (_study_writes("stability_map", tmp_path, monkeypatch)
            == _study_writes("stability-map", tmp_path, monkeypatch)
            == tmp_path / "studies" / "stability-map")


def test_report_of_a_study_not_run_yet_says_so(tmp_path, capsys):
    assert main(["--results", str(tmp_path), "report", "stability_map"]) == 2
    err = capsys.readouterr().err
    assert "has no study.json: not run yet (cosim study stability_map runs it)" in err


def test_report_of_an_unknown_name_points_to_the_list(tmp_path, capsys):
    assert main(["--results", str(tmp_path), "report", "stability_mapp"]) == 2
    assert "nor a study name (cosim list lists them)" in capsys.readouterr().err
