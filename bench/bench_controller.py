"""Cost of one controller doStep (one sample of the law: IK of the corrected targets).

    python bench/bench_controller.py [--steps 20000] [--reps 7]

1. In C: controller/tests/driver_fmi2.c in bench mode, linked with the model and the glue
   (-O2), a loop of SetReal(9 inputs) + DoStep(T_s) + GetReal(9 outputs); median over the
   repetitions of the mean per step. Target: under 5 us.
2. Through fmpy (FMU2Slave / FMU3Slave, ctypes): the same loop, median of repetitions.
"""

from __future__ import annotations

import argparse
import ctypes
import statistics
import subprocess
import sys
import tempfile
import time

from controller.build import build_driver, ensure_controller_fmus
from controller.variables import FORCE_INPUTS, JOINT_OUTPUTS, POSE_INPUTS
from fmus.slave import FMUSlave
from models.parameters import load_params


def bench_c(steps: int, reps: int) -> str:
    with tempfile.TemporaryDirectory() as tmp:
        exe = build_driver(2, tmp, ("-O2",))
        res = subprocess.run([str(exe), "bench", str(steps), str(reps)], capture_output=True,
                             text=True, check=True)
    return res.stdout.strip()


def bench_fmpy(version: str, steps: int, reps: int) -> list[float]:
    p = load_params()
    ts = p.controller.sample_period
    fmu = ensure_controller_fmus()[version]
    per_step = []
    with FMUSlave(fmu) as c:
        c.initialize()
        f = c.fmu
        vr_in = (ctypes.c_uint * 9)(*[c.vr[n] for n in (*POSE_INPUTS, *FORCE_INPUTS)])
        vr_out = (ctypes.c_uint * 9)(*[c.vr[n] for n in JOINT_OUTPUTS])
        u = (ctypes.c_double * 9)(0.0, 0.0, p.geometry.nominal_height, 0.0, 0.0, 0.0,
                                  1.0, -2.0, 0.5)
        q = (ctypes.c_double * 9)()
        t = 0.0
        for _ in range(reps):
            t0 = time.perf_counter()
            for i in range(steps):
                u[6] = 0.001 * (i % 100)
                if version == "fmi2":
                    f.fmi2SetReal(f.component, vr_in, 9, u)
                    f.fmi2DoStep(f.component, t, ts, 1)
                    f.fmi2GetReal(f.component, vr_out, 9, q)
                else:
                    f.fmi3SetFloat64(f.component, vr_in, 9, u, 9)
                    f.doStep(t, ts)
                    f.fmi3GetFloat64(f.component, vr_out, 9, q, 9)
                t += ts
            per_step.append((time.perf_counter() - t0) / steps)
    return per_step


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--reps", type=int, default=7)
    args = ap.parse_args(argv)
    print(f"C driver (FMI 2 glue, -O2): {bench_c(args.steps, args.reps)}")
    for version in ("fmi2", "fmi3"):
        per = bench_fmpy(version, max(args.steps // 10, 100), args.reps)
        print(f"fmpy {version} set+doStep+get: median {statistics.median(per) * 1e6:.1f} us "
              f"(min {min(per) * 1e6:.1f}, max {max(per) * 1e6:.1f}) per step")
    return 0


if __name__ == "__main__":
    sys.exit(main())
