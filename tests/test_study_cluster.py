"""Studies of co-simulations on several processes: a Sobol study on 2 workers that resumes
and leaves no scratch behind, and a study on a real cluster (a `dask scheduler` and two
`dask worker` processes, the FMUs shipped to them) equal to the LocalCluster's."""

import json
import subprocess
import sys
import time

import dask
import pytest

from cosim.__main__ import main
from cosim.study.study import load_study, run_study, study_from_dict

METRICS = ["standing_internal_force_n", "steady_internal_force_n", "overshoot_size",
           "peak_torque_ratio"]


def test_a_cosim_sobol_study_runs_on_two_workers_resumes_and_leaves_no_scratch(tmp_path):
    st = study_from_dict({"name": "cosim-sobol", "kind": "sobol", "runner": "cosim",
                          "fixed": {"scenario": "fig12", "end_time_s": 1.0},
                          "sobol": {"samples": 4, "seed": 3, "metrics": METRICS},
                          "parameters": {"k_i_n_per_mm": [10.0, 20.0],
                                         "filter_time_constant_ms": [16.0, 48.0]}})
    assert len(st.points) == 4 * (2 + 2)
    out, scratch = tmp_path / "out", tmp_path / "scratch"
    with dask.config.set({"temporary-directory": str(scratch)}):
        first = run_study(st, out, n_workers=2, progress=False, limit=6)
        rest = run_study(st, out, n_workers=2, progress=False)
    assert (first.computed, rest.computed, rest.finished, rest.failed) == (6, 10, 16, 0)
    info = json.loads((out / "indices.json").read_text())
    got = {(r["metric"], r["parameter"], r["index"]) for r in info["rows"]}
    # the plant starts in static equilibrium, so the peak torque comes from the correction
    # and varies with the parameters like the others (a metric with the same value at every
    # point is noted instead: tests/test_study_kinds.py)
    assert got == {(m, p, i) for m in METRICS for p in st.spec["parameters"]
                   for i in ("S1", "ST")}
    assert info["notes"] == []
    assert all(r["used"] == 4 for r in info["rows"])
    # the workers unpacked the FMUs in their Dask local directories, removed with them
    assert (scratch / "dask-scratch-space").is_dir()
    assert not list(scratch.rglob("pm-cosim*"))
    assert not [d for d in scratch.rglob("worker-*") if d.is_dir()]


def _wait_for(path, proc, timeout=120.0):
    t0 = time.monotonic()
    while not path.exists():
        if proc.poll() is not None or time.monotonic() - t0 > timeout:
            raise RuntimeError(f"the scheduler did not write {path} (exit {proc.poll()})")
        time.sleep(0.2)


def _stop(procs) -> None:
    for p in reversed(procs):
        if p.poll() is None:
            p.terminate()
    for p in reversed(procs):
        try:
            p.wait(timeout=60)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


STUDY = """name = "on-a-cluster"
runner = "cosim"
[fixed]
scenario = "fig12"
end_time_s = 1.0
[grid]
k_i_n_per_mm = [5.0, 10.0, 15.0, 20.0]
"""


@pytest.fixture
def cluster(tmp_path):
    """A scheduler and two workers, each its own `dask` process: (address, folder, stop)."""
    from dask.distributed import Client

    dask_cli = [sys.executable, "-m", "dask"]
    sched_file = tmp_path / "scheduler.json"
    log = open(tmp_path / "cluster.log", "w")
    procs = [subprocess.Popen([*dask_cli, "scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--no-dashboard", "--scheduler-file", str(sched_file)],
                              stdout=log, stderr=subprocess.STDOUT)]
    try:
        _wait_for(sched_file, procs[0])
        for i in range(2):
            procs.append(subprocess.Popen(
                [*dask_cli, "worker", "--scheduler-file", str(sched_file), "--nthreads", "1",
                 "--nworkers", "1", "--no-dashboard", "--name", f"w{i}",
                 "--local-directory", str(tmp_path / f"w{i}")],
                stdout=log, stderr=subprocess.STDOUT))
        address = json.loads(sched_file.read_text())["address"]
        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=120)
            pids = client.run(lambda: __import__("os").getpid())
        assert len(pids) == 2 and set(pids.values()).isdisjoint({p.pid for p in procs})
        yield address, tmp_path, lambda: _stop(procs)
    finally:
        _stop(procs)
        log.close()


def test_a_study_on_a_real_cluster_equals_the_local_cluster_result(cluster, capsys):
    address, tmp, stop = cluster
    f = tmp / "cluster.toml"
    f.write_text(STUDY)
    assert main(["--results", str(tmp / "res"), "--no-progress", "study", str(f),
                 "--scheduler", address]) == 0
    assert "4 points run (0 failed), 4 of 4 finished" in capsys.readouterr().out
    local = run_study(load_study(f), tmp / "local", n_workers=2, progress=False)
    assert (tmp / "res" / "studies" / "on-a-cluster" / "results.csv").read_text() == \
        local.table.read_text()
    # the workers unpacked the shipped FMUs in their own local directories, which go with
    # them when they stop
    assert len(list(tmp.glob("w*/dask-scratch-space/worker-*/pm-cosim-fmus/*/x"))) >= 2
    stop()  # (a worker may leave its empty .dirlock file)
    assert not [d for d in tmp.glob("w*/dask-scratch-space/worker-*") if d.is_dir()]
    assert not list(tmp.glob("w*/**/pm-cosim-fmus"))
