"""Regenerate the plant's fine-step reference, tests/data/plant_reference.npz (not a test).

    python bench/make_plant_reference.py [--out tests/data/plant_reference.npz]

The in-process plant (cosim.engine.inprocess, the current formulation) at 0.5 and 0.25 ms
internal steps, sampled on the 20 ms grid: time, f_i1..3 [N], pose [m, rad]; without gear
friction (PlantParams.without_friction) for fig13b, fig13c and fig12 (k = 15, 10, 5 N/mm),
keys ``<run>_<step>ms``, and with the bristle gear friction (plant.toml, [friction]
formulation = "bristle"; the default stick-slip levels are a discontinuity whose error is
first order in the step, see tests/test_friction.py) for fig13b, fig13c and fig12 at k =
10 N/mm, keys ``<run>_bristle_<step>ms``. tests/test_plant_accuracy.py and
bench/bench_plant.py compare the 2 ms plant against it. Rerun it whenever the plant's
physics changes (the reference is of the formulation, not of a version); a few minutes.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

RUNS = ("fig13b", "fig13c", "fig12_k15", "fig12_k10", "fig12_k5")
FRICTION_RUNS = ("fig13b", "fig13c", "fig12_k10")
STEPS_MS = (0.5, 0.25)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=ROOT / "tests" / "data" / "plant_reference.npz")
    args = ap.parse_args()
    from tqdm import tqdm

    from cosim.engine.inprocess import COLUMNS, on_the_grid, run_inprocess
    from cosim.engine.scenario import load_scenario
    from models.plant.params import load_plant_params

    bristle = load_plant_params().replace("friction", formulation="bristle")
    pp = load_plant_params().without_friction()

    scenarios = {v.name: v for n in ("fig13b", "fig13c", "fig12") for v in
                 load_scenario(n).variants()}
    out = {"columns": np.array(["time", *COLUMNS])}
    t0 = time.perf_counter()
    jobs = ([(r, h, "", pp) for r in RUNS for h in STEPS_MS]
            + [(r, h, "_bristle", bristle) for r in FRICTION_RUNS for h in STEPS_MS])
    for run, h, tag, params in tqdm(jobs, desc="reference runs"):
        out[f"{run}{tag}_{h:g}ms"] = on_the_grid(run_inprocess(
            scenarios[run], internal_step=h * 1e-3, plant_params=params))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(args.out, **out)
    print(f"wrote {args.out} ({len(out) - 1} runs, {time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
