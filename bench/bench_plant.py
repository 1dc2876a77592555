"""Plant speed and accuracy, in one run (not a test).

    python bench/bench_plant.py [--repeat 3] [--fast]

Prints, as real-time factors (simulated s per wall s, medians of the repeats, the process's
CPU time beside the wall time):

* the plant in-process: 10 s of a sinusoidal joint motion in 10 ms steps (PlantStepper);
* the plant FMU in fmpy, the same motion and steps: its overhead over in-process;
* fig13c through the FMUs with our master, and the shares of its wall time (plant doStep,
  the C FMUs, the master's coupling);
* the accuracy against the 0.5 ms reference (tests/data/plant_reference.npz) of the full
  fig13b, fig13c and fig12 runs, both without gear friction: rms |df| in % of the standing
  force, max |dposition|, max |dangle|;
* with --fast, all of it again in a child process with Exudyn's optimised module
  (EXUDYN_MODULE=fast: AVX2, no range checks).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT / "tests" / "data" / "plant_reference.npz"  # bench/make_plant_reference.py
T_END, DT = 10.0, 0.01
AMP = np.radians(2.0) * np.array([1, -1, 1, -1, 1, -1, 0.5, 0.5, 0.5])


def _timed(fun) -> tuple[float, float]:
    w, c = time.perf_counter(), time.process_time()
    fun()
    return time.perf_counter() - w, time.process_time() - c


def plant_inprocess() -> tuple[float, float]:
    from models.plant import PlantStepper

    st = PlantStepper()
    q0 = st.targets.copy()

    def go():
        for _ in range(round(T_END / DT)):
            st.set_targets(q0 + AMP * np.sin(2 * np.pi * 0.5 * st.time))
            st.step(DT)

    return _timed(go)


def plant_fmu(fmu: Path) -> tuple[float, float]:
    from fmus.slave import FMUSlave
    from models.signals import INTERNAL, JOINTS, POSE, targets

    names = list(targets(JOINTS))
    with FMUSlave(fmu, "bench") as s:
        s.initialize()
        q0 = np.array(s.get_reals(names))
        vr = (s._array(__import__("ctypes").c_uint, [s.vr[n] for n in names]))
        outs = [*JOINTS, *INTERNAL, *POSE]

        def go():
            import ctypes

            for k in range(round(T_END / DT)):
                q = q0 + AMP * np.sin(2 * np.pi * 0.5 * k * DT)
                s.call("SetReal", vr, len(names), (ctypes.c_double * len(names))(*q))
                s.step(k * DT, DT)
                s.get_reals(outs)

        return _timed(go)


def cosim_fig13c(fmus: dict) -> tuple[float, float, dict]:
    from cosim.engine.master import Master
    from cosim.engine.run import RECORD, system
    from cosim.engine.scenario import load_scenario

    sc = load_scenario("fig13c")
    comps, cons, inputs = system(sc, fmus)
    m = Master(comps, cons, coupling=sc.coupling)
    wall, cpu = _timed(lambda: m.run(sc.end_time_s, inputs, RECORD, progress=False))
    return wall, cpu, m.timing


def accuracy() -> list[tuple[str, tuple[float, float, float]]]:
    from cosim.engine.inprocess import deviations, on_the_grid, run_inprocess, standing_force
    from cosim.engine.scenario import load_scenario
    from models.plant.params import load_plant_params

    pp = load_plant_params().without_friction()  # as the reference
    ref = np.load(REFERENCE)
    scale = standing_force(ref)
    out = []
    for name in ("fig13b", "fig13c", "fig12"):
        for sc in load_scenario(name).variants():
            run = on_the_grid(run_inprocess(sc, plant_params=pp))
            out.append((sc.name, deviations(run, ref[f"{sc.name}_0.5ms"], scale)))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--fast", action="store_true", help="also with Exudyn's optimised module")
    args = ap.parse_args()
    import exudyn

    from cosim.engine.run import ensure_fmus
    from fmus.plant.build import build

    print(f"Exudyn {exudyn.__version__}, module {exudyn.__dict__.get('_compiledModuleName')}")
    fmus = ensure_fmus()
    with tempfile.TemporaryDirectory() as tmp:
        fmu = build(tmp)
        runs = {"in": [plant_inprocess() for _ in range(args.repeat)],
                "fmu": [plant_fmu(fmu) for _ in range(args.repeat)]}
    co = [cosim_fig13c(fmus) for _ in range(args.repeat)]

    def med(rows, i):
        return statistics.median(r[i] for r in rows)

    w_in, w_fmu = med(runs["in"], 0), med(runs["fmu"], 0)
    print(f"plant in-process: {T_END / w_in:5.1f}x real time (wall {w_in:.2f} s, CPU "
          f"{med(runs['in'], 1):.2f} s for {T_END:g} s in {DT * 1e3:g} ms steps)")
    print(f"plant FMU (fmpy): {T_END / w_fmu:5.1f}x real time (wall {w_fmu:.2f} s, CPU "
          f"{med(runs['fmu'], 1):.2f} s); overhead over in-process "
          f"{100 * (w_fmu / w_in - 1):+.0f} %")
    wall = med(co, 0)
    shares = {k: statistics.median(c[2][k] / c[2]["total"] for c in co)
              for k in ("plant", "ctrl", "traj")}
    print(f"fig13c through the FMUs: {6.0 / wall:5.1f}x real time (wall {wall:.2f} s, CPU "
          f"{med(co, 1):.2f} s); plant {100 * shares['plant']:.1f} %, controller and "
          f"trajectory {100 * (shares['ctrl'] + shares['traj']):.1f} %, master coupling and "
          f"setup {100 * (1 - sum(shares.values())):.1f} %")
    print("accuracy against the 0.5 ms reference (criteria: 2 %, 0.05 mm, 0.01 deg):")
    for name, (f, p, a) in accuracy():
        print(f"  {name:10s} internal forces {f:5.2f} %  position {p:.4f} mm  angle {a:.4f} deg")
    if args.fast and os.environ.get("EXUDYN_MODULE") != "fast":
        print("\nwith EXUDYN_MODULE=fast:", flush=True)
        subprocess.run([sys.executable, __file__, "--repeat", str(args.repeat)],
                       env={**os.environ, "EXUDYN_MODULE": "fast"}, check=False)


if __name__ == "__main__":
    main()
