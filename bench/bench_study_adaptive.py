"""Benchmark: the stability boundary found adaptively against a 20 x 20 grid.

    python bench/bench_study_adaptive.py [--runner cosim|loop-model] [--workers 2] [--keep DIR]

cosim: cosim/studies/stability_map_adaptive.toml (slit stiffness x k_i, the fig12 experiment
at each point) against the 20 x 20 grid over the same bounds (slit stiffness log-spaced, as
the adaptive study's axis); loop-model: loop_boundary.toml against its 20 x 20 grid. Both on
one LocalCluster, passed by address, warmed up before the clock starts; fresh output
folders (kept in DIR with ``--keep``). Prints the points and wall time of each, and per
boundary in how many grid rows the adaptive boundary lies within one cell of the grid's (and
the rows where it does not).
"""

import argparse
import tempfile
import time

import numpy as np
from dask.distributed import LocalCluster

from cosim.study.adaptive import LEVELS, crossings
from cosim.study.study import load_study, read_points, run_study, study_from_dict
from models.loop import CLASSES

STUDIES = {"cosim": "stability_map_adaptive", "loop-model": "loop_boundary"}


def grid_of(st, n=20):
    spec = st.spec
    axes = {}
    for ax in ("y", "x"):
        space = np.geomspace if spec[f"{ax}_scale"] == "log" else np.linspace
        axes[spec[ax]] = [float(v) for v in space(*spec[f"{ax}_bounds"], n)]
    return study_from_dict({"name": f"{st.name}-grid", "runner": st.runner, "fixed": st.fixed,
                            "grid": axes})


def agreement(st, grid_st, recs, grid_recs):
    """Per boundary: (rows within one cell, rows)."""
    spec = st.spec
    xs = sorted({p[spec["x"]] for p in grid_st.points})
    ys = sorted({p[spec["y"]] for p in grid_st.points})
    cls = {(r["params"][spec["x"]], r["params"][spec["y"]]):
           CLASSES.index(r["metrics"]["stability_class"]) if r["status"] == "ok" else -1
           for r in grid_recs}
    out = {}
    for level, name in LEVELS:
        if name not in spec["boundaries"]:
            continue
        found = crossings(spec, recs, level, ys)
        ok = 0
        for j, y in enumerate(ys):
            row = [cls[(x, y)] for x in xs]
            first = next((i for i, c in enumerate(row) if c > level), len(row))
            cell = len(xs) if np.isnan(found[j]) else int(np.searchsorted(xs, found[j]))
            ok += abs(cell - first) <= 1
            if abs(cell - first) > 1:
                print(f"  {name}, {spec['y']} = {y:.4g}: grid cell {first}, adaptive {cell} "
                      f"(x = {found[j]:.4g}); the grid row's classes {''.join(map(str, row))}")
        out[name] = (ok, len(ys))
    return out


def timed(st, out, address):
    t0 = time.perf_counter()
    run_study(st, out, scheduler=address, progress=False)
    return time.perf_counter() - t0, read_points(st, out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runner", choices=sorted(STUDIES), default="cosim")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--keep", default=None, help="keep the studies' folders here")
    args = ap.parse_args()
    st = load_study(STUDIES[args.runner])
    grid_st = grid_of(st)
    with LocalCluster(n_workers=args.workers, threads_per_worker=1, dashboard_address=":0") \
            as cluster, tempfile.TemporaryDirectory() as scratch:
        tmp = args.keep or scratch
        warm = study_from_dict({"name": "warm", "runner": st.runner, "fixed": st.fixed,
                                "points": [grid_st.points[i] for i in range(2 * args.workers)]})
        run_study(warm, f"{tmp}/warm", scheduler=cluster.scheduler_address, progress=False)
        t_ad, recs = timed(st, f"{tmp}/adaptive", cluster.scheduler_address)
        t_grid, grid_recs = timed(grid_st, f"{tmp}/grid", cluster.scheduler_address)
        print(f"{args.runner}, {args.workers} workers")
        print(f"adaptive: {len(recs)} points in {t_ad:.1f} s "
              f"({60 * len(recs) / t_ad:.0f} points/min)")
        print(f"20 x 20 grid: {len(grid_recs)} points in {t_grid:.1f} s "
              f"({60 * len(grid_recs) / t_grid:.0f} points/min)")
        print(f"adaptive/grid: {len(recs) / len(grid_recs):.2f} of the points, "
              f"{t_ad / t_grid:.2f} of the wall time")
        for name, (ok, n) in agreement(st, grid_st, recs, grid_recs).items():
            print(f"{name}: within one cell of the grid's in {ok} of {n} rows")


if __name__ == "__main__":
    main()
