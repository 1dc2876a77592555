"""Benchmark of the handoff: our master and ecos on the same exported SSP package.

    python bench/bench_handoff.py [--scenario fig13c] [--repeat 3]

Exports the scenario's package (``cosim export --ssp``), then runs it, same machine, same
package, same steps (controller 20 ms, plant and trajectory source 10 ms), in

* our master, in Jacobi (ecos's coupling) and in the package's own coupling, recording the
  variables of a scenario run; its time split into the FMUs' doStep (plant, C FMUs), setup
  (instantiation, initialization) and the coupling (set/get of the connections, recording);
* ecos (the CLI of pip ecospy, ``--noParallel --noCsv``), with the preload recipe for the
  plant: its own stepping time (its log's "simulated 6.000s in ...") and the wall time of the
  process, which adds unpacking the package, starting the embedded Python and importing
  exudyn, numpy and scipy in it.

Our master runs warm (in this process, the plant's modules imported after the first run)
and, for the process-to-process comparison, once in a fresh Python process. Prints medians
over repeats and the ratios ecos / ours. One run, one machine: compare ratios.
"""

import argparse
import dataclasses
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from cosim.engine.master import Master
from cosim.engine.run import RECORD, ensure_fmus
from cosim.engine.scenario import load_scenario
from cosim.engine.ssp import cleanup, read_ssp
from cosim.handoff.export import export_ssp
from fmus.hosts import ecos, python_host_env


def ours(package: Path, coupling: str) -> dict:
    back = read_ssp(package)
    try:
        names = {c.name for c in back.components}
        record = [r for r in RECORD if r.split(".")[0] in names]
        m = Master(back.components, back.connections, coupling, back.initial)
        m.run(back.stop_time, {}, record, progress=False)
        return dict(m.timing)
    finally:
        cleanup(back)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenario", default="fig13c")
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    sc = load_scenario(args.scenario)
    with tempfile.TemporaryDirectory(prefix="bench-handoff-") as tmp:
        tmp = Path(tmp)
        package = export_ssp(dataclasses.replace(sc, coupling="jacobi"), tmp / "p.ssp",
                             ensure_fmus())
        exe = ecos(tmp)
        runs = {"jacobi": [], sc.coupling: []}
        walls, steps, fresh = [], [], []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-c", FRESH, str(package)], check=True)
            fresh.append(time.perf_counter() - t0)
            for coupling in runs:
                runs[coupling].append(ours(package, coupling))
            t0 = time.perf_counter()
            res = subprocess.run([exe, "simulate", "--path", str(package), "--stepSize", "0.01",
                                  "--stopTime", repr(sc.end_time_s), "--noParallel", "--noCsv",
                                  "--parameterSet", "scenario"], cwd=tmp, env=python_host_env(),
                                 capture_output=True, text=True)
            walls.append(time.perf_counter() - t0)
            done = re.findall(r"100% complete, simulated [0-9.]+s in ([0-9.]+)s",
                              res.stdout + res.stderr)
            if not done:
                raise SystemExit(f"ecos failed ({res.returncode}): {res.stderr[-2000:]}")
            steps.append(float(done[-1]))
    print(f"{args.scenario}: {sc.end_time_s:g} s simulated, controller 20 ms, plant and "
          f"trajectory source 10 ms, {args.repeat} runs, same package")
    for coupling, rows in runs.items():
        med = {k: statistics.median(r[k] for r in rows) for k in rows[0]}
        total = med["total"]
        fmus = med["plant"] + med["ctrl"] + med["traj"]
        coupling_s = total - med["setup"] - fmus
        print(f"  our master ({coupling}): wall {total:.3f} s, real-time factor "
              f"{sc.end_time_s / total:.1f}; plant doStep {100 * med['plant'] / total:.1f} %, "
              f"C FMUs doStep {100 * (med['ctrl'] + med['traj']) / total:.2f} %, setup "
              f"{100 * med['setup'] / total:.1f} %, coupling {100 * coupling_s / total:.1f} %")
    ecos_wall, ecos_steps = statistics.median(walls), statistics.median(steps)
    jacobi = statistics.median(r["total"] for r in runs["jacobi"])
    ours_fresh = statistics.median(fresh)
    print(f"  our master (jacobi) in a fresh Python process: wall {ours_fresh:.3f} s")
    print(f"  ecos (Jacobi, CLI, no CSV): stepping {ecos_steps:.3f} s (real-time factor "
          f"{sc.end_time_s / ecos_steps:.1f}), process wall {ecos_wall:.3f} s")
    print(f"  ratio ecos / our master: stepping vs our warm run {ecos_steps / jacobi:.2f}, "
          f"process vs process {ecos_wall / ours_fresh:.2f}")


#: our master on the package in a fresh process (imports, unpacking and the run)
FRESH = """
import sys
from cosim.engine.master import Master
from cosim.engine.run import RECORD
from cosim.engine.ssp import cleanup, read_ssp
back = read_ssp(sys.argv[1])
record = [r for r in RECORD if r.split(".")[0] in {c.name for c in back.components}]
Master(back.components, back.connections, "jacobi", back.initial).run(
    back.stop_time, {}, record, progress=False)
cleanup(back)
"""


if __name__ == "__main__":
    main()
