"""The self-contained plant FMU against the slim one: size, load time, cost per step.

    python bench/plant_standalone.py [--repeat 5] [--steps 200]

Prints, for Plant.fmu (slim: the host's Python runs the plant in-process) and
Plant_standalone.fmu (the plant in a process beside the host, on the Python the FMU carries):
the FMU's size, its unpacked size, the time from fmi2Instantiate to the end of
fmi2ExitInitializationMode of the first instance in a fresh host process (median of --repeat
processes; the slim FMU imports the plant then, the standalone one starts its process), the
cost of one 2 ms communication step with its inputs set and its outputs read (median over
--steps steps; the plant's own work is the same in both), the serialised FMU state's size, and
the ratios in one run. Run it on a quiet machine.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
import zipfile
from pathlib import Path

from fmus.plant.build import ensure_plant_fmu
from fmus.plant.standalone.build import ensure_standalone_plant_fmu
from fmus.slave import FMUSlave
from models.signals import INTERNAL, JOINTS, POSE

OUTPUTS = [*JOINTS, *INTERNAL, *POSE]
TARGETS = [f"{j}_target" for j in JOINTS]


LOAD = """
import sys, time
from fmus.slave import FMUSlave
fmu, unzip = sys.argv[1], sys.argv[2]
t0 = time.perf_counter()
s = FMUSlave(fmu, "load", unzip_dir=unzip)
s.initialize()
print(time.perf_counter() - t0)
s.terminate()
s.close()
"""


def load_time(fmu: Path) -> float:
    import subprocess

    with tempfile.TemporaryDirectory() as unzip:
        with zipfile.ZipFile(fmu) as z:
            z.extractall(unzip)
        res = subprocess.run([sys.executable, "-c", LOAD, str(fmu), unzip], check=True,
                             capture_output=True, text=True, cwd=Path(__file__).parents[1])
    return float(res.stdout.split()[-1])


def measure(fmu: Path, repeat: int, steps: int) -> dict:
    unpacked = sum(i.file_size for i in zipfile.ZipFile(fmu).infolist())
    loads = [load_time(fmu) for _ in range(repeat)]
    cost = []
    with FMUSlave(fmu, "bench") as s:
        s.initialize()
        vin = [s.vr[n] for n in (*TARGETS, "f_ox")]
        vout = [s.vr[n] for n in OUTPUTS]
        u = [*s.get_reals(TARGETS), 1.0]
        for k in range(steps):  # what a master does per step: inputs, step, outputs
            t1 = time.perf_counter()
            s.fmu.setReal(vin, u) if s.version == 2 else s.fmu.setFloat64(vin, u)
            s.fmu.doStep(k * 0.002, 0.002)
            s.fmu.getReal(vout) if s.version == 2 else s.fmu.getFloat64(vout)
            cost.append(time.perf_counter() - t1)
        st = s.fmu.getFMUState()
        state = len(s.fmu.serializeFMUState(st))
        s.fmu.freeFMUState(st)
        s.terminate()
    return {"size": fmu.stat().st_size, "unpacked": unpacked, "load": statistics.median(loads),
            "step": statistics.median(cost), "state": state}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--steps", type=int, default=200)
    args = ap.parse_args()
    fmus = {"slim": ensure_plant_fmu(), "standalone": ensure_standalone_plant_fmu()}
    res = {k: measure(f, args.repeat, args.steps) for k, f in fmus.items()}
    print(f"{'':12s} {'FMU MB':>8s} {'unpacked MB':>12s} {'load s':>8s} {'step ms':>8s} "
          f"{'state B':>8s}")
    for k, r in res.items():
        print(f"{k:12s} {r['size'] / 1e6:8.1f} {r['unpacked'] / 1e6:12.1f} {r['load']:8.3f} "
              f"{r['step'] * 1e3:8.3f} {r['state']:8d}")
    a, b = res["slim"], res["standalone"]
    print(f"standalone / slim: size x{b['size'] / a['size']:.0f}, load x{b['load'] / a['load']:.2f}"
          f", step x{b['step'] / a['step']:.3f} ({(b['step'] - a['step']) * 1e6:+.0f} us per step)")


if __name__ == "__main__":
    main()
