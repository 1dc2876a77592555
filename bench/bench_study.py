"""Benchmark of the study engine: throughput (points per minute) on 1 and 2 Dask workers.

    python bench/bench_study.py [--study stability_map] [--points N] [--bristle]

The same cosim study (default the stability map's 36 points; ``--points N``: N fig12 points
over k_i instead; fresh output folders, FMUs built beforehand) on a LocalCluster of 1 and then
2 single-threaded worker processes, passed by address as a user's existing cluster would be.
The cluster is started and warmed up (two points per worker, which unpack the FMUs on the
workers) before the clock starts. Prints both throughputs and their ratio (target >= 1.7).
``--bristle``: the plant with the bristle gear friction (plant FMU parameter
friction_in_solver = true) for the study and its warm-up.
"""

import argparse
import tempfile
import time

import numpy as np
from dask.distributed import LocalCluster

from cosim.engine.run import ensure_fmus
from cosim.study.study import StudyError, run_study, study_from_dict, study_path
from models import schema


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--study", default="stability_map")
    ap.add_argument("--points", type=int, default=None)
    ap.add_argument("--bristle", action="store_true")
    args = ap.parse_args()
    ensure_fmus()
    plant = {"friction_in_solver": True} if args.bristle else {}
    if args.points:
        ks = [float(k) for k in np.linspace(4.0, 20.0, args.points)]
        st = study_from_dict({"name": "bench", "runner": "cosim",
                              "fixed": {"scenario": "fig12", **plant},
                              "grid": {"k_i_n_per_mm": ks}})
    else:
        path = study_path(args.study)
        data = schema.read_toml(path, StudyError, what="study file")
        data["fixed"] = {**data.get("fixed", {}), **plant}
        st = study_from_dict(data, str(path))
    print(f"{st.name}: {len(st.points)} points, plant {plant or 'as in plant.toml'}")
    n = len(st.points)
    rate = {}
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, dashboard_address=":0") as c, \
                tempfile.TemporaryDirectory() as warm, tempfile.TemporaryDirectory() as out:
            warmup = study_from_dict({"name": "warm", "runner": "cosim",
                                      "fixed": {"scenario": "fig12", **plant},
                                      "grid": {"k_i_n_per_mm":
                                               [15.0 + i for i in range(2 * workers)]}})
            run_study(warmup, warm, scheduler=c.scheduler_address, progress=False)
            t0 = time.perf_counter()
            run_study(st, out, scheduler=c.scheduler_address, progress=False)
            wall = time.perf_counter() - t0
        rate[workers] = 60.0 * n / wall
        print(f"{workers} worker(s): {n} points in {wall:.1f} s, "
              f"{rate[workers]:.0f} points/min")
    print(f"speed-up 1 -> 2 workers: {rate[2] / rate[1]:.2f}x")


if __name__ == "__main__":
    main()
