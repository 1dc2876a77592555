"""The point store under faults: damaged point files recomputed with a warning naming them,
two writers racing on one point with a reader watching, Ctrl-C in a terminal, failed points
retried on request."""

import json
import multiprocessing
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

from cosim.study.store import StoreWarning, read_record
from cosim.study.study import read_points, run_study, study_from_dict

HERE = Path(__file__).parent
BASE = {"name": "t", "runner": "loop-model",
        "fixed": {"sample_period_s": 0.02, "servo_tau_s": 0.035, "delay": 1, "samples": 80},
        "grid": {"k_side_n_per_mm": [2.0, 3.5], "k_i_n_per_mm": [5.0, 10.0, 15.0]}}


def _damage(pts: Path, keys: list[str]) -> dict[str, Path]:
    """Truncated JSON, an empty JSON file, a truncated NPZ: the three faults."""
    bad = {"truncated json": pts / f"{keys[0]}.json", "empty json": pts / f"{keys[1]}.json",
           "truncated npz": pts / f"{keys[2]}.npz"}
    for what, f in bad.items():
        data = f.read_bytes()
        f.write_bytes(b"" if what == "empty json" else data[: len(data) // 2])
    return bad


def test_damaged_point_files_are_recomputed_with_a_warning_naming_them(tmp_path):
    st = study_from_dict(BASE)
    run_study(st, tmp_path, n_workers=1, progress=False)
    table = (tmp_path / "results.csv").read_text()
    keys = [st.key(p) for p in st.points]
    bad = _damage(tmp_path / "points", keys)
    with pytest.warns(StoreWarning) as caught:
        again = run_study(st, tmp_path, n_workers=1, progress=False)
    assert (again.computed, again.failed, again.finished) == (3, 0, 6)
    said = "\n".join(str(w.message) for w in caught)
    for f in bad.values():
        assert f"point file {tmp_path / 'points' / f.with_suffix('.json').name}" in said
    assert f"series file {bad['truncated npz'].name} is damaged" in said
    assert "the point will be computed again" in said
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # all sound again: no warning, nothing to run
        assert run_study(st, tmp_path, n_workers=1, progress=False).computed == 0
        assert all(read_record(tmp_path / "points" / f"{k}.json") for k in keys)
    assert (tmp_path / "results.csv").read_text() == table
    assert not list((tmp_path / "points").glob(".*"))


def test_a_record_that_is_not_a_record_is_refused(tmp_path):
    f = tmp_path / "abc.json"
    for text, problem in (("[1, 2]", "a list, not a record table"),
                          ('{"key": "abc"}', "field 'params' is missing"),
                          (json.dumps({"key": "xyz", "params": {}, "status": "ok", "error": "",
                                       "metrics": {}}), "its key 'xyz' is not its file name"),
                          (json.dumps({"key": "abc", "params": {}, "status": "ok", "error": "",
                                       "metrics": {}, "series": ["time"]}),
                           "its series file abc.npz is missing"),
                          ("\xff\xfe", "not a JSON record")):
        f.write_bytes(text.encode("latin-1"))
        with pytest.warns(StoreWarning, match=problem):
            assert read_record(f) is None


def test_two_writers_one_point_and_a_reader_neither_fail_nor_see_half_a_file(tmp_path):
    sys.path.insert(0, str(HERE))
    from study_helpers import read_often, write_often

    ctx = multiprocessing.get_context("spawn")
    write_often(str(tmp_path), 0, 1)  # the file exists before the reader starts
    stop, counts = ctx.Event(), ctx.Queue()
    reader = ctx.Process(target=read_often, args=(str(tmp_path), stop, counts))
    reader.start()
    with ctx.Pool(2) as pool:
        failed = pool.starmap(write_often, [(str(tmp_path), 1, 500), (str(tmp_path), 2, 500)])
    stop.set()
    sound, damaged = counts.get(timeout=120)
    reader.join(timeout=120)
    assert failed == [0, 0]
    assert damaged == 0 and sound > 0
    assert read_record(tmp_path / ("k" * 16 + ".json"))["params"]["i"] == 499
    assert not list(tmp_path.glob(".*"))


def test_ctrl_c_stops_cleanly_with_exit_130_and_a_rerun_resumes(tmp_path):
    study = tmp_path / "slow.toml"
    study.write_text('name = "slow"\nrunner = "study_helpers:slow_loop_point"\n'
                     '[fixed]\nsample_period_s = 0.02\nk_side_n_per_mm = 3.5\nsamples = 40\n'
                     '[grid]\nk_i_n_per_mm = [4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, '
                     '12.0, 13.0, 14.0, 15.0, 16.0, 17.0, 18.0, 19.0]\n')
    pts = tmp_path / "studies" / "slow" / "points"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(HERE), os.environ.get(
        "PYTHONPATH", "")]))
    cmd = [sys.executable, "-m", "cosim", "--results", str(tmp_path), "--no-progress",
           "study", str(study), "--workers", "2"]
    # a session of its own: the SIGINT goes to its whole process group, as a terminal's does
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        while len(list(pts.glob("*.json"))) < 2 and proc.poll() is None:
            time.sleep(0.1)
        os.killpg(proc.pid, signal.SIGINT)
        out, err = proc.communicate(timeout=180)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "Traceback" not in out
    assert err.strip().startswith("interrupted: ") and len(err.strip().splitlines()) == 1, err
    assert "run the study again to resume" in err
    kept = len(list(pts.glob("*.json")))
    assert 2 <= kept < 16 and not list(pts.glob(".*"))
    sys.path.insert(0, str(HERE))
    from cosim.study.study import load_study

    st = load_study(study)
    again = run_study(st, tmp_path / "studies" / "slow", n_workers=2, progress=False)
    assert (again.computed, again.finished) == (16 - kept, 16)


def test_failed_points_are_kept_on_a_rerun_and_retried_on_request(tmp_path):
    sys.path.insert(0, str(HERE))
    st = study_from_dict({**BASE, "runner": "study_helpers:fail_on_negative_gain",
                          "grid": {"k_side_n_per_mm": [3.5], "k_i_n_per_mm": [-1.0, 10.0]}})
    first = run_study(st, tmp_path, n_workers=1, progress=False)
    assert (first.computed, first.failed) == (2, 1)
    assert run_study(st, tmp_path, n_workers=1, progress=False).computed == 0
    bad = tmp_path / "points" / f"{st.key(st.points[0])}.json"
    before = bad.stat().st_mtime_ns
    retried = run_study(st, tmp_path, n_workers=1, progress=False, retry_failed=True)
    assert (retried.computed, retried.failed) == (1, 1)
    assert bad.stat().st_mtime_ns > before
    assert [r["status"] for r in read_points(st, tmp_path)] == ["failed", "ok"]
