"""Benchmark of the whole co-simulation (fig13c): real-time factor and where the time goes.

    python bench/bench_cosim.py [--repeat 3] [--scenario fig13c]

Prints the median over repeats of: wall time, real-time factor (simulated s per wall s), the
share of wall time in the plant's doStep, the C FMUs' doStep (controller, trajectory source),
and the rest (the master's own coupling: set/get, recording, instantiation). One run, one
machine: compare ratios.
"""

import argparse
import statistics

from cosim.engine.master import Master
from cosim.engine.run import RECORD, ensure_fmus, system
from cosim.engine.scenario import load_scenario


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--scenario", default="fig13c")
    args = ap.parse_args()
    sc = load_scenario(args.scenario)
    fmus = ensure_fmus()
    rows = []
    for _ in range(args.repeat):
        comps, cons, inputs = system(sc, fmus)
        m = Master(comps, cons, coupling=sc.coupling)
        m.run(sc.end_time_s, inputs, RECORD, progress=False)
        tm = m.timing
        rows.append((tm["total"], tm["plant"], tm["ctrl"] + tm.get("traj", 0.0)))
    total = statistics.median(r[0] for r in rows)
    plant = statistics.median(r[1] / r[0] for r in rows)
    ctrl = statistics.median(r[2] / r[0] for r in rows)
    print(f"{args.scenario}: {sc.end_time_s:g} s simulated, plant step {sc.plant_step_ms:g} ms, "
          f"controller 20 ms, {args.repeat} runs")
    print(f"  wall median {total:.3f} s, real-time factor {sc.end_time_s / total:.1f}")
    print(f"  share of wall time: plant {100 * plant:.1f} %, controller and trajectory "
          f"source {100 * ctrl:.2f} %, master coupling {100 * (1 - plant - ctrl):.1f} %")


if __name__ == "__main__":
    main()
