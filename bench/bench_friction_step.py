"""How the gear friction's results depend on the plant's internal step (not a test).

    python bench/bench_friction_step.py [--steps 4 2 1 0.5 0.25]
        [--formulations stick-slip bristle]

Runs fig13b and fig13c in-process (cosim.engine.inprocess, the friction plant, each
gear-friction formulation of plant.toml [friction]) at each internal step [ms] and prints,
against the finest step: the standing internal force (rms |f_i| over 3-6 s) and its
difference, the rms difference of the internal forces over the run in % of the finest
standing force, and the largest pose differences. Stick-slip: where a gearhead sticks
depends on the step (a continuum of sticking states), so the differences do not shrink
steadily with it. (In-process; through the exported SSP: bench/bench_friction_convergence.py.)
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=float, nargs="+", default=[4.0, 2.0, 1.0, 0.5, 0.25])
    ap.add_argument("--formulations", nargs="+", default=["stick-slip", "bristle"],
                    choices=["stick-slip", "bristle"])
    args = ap.parse_args()
    from cosim.engine.inprocess import deviations, on_the_grid, run_inprocess
    from cosim.engine.scenario import load_scenario
    from models.plant.params import load_plant_params

    steps = sorted(args.steps, reverse=True)
    for form, name in ((f, n) for f in args.formulations for n in ("fig13b", "fig13c")):
        pp = load_plant_params().replace("friction", formulation=form)
        sc = next(iter(load_scenario(name).variants()))
        runs, walls = {}, {}
        for h in steps:
            t0 = time.perf_counter()
            runs[h] = on_the_grid(run_inprocess(sc, internal_step=h * 1e-3, plant_params=pp))
            walls[h] = time.perf_counter() - t0
        ref = runs[steps[-1]]
        late = ref[:, 0] >= 3.0 - 1e-9

        def standing(run, late=late):
            return float(np.sqrt(np.mean(np.sum(run[late, 1:4] ** 2, axis=1))))

        scale = standing(ref)
        print(f"{name}, {form} friction: against {steps[-1]:g} ms (standing force {scale:.3f} N)")
        for h in steps:
            f, p, a = deviations(runs[h], ref, scale)
            print(f"  {h:5g} ms  standing {standing(runs[h]):6.3f} N  internal forces rms "
                  f"diff {f:5.2f} %  position {p:.3f} mm  angle {a:.3f} deg  "
                  f"(wall {walls[h]:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
